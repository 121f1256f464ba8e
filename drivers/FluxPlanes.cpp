#include "drivers/FluxPlanes.h"

#include <fmt/format.h>

#include <cmath>
#include <memory>

#include "amr/Error.h"
#include "amr/PointSampler.h"

namespace valveflow::driver {

KeyDecl flux_planes_key() {
  return doubles_key(
      "flow.flux_planes", {}, "-",
      "regions whose volume flux the time series records as flux_plane_0, ...: per region axis, "
      "position, tangential lower corner, tangential upper corner (2 + 2(dim − 1) numbers), e.g. "
      "[0, 0.5, 0.0, 0.25] for x = 0.5, 0 ≤ y ≤ 0.25");
}

KeyDecl pressure_planes_key() {
  return doubles_key(
      "flow.pressure_planes", {}, "-",
      "regions, as flow.flux_planes gives them, whose mean pressure p^{n+½} (∫p dA / area) the "
      "time series records as pressure_plane_0, ...");
}

std::vector<FluxPlane> parse_flux_planes(const Scene& scene, const std::string& key) {
  const int D = scene.dim();
  const auto& v = scene.get_doubles(key);
  const std::size_t per = 2 + 2 * static_cast<std::size_t>(D - 1);
  const std::string where = scene.where(key);
  if (v.size() % per != 0)
    throw InputError(
        fmt::format("{}: {} holds {} numbers per region (axis, position, {} lower "
                    "and {} upper tangential coordinates), got {} numbers",
                    where, key, per, D - 1, D - 1, v.size()));
  const auto& lo = scene.get_doubles("domain.lo");
  const auto& hi = scene.get_doubles("domain.hi");
  std::vector<FluxPlane> out;
  for (std::size_t r = 0; r < v.size(); r += per) {
    FluxPlane p;
    const double a = v[r];
    if (a != std::round(a) || a < 0 || a >= D)
      throw InputError(
          fmt::format("{}: {}: region {} has axis {}; it must be 0 … {}", where, key, r / per, a, D - 1));
    p.axis = static_cast<int>(a);
    p.at = v[r + 1];
    if (p.at < lo[p.axis] || p.at > hi[p.axis])
      throw InputError(fmt::format("{}: {}: region {} lies at {} = {}, outside the domain [{}, {}]", where,
                                   key, r / per, "xyz"[p.axis], p.at, lo[p.axis], hi[p.axis]));
    int t = 0;
    for (int d = 0; d < D; ++d) {
      if (d == p.axis) continue;
      const double l = v[r + 2 + t], h = v[r + 2 + (D - 1) + t];
      if (!(h > l) || l < lo[d] || h > hi[d])
        throw InputError(
            fmt::format("{}: {}: region {} spans [{}, {}] along {}; it must be a non-empty interval "
                        "inside the domain [{}, {}]",
                        where, key, r / per, l, h, "xyz"[d], lo[d], hi[d]));
      p.lo.push_back(l);
      p.hi.push_back(h);
      ++t;
    }
    out.push_back(std::move(p));
  }
  return out;
}

void validate_flux_planes(const Scene& scene) {
  parse_flux_planes(scene, "flow.flux_planes");
  parse_flux_planes(scene, "flow.pressure_planes");
}

namespace {

// Sample points of planar regions and their area weights, plane after plane.
template <int D>
struct Samples {
  std::vector<std::array<double, D>> x;
  std::vector<double> w;
  std::vector<int> plane, axis;
};

// The midpoint rule at half the finest spacing over each region (the disc's rim weighted by the part
// of each sample's square inside it).
template <int D>
std::shared_ptr<Samples<D>> samples_of(const std::vector<FluxPlane>& ps,
                                       const fluid::INSHierarchyIntegrator<D>& ins) {
  auto s = std::make_shared<Samples<D>>();
  const auto& h = ins.hierarchy();
  const double dxf = h.geometry(h.max_levels() - 1).dx(0);
  for (std::size_t k = 0; k < ps.size(); ++k) {
    const FluxPlane& p = ps[k];
    std::array<int, D> m{};
    std::array<double, D> step{};
    m.fill(1);
    double area = 1;
    int t = 0;
    for (int d = 0; d < D; ++d) {
      if (d == p.axis) continue;
      m[d] = std::max(2, static_cast<int>(std::ceil((p.hi[t] - p.lo[t]) / (0.5 * dxf))));
      step[d] = (p.hi[t] - p.lo[t]) / m[d];
      area *= step[d];
      ++t;
    }
    amr::IntVect<D> lo = amr::IntVect<D>::constant(0), hi;
    for (int d = 0; d < D; ++d) hi[d] = m[d] - 1;
    amr::for_each_cell(amr::Box<D>(lo, hi), [&](const amr::IntVect<D>& i) {
      std::array<double, D> x{};
      int tt = 0;
      for (int d = 0; d < D; ++d) {
        if (d == p.axis) {
          x[d] = p.at;
          continue;
        }
        x[d] = p.lo[tt++] + (i[d] + 0.5) * step[d];
      }
      double share = 1;  // the part of the sample's square inside the disc
      if (p.radius > 0) {
        int inside = 0;
        constexpr int sub = 4;
        for (int a = 0; a < sub; ++a)
          for (int b = 0; b < sub; ++b) {
            double r2 = 0;
            int t2 = 0;
            for (int d = 0; d < D; ++d) {
              if (d == p.axis) continue;
              const double o = (t2 == 0 ? a : b) + 0.5;
              const double y = x[d] + (o / sub - 0.5) * step[d] - 0.5 * (p.lo[t2] + p.hi[t2]);
              r2 += y * y;
              ++t2;
            }
            inside += r2 <= p.radius * p.radius;
          }
        share = static_cast<double>(inside) / (sub * sub);
        if (inside == 0) return;
      }
      s->x.push_back(x);
      s->w.push_back(area * share);
      s->plane.push_back(static_cast<int>(k));
      s->axis.push_back(p.axis);
    });
  }
  return s;
}

// Component c of field f (c < 0: each sample's plane axis) at the samples, collectively.
template <int D>
std::vector<double> sampled(const Samples<D>& s, const fluid::INSHierarchyIntegrator<D>& in, int f, int nc) {
  const auto& hh = in.hierarchy();
  std::vector<const amr::Level<D>*> levels;
  std::vector<const amr::LevelData<D>*> u;
  for (int l = 0; l < hh.num_levels(); ++l) {
    levels.push_back(&hh.level(l));
    u.push_back(&in.fields()(f, l));
  }
  return amr::PointSampler<D>(levels, s.x).sample(u, 0, nc);
}

}  // namespace

template <int D>
std::function<std::vector<double>()> plane_fluxes(const std::vector<FluxPlane>& ps,
                                                  const fluid::INSHierarchyIntegrator<D>& ins) {
  const auto s = samples_of<D>(ps, ins);
  const fluid::INSHierarchyIntegrator<D>* in = &ins;
  const auto n = ps.size();
  return [s, in, n] {
    const std::vector<double> v = sampled<D>(*s, *in, in->velocity_field(), D);
    std::vector<double> q(n, 0.0);
    for (std::size_t j = 0; j < s->x.size(); ++j) q[s->plane[j]] += s->w[j] * v[j * D + s->axis[j]];
    return q;
  };
}

template <int D>
std::function<std::vector<double>()> plane_pressures(const std::vector<FluxPlane>& ps,
                                                     const fluid::INSHierarchyIntegrator<D>& ins) {
  const auto s = samples_of<D>(ps, ins);
  std::vector<double> area(ps.size(), 0.0);
  for (std::size_t j = 0; j < s->x.size(); ++j) area[s->plane[j]] += s->w[j];
  const fluid::INSHierarchyIntegrator<D>* in = &ins;
  return [s, in, area] {
    const std::vector<double> p = sampled<D>(*s, *in, in->pressure_field(), 1);
    std::vector<double> m(area.size(), 0.0);
    for (std::size_t j = 0; j < s->x.size(); ++j) m[s->plane[j]] += s->w[j] * p[j];
    for (std::size_t k = 0; k < m.size(); ++k) m[k] /= area[k];
    return m;
  };
}

template <int D>
FluidExtras flux_planes(const Scene& scene, const fluid::INSHierarchyIntegrator<D>& ins) {
  FluidExtras e;
  const std::vector<FluxPlane> ps = parse_flux_planes(scene, "flow.flux_planes");
  if (ps.empty()) return e;
  for (std::size_t k = 0; k < ps.size(); ++k) e.columns.push_back(fmt::format("flux_plane_{}", k));
  e.values = plane_fluxes<D>(ps, ins);
  return e;
}

template <int D>
FluidExtras pressure_planes(const Scene& scene, const fluid::INSHierarchyIntegrator<D>& ins) {
  FluidExtras e;
  const std::vector<FluxPlane> ps = parse_flux_planes(scene, "flow.pressure_planes");
  if (ps.empty()) return e;
  for (std::size_t k = 0; k < ps.size(); ++k) e.columns.push_back(fmt::format("pressure_plane_{}", k));
  e.values = plane_pressures<D>(ps, ins);
  return e;
}

template std::function<std::vector<double>()> plane_fluxes<2>(const std::vector<FluxPlane>&,
                                                              const fluid::INSHierarchyIntegrator<2>&);
template std::function<std::vector<double>()> plane_fluxes<3>(const std::vector<FluxPlane>&,
                                                              const fluid::INSHierarchyIntegrator<3>&);
template std::function<std::vector<double>()> plane_pressures<2>(const std::vector<FluxPlane>&,
                                                                 const fluid::INSHierarchyIntegrator<2>&);
template std::function<std::vector<double>()> plane_pressures<3>(const std::vector<FluxPlane>&,
                                                                 const fluid::INSHierarchyIntegrator<3>&);
template FluidExtras flux_planes<2>(const Scene&, const fluid::INSHierarchyIntegrator<2>&);
template FluidExtras flux_planes<3>(const Scene&, const fluid::INSHierarchyIntegrator<3>&);
template FluidExtras pressure_planes<2>(const Scene&, const fluid::INSHierarchyIntegrator<2>&);
template FluidExtras pressure_planes<3>(const Scene&, const fluid::INSHierarchyIntegrator<3>&);

}  // namespace valveflow::driver
