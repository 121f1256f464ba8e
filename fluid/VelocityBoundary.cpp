#include "fluid/VelocityBoundary.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "amr/Error.h"
#include "amr/Loop.h"

namespace valveflow::fluid {

namespace {
constexpr double kTol = 1e-12;
}

template <int D>
bool RegionShape<D>::contains(const std::array<double, D>& x, int axis) const {
  switch (kind) {
    case Kind::whole:
      return true;
    case Kind::disc: {
      double r2 = 0;
      for (int d = 0; d < D; ++d)
        if (d != axis) r2 += (x[d] - center[d]) * (x[d] - center[d]);
      return r2 <= radius * radius;
    }
    case Kind::rectangle:
      for (int d = 0; d < D; ++d)
        if (d != axis && (x[d] < lo[d] || x[d] > hi[d])) return false;
      return true;
  }
  return false;
}

template <int D>
double RegionShape<D>::parabola(const std::array<double, D>& x, int axis) const {
  switch (kind) {
    case Kind::whole:
      return 1.0;
    case Kind::disc: {
      double r2 = 0;
      for (int d = 0; d < D; ++d)
        if (d != axis) r2 += (x[d] - center[d]) * (x[d] - center[d]);
      return std::max(0.0, 1.0 - r2 / (radius * radius));
    }
    case Kind::rectangle: {
      double f = 1.0;
      for (int d = 0; d < D; ++d)
        if (d != axis) {
          const double s = (2.0 * x[d] - lo[d] - hi[d]) / (hi[d] - lo[d]);
          f *= std::max(0.0, 1.0 - s * s);
        }
      return f;
    }
  }
  return 0.0;
}

template <int D>
void VelocityBoundary<D>::add(int axis, int side, BoundaryRegion<D> region) {
  if (axis < 0 || axis >= D || side < 0 || side > 1)
    throw InputError(
        fmt::format("{}: boundary side (axis {}, side {}) does not exist in {}D", region.key, axis, side, D));
  regions_[axis][side].push_back(std::move(region));
}

template <int D>
void VelocityBoundary<D>::validate(double time) const {
  for (int a = 0; a < D; ++a)
    for (int s = 0; s < 2; ++s)
      for (const auto& r : regions_[a][s]) {
        if (geom_.periodic[a])
          throw InputError(
              fmt::format("{}: a boundary region on axis {}, which is periodic; make the axis "
                          "non-periodic (domain.periodic) or drop the region",
                          r.key, a));
        const auto& sh = r.shape;
        for (int d = 0; d < D; ++d) {
          if (d == a || sh.kind == RegionShape<D>::Kind::whole) continue;
          const double lo = sh.kind == RegionShape<D>::Kind::disc ? sh.center[d] - sh.radius : sh.lo[d];
          const double hi = sh.kind == RegionShape<D>::Kind::disc ? sh.center[d] + sh.radius : sh.hi[d];
          const double L = geom_.prob_hi[d] - geom_.prob_lo[d];
          if (!(hi > lo) || lo < geom_.prob_lo[d] - kTol * L || hi > geom_.prob_hi[d] + kTol * L)
            throw InputError(fmt::format(
                "{}: the region spans [{}, {}] along axis {}, which is not a non-empty part of its side "
                "[{}, {}]; move or shrink it",
                r.key, lo, hi, d, geom_.prob_lo[d], geom_.prob_hi[d]));
        }
      }
  if (!has_traction()) {
    // A closed box: the prescribed velocity must carry no net flux, or no divergence-free u exists.
    // Tolerance relative to the total |flux| through the boundary (round-off of the face sum).
    double gross = 0;
    for_each_side_face([&](int a, int s, const std::array<double, D>& x, double dA) {
      gross += std::abs(velocity(a, s, x, a, time)) * dA;
    });
    const double q = net_outflow(time);
    if (std::abs(q) > 1e-10 * gross + 1e-300) {
      std::string keys;
      for (int a = 0; a < D; ++a)
        for (int s = 0; s < 2; ++s)
          for (const auto& r : regions_[a][s]) keys += (keys.empty() ? "" : ", ") + r.key;
      throw InputError(
          fmt::format("{}: the prescribed boundary velocity has a net outflow of {} through a closed "
                      "box (no pressure/traction region); balance inflow and outflow or make one "
                      "region a pressure boundary",
                      keys.empty() ? std::string("boundary") : keys, q));
    }
  }
}

template <int D>
const BoundaryRegion<D>* VelocityBoundary<D>::region(int axis, int side,
                                                     const std::array<double, D>& x) const {
  const auto& rs = regions_[axis][side];
  for (auto it = rs.rbegin(); it != rs.rend(); ++it)
    if (it->shape.contains(x, axis)) return &*it;
  return nullptr;
}

template <int D>
BoundaryKind VelocityBoundary<D>::kind(int axis, int side, const std::array<double, D>& x) const {
  const BoundaryRegion<D>* r = region(axis, side, x);
  return r ? r->kind : BoundaryKind::wall;
}

template <int D>
bool VelocityBoundary<D>::has_traction() const {
  for (int a = 0; a < D; ++a)
    for (int s = 0; s < 2; ++s)
      for (const auto& r : regions_[a][s])
        if (r.kind == BoundaryKind::traction) return true;
  return false;
}

template <int D>
double VelocityBoundary<D>::velocity(int axis, int side, const std::array<double, D>& x, int c,
                                     double t) const {
  const BoundaryRegion<D>* r = region(axis, side, x);
  if (!r || r->kind != BoundaryKind::velocity) return 0.0;
  if (r->velocity) return r->velocity(x, c, t);
  if (c != axis) return 0.0;
  // Inflow speed along the inward normal: +e_axis on the low side, −e_axis on the high side.
  const double w = r->model ? r->model->value(t) : r->waveform ? r->waveform(t) : 1.0;
  const double prof = r->parabolic ? r->shape.parabola(x, axis) : 1.0;
  return (side == 0 ? 1.0 : -1.0) * r->speed * prof * w;
}

template <int D>
double VelocityBoundary<D>::pressure(int axis, int side, const std::array<double, D>& x, double t) const {
  const BoundaryRegion<D>* r = region(axis, side, x);
  if (!r || r->kind != BoundaryKind::traction) return 0.0;
  if (r->model) return r->model->value(t);
  return r->pressure_fn ? r->pressure_fn(x, t) : r->pressure;
}

template <int D>
template <class F>
void VelocityBoundary<D>::for_each_side_face(F&& f) const {
  for (int a = 0; a < D; ++a) {
    if (geom_.periodic[a]) continue;
    const double dA = geom_.cell_volume() / geom_.dx(a);
    for (int s = 0; s < 2; ++s) {
      amr::Box<D> layer = geom_.domain;
      layer.lo[a] = layer.hi[a] = s == 0 ? geom_.domain.lo[a] : geom_.domain.hi[a];
      amr::for_each_cell(layer, [&](const amr::IntVect<D>& i) { f(a, s, face_center(geom_, i, a, s), dA); });
    }
  }
}

template <int D>
double VelocityBoundary<D>::net_outflow(double t) const {
  double q = 0;
  for_each_side_face([&](int a, int s, const std::array<double, D>& x, double dA) {
    q += (s == 0 ? -1.0 : 1.0) * velocity(a, s, x, a, t) * dA;
  });
  return q;
}

template <int D>
double VelocityBoundary<D>::profile_integral(int axis, int side, const RegionShape<D>& shape,
                                             bool parabolic) const {
  double q = 0;
  for_each_side_face([&](int a, int s, const std::array<double, D>& x, double dA) {
    if (a == axis && s == side && shape.contains(x, a)) q += (parabolic ? shape.parabola(x, a) : 1.0) * dA;
  });
  return q;
}

template <int D>
ScalarBc<D> VelocityBoundary<D>::velocity_bc(int c) const {
  return [this, c](int axis, int side, const std::array<double, D>& x, double t) -> FaceBc {
    const BoundaryKind k = kind(axis, side, x);
    if (k == BoundaryKind::traction && c == axis) return {BcType::neumann, 0.0};
    if (k == BoundaryKind::slip)
      return c == axis ? FaceBc{BcType::dirichlet, 0.0} : FaceBc{BcType::neumann, 0.0};
    return {BcType::dirichlet, velocity(axis, side, x, c, t)};
  };
}

template <int D>
ScalarBc<D> VelocityBoundary<D>::pressure_like_bc(
    std::function<double(int, int, const std::array<double, D>&, double)> value) const {
  return [this, value = std::move(value)](int axis, int side, const std::array<double, D>& x,
                                          double t) -> FaceBc {
    if (kind(axis, side, x) == BoundaryKind::traction) return {BcType::dirichlet, value(axis, side, x, t)};
    return {BcType::neumann, 0.0};
  };
}

template <int D>
void extrapolate_outside_ghosts(amr::CellData<D>& q, const amr::Geometry<D>& geom, int c0, int nc) {
  const amr::Box<D> B = q.box();
  const amr::Box<D> dom = geom.domain;
  const int g = q.ghost();
  for (int d = 0; d < D; ++d) {
    if (geom.periodic[d]) continue;
    for (int side = 0; side < 2; ++side) {
      const int edge = side == 0 ? dom.lo[d] : dom.hi[d];
      if ((side == 0 ? B.lo[d] : B.hi[d]) != edge) continue;
      const int dir = side == 0 ? -1 : 1;
      // Axes after d are still unfilled outside the domain: stay inside it along them.
      amr::Box<D> slab = q.ghost_box();
      for (int e = d + 1; e < D; ++e)
        if (!geom.periodic[e]) {
          slab.lo[e] = std::max(slab.lo[e], dom.lo[e]);
          slab.hi[e] = std::min(slab.hi[e], dom.hi[e]);
        }
      const amr::IntVect<D> step = amr::IntVect<D>::unit(d) * dir;
      for (int k = 1; k <= g; ++k) {
        amr::Box<D> layer = slab;
        layer.lo[d] = layer.hi[d] = edge + dir * k;
        amr::for_each_cell(layer, [&](const amr::IntVect<D>& i) {
          if (k == 1) {
            bool tangential_inside = true;
            for (int e = 0; e < D; ++e)
              if (e != d && (i[e] < B.lo[e] || i[e] > B.hi[e])) tangential_inside = false;
            if (tangential_inside) return;  // set from the boundary condition
          }
          for (int c = c0; c < c0 + nc; ++c) q(i, c) = 2.0 * q(i - step, c) - q(i - step - step, c);
        });
      }
    }
  }
}

template <int D>
void clamp_outside_ghosts(amr::CellData<D>& q, const amr::Box<D>& region,
                          const std::array<bool, D>& periodic) {
  amr::for_each_cell(q.ghost_box(), [&](const amr::IntVect<D>& i) {
    amr::IntVect<D> j = i;
    bool outside = false;
    for (int d = 0; d < D; ++d) {
      if (periodic[d]) continue;
      if (j[d] < region.lo[d]) j[d] = region.lo[d], outside = true;
      if (j[d] > region.hi[d]) j[d] = region.hi[d], outside = true;
    }
    if (!outside) return;
    for (int c = 0; c < q.ncomp(); ++c) q(i, c) = q(j, c);
  });
}

template void extrapolate_outside_ghosts<2>(amr::CellData<2>&, const amr::Geometry<2>&, int, int);
template void extrapolate_outside_ghosts<3>(amr::CellData<3>&, const amr::Geometry<3>&, int, int);
template void clamp_outside_ghosts<2>(amr::CellData<2>&, const amr::Box<2>&, const std::array<bool, 2>&);
template void clamp_outside_ghosts<3>(amr::CellData<3>&, const amr::Box<3>&, const std::array<bool, 3>&);
template struct RegionShape<2>;
template struct RegionShape<3>;
template class VelocityBoundary<2>;
template class VelocityBoundary<3>;

}  // namespace valveflow::fluid
