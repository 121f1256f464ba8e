#include "fluid/BoundaryState.h"

#include <cmath>

namespace valveflow::fluid {

using amr::Box;
using amr::CellData;
using amr::IntVect;
using amr::LevelData;

template <int D>
BoundaryState<D>::BoundaryState(VelocityBoundary<D> boundary) : boundary_(std::move(boundary)) {
  for (int c = 0; c < D; ++c) vel_bc_[c] = boundary_.velocity_bc(c);
  boundary_.for_each_region([this](int, int, const BoundaryRegion<D>& r) {
    if (r.kind == BoundaryKind::traction && r.stabilize_backflow) has_backflow_ = true;
  });
  p_bc_ = boundary_.pressure_like_bc([this](int a, int s, const std::array<double, D>& x, double t) {
    return boundary_.pressure(a, s, x, t) + backflow(a, s, x);
  });
  // φ: the datum depends on which projection is solved (§9.1); the types do not.
  phi_bc_ = boundary_.pressure_like_bc([this](int a, int s, const std::array<double, D>& x, double t) {
    switch (phi_data_) {
      case PhiData::zero:
        return 0.0;
      case PhiData::increment:
        return boundary_.pressure(a, s, x, t) - boundary_.pressure(a, s, x, t - dt_);
      case PhiData::full:
        return boundary_.pressure(a, s, x, t) + backflow(a, s, x);
    }
    return 0.0;
  });
}

template <int D>
bool BoundaryState<D>::any_physical() const {
  for (int d = 0; d < D; ++d)
    if (!boundary_.geometry().periodic[d]) return true;
  return false;
}

template <int D>
std::int64_t BoundaryState<D>::key(int axis, int side, const std::array<double, D>& x) const {
  std::int64_t k = 0;
  for (int d = D - 1; d >= 0; --d) {
    if (d == axis) continue;
    k = k * key_n_[d] + std::llround((x[d] - key_lo_[d]) / key_q_[d]);
  }
  return (k * D + axis) * 2 + side;
}

template <int D>
ScalarBc<D> BoundaryState<D>::helmholtz_bc(int c) const {
  return [this, c](int a, int s, const std::array<double, D>& x, double t) {
    FaceBc b = vel_bc_[c](a, s, x, t);
    if (use_correction_ && b.type == BcType::dirichlet && a != c) {
      const auto it = correction_[c].find(key(a, s, x));
      if (it != correction_[c].end()) b.value += it->second;
    }
    return b;
  };
}

template <int D>
void BoundaryState<D>::fill_velocity_patch(CellData<D>& q, const amr::Geometry<D>& geom, double time, int c0,
                                           int nc) const {
  for (int c = c0; c < c0 + nc; ++c) fill_bc_ghosts(q, c, geom, vel_bc_[c], time);
  extrapolate_outside_ghosts(q, geom, c0, nc);
}

template <int D>
void BoundaryState<D>::fill_scalar_patch(CellData<D>& q, const amr::Geometry<D>& geom, const ScalarBc<D>& bc,
                                         double time, int c) {
  fill_bc_ghosts(q, c, geom, bc, time);
  extrapolate_outside_ghosts(q, geom, c, 1);
}

template <int D>
amr::PhysicalBoundaryFill<D> BoundaryState<D>::velocity_fill() const {
  return [this](CellData<D>& q, const amr::Geometry<D>& geom, double time, int c0, int nc) {
    fill_velocity_patch(q, geom, time, c0, nc);
  };
}

template <int D>
amr::PhysicalBoundaryFill<D> BoundaryState<D>::scalar_fill(ScalarBc<D> bc) {
  return [bc = std::move(bc)](CellData<D>& q, const amr::Geometry<D>& geom, double time, int c0, int nc) {
    for (int c = c0; c < c0 + nc; ++c) fill_scalar_patch(q, geom, bc, time, c);
  };
}

template <int D>
void BoundaryState<D>::set_face_velocities(FaceField<D>& u, const amr::Level<D>& level, double time) const {
  u.fill_boundary(level.geom);
  const auto& geom = level.geom;
  for (int d = 0; d < D; ++d) {
    Box<D> region = geom.domain;
    region.hi[d] += 1;
    for (int li = 0; li < u.num_local(); ++li) {
      CellData<D>& f = u[d].patch(li);
      if (!geom.periodic[d])
        for_each_boundary_face(level.layout[u[d].box_index(li)], geom,
                               [&](int a, int side, const IntVect<D>& i) {
                                 if (a != d) return;
                                 const FaceBc b = vel_bc_[d](a, side, face_center(geom, i, a, side), time);
                                 if (b.type == BcType::dirichlet) f(i + IntVect<D>::unit(d) * side) = b.value;
                               });
      clamp_outside_ghosts<D>(f, region, geom.periodic);
    }
  }
}

template <int D>
void BoundaryState<D>::set_face_states(amr::FaceData<D>& q_face, const Box<D>& box,
                                       const amr::Geometry<D>& geom, double time) const {
  for_each_boundary_face(box, geom, [&](int a, int side, const IntVect<D>& i) {
    const auto x = face_center(geom, i, a, side);
    const IntVect<D> f = i + IntVect<D>::unit(a) * side;
    for (int c = 0; c < D; ++c) {
      const FaceBc b = vel_bc_[c](a, side, x, time);
      if (b.type == BcType::dirichlet) q_face[a](f, c) = b.value;
    }
  });
}

template <int D>
void BoundaryState<D>::set_keys(const amr::Geometry<D>& finest) {
  for (int d = 0; d < D; ++d) {
    key_lo_[d] = finest.prob_lo[d];
    key_q_[d] = 0.5 * finest.dx(d);
    key_n_[d] = 2 * static_cast<std::int64_t>(finest.domain.size(d)) + 2;
  }
}

template <int D>
void BoundaryState<D>::begin_correction(const amr::Geometry<D>& finest) {
  for (auto& m : correction_) m.clear();
  use_correction_ = true;
  set_keys(finest);
}

template <int D>
void BoundaryState<D>::begin_backflow(const amr::Geometry<D>& finest) {
  backflow_.clear();
  set_keys(finest);
}

template <int D>
void BoundaryState<D>::add_backflow(const LevelData<D>& u_level, const amr::Geometry<D>& geom, double rho) {
  // §9.3: inflow through a traction face takes the total pressure p_b as its datum, the static one
  // being p_b − (ρ/2)(u·n)². Faces with outflow keep p_b (no entry).
  for (int li = 0; li < u_level.num_local(); ++li) {
    const CellData<D>& u = u_level.patch(li);
    for_each_boundary_face(u.box(), geom, [&](int a, int side, const IntVect<D>& i) {
      const auto x = face_center(geom, i, a, side);
      const BoundaryRegion<D>* r = boundary_.region(a, side, x);
      if (r == nullptr || r->kind != BoundaryKind::traction || !r->stabilize_backflow) return;
      const double un = side == 1 ? u(i, a) : -u(i, a);  // outward normal velocity
      if (un < 0) backflow_[key(a, side, x)] = -0.5 * rho * un * un;
    });
  }
}

template <int D>
double BoundaryState<D>::backflow(int axis, int side, const std::array<double, D>& x) const {
  if (backflow_.empty()) return 0.0;
  const auto it = backflow_.find(key(axis, side, x));
  return it == backflow_.end() ? 0.0 : it->second;
}

template <int D>
void BoundaryState<D>::add_correction(const LevelData<D>& phi_lag, const amr::Geometry<D>& geom, double dt,
                                      double rho) {
  // docs/numerics.md §9.1: u*·τ = u_b·τ + (Δt/ρ) ∂φ/∂τ, the centred tangential difference of the lagged φ in
  // the cell next to the face, so that u^{n+1} = u* − (Δt/ρ)Gφ keeps u·τ ≈ u_b·τ.
  for (int li = 0; li < phi_lag.num_local(); ++li) {
    const CellData<D>& phi = phi_lag.patch(li);
    for_each_boundary_face(phi.box(), geom, [&](int a, int side, const IntVect<D>& i) {
      const auto x = face_center(geom, i, a, side);
      for (int c = 0; c < D; ++c) {
        if (c == a || vel_bc_[c](a, side, x, 0.0).type != BcType::dirichlet) continue;
        const IntVect<D> e = IntVect<D>::unit(c);
        correction_[c][key(a, side, x)] = dt / rho * (phi(i + e) - phi(i - e)) / (2.0 * geom.dx(c));
      }
    });
  }
}

template <int D>
void BoundaryState<D>::fringe_force(LevelData<D>& fringe, const LevelData<D>& u_n,
                                    const amr::Geometry<D>& geom, double t, double dt, double rho,
                                    int width) const {
  // (2.58)–(2.61): u_presc is the side's velocity evaluated at the cell centre: a profile depends on the
  // tangential coordinates only, and an exact-solution callback then gives the exact interior value, so
  // the fringe does not pull the O(h) face-to-centre difference into the solution.
  const double kappa = 0.5 * rho / dt;
  fringe.fill(0.0);
  for (int li = 0; li < fringe.num_local(); ++li) {
    CellData<D>& f = fringe.patch(li);
    const CellData<D>& u = u_n.patch(li);
    amr::for_each_cell(f.box(), [&](const IntVect<D>& i) {
      for (int a = 0; a < D; ++a) {
        if (geom.periodic[a]) continue;
        for (int side = 0; side < 2; ++side) {
          const int dist = side == 0 ? i[a] - geom.domain.lo[a] : geom.domain.hi[a] - i[a];
          if (dist >= width) continue;
          const auto x = geom.center(i);
          for (int c = 0; c < D; ++c) {
            const FaceBc b = vel_bc_[c](a, side, x, t + dt);
            if (b.type == BcType::dirichlet) f(i, c) = kappa * (b.value - u(i, c));
          }
        }
      }
    });
  }
}

template class BoundaryState<2>;
template class BoundaryState<3>;

}  // namespace valveflow::fluid
