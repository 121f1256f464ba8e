#include "drivers/SceneHierarchy.h"

#include <cmath>

#include "amr/CopyPlan.h"

namespace valveflow::driver {

template <int D>
amr::Geometry<D> scene_geometry(const Scene& scene) {
  const auto cells = scene.base_cells();
  const auto& lo = scene.get_doubles("domain.lo");
  const auto& hi = scene.get_doubles("domain.hi");
  const auto per = scene.get_bools("domain.periodic");
  amr::IntVect<D> top;
  std::array<double, D> plo, phi;
  std::array<bool, D> periodic;
  for (int d = 0; d < D; ++d) {
    top[d] = cells[d] - 1;
    plo[d] = lo[d];
    phi[d] = hi[d];
    periodic[d] = per[d];
  }
  return amr::Geometry<D>(amr::Box<D>(amr::IntVect<D>::zero(), top), plo, phi, periodic);
}

template <int D>
amr::HierarchyParams<D> scene_hierarchy_params(const Scene& scene) {
  amr::HierarchyParams<D> p;
  p.max_levels = static_cast<int>(scene.get_int("amr.levels"));
  p.ratios.assign(std::max(0, p.max_levels - 1), static_cast<int>(scene.get_int("amr.ratio")));
  p.blocking_factor = static_cast<int>(scene.get_int("amr.blocking_factor"));
  p.max_box_size = static_cast<int>(scene.get_int("amr.max_box_size"));
  p.efficiency = scene.get_double("amr.efficiency");
  p.nesting_buffer = static_cast<int>(scene.get_int("amr.nesting_buffer"));
  p.tag_buffer = static_cast<int>(scene.get_int("amr.tag_buffer"));
  p.split_for_ranks = scene.get_bool("amr.split_for_ranks");
  const auto regions = scene.refine_regions();
  if (!regions.empty()) {
    p.fixed_boxes.resize(p.max_levels);
    amr::Geometry<D> g = scene_geometry<D>(scene);
    std::vector<amr::Geometry<D>> geoms{g};
    for (int l = 1; l < p.max_levels; ++l) geoms.push_back(geoms.back().refine(p.ratios[l - 1]));
    for (const auto& r : regions) {
      if (r.level < 1 || r.level >= p.max_levels)
        throw InputError(scene.where("amr.refine_boxes") + ": refine box names level " +
                         std::to_string(r.level) + ", but amr.levels = " + std::to_string(p.max_levels) +
                         " allows levels 1.." + std::to_string(p.max_levels - 1));
      const amr::Geometry<D>& gl = geoms[r.level];
      const int bf = p.blocking_factor;
      amr::Box<D> b;
      for (int d = 0; d < D; ++d) {
        const double h = gl.dx(d);
        const int lo = static_cast<int>(std::floor((r.lo[d] - gl.prob_lo[d]) / h + 1e-9));
        const int hi = static_cast<int>(std::ceil((r.hi[d] - gl.prob_lo[d]) / h - 1e-9)) - 1;
        b.lo[d] = amr::floor_div(lo, bf) * bf;
        b.hi[d] = (amr::floor_div(hi, bf) + 1) * bf - 1;
      }
      if (!gl.domain.contains(b))
        throw InputError(scene.where("amr.refine_boxes") + ": refine box on level " +
                         std::to_string(r.level) + " reaches outside the domain");
      p.fixed_boxes[r.level].push_back(b);
    }
    // A region names the finest level that must cover it: every coarser level (but 0) covers it too,
    // with amr.nesting_buffer cells of its own around the finer level (proper nesting), aligned to
    // the blocking factor and clipped to the domain. Without this a region for level 2 alone made
    // no level at all, and a level-2 region outside the level-1 ones was cut away by the nesting.
    for (int l = p.max_levels - 1; l >= 2; --l) {
      if (p.fixed_boxes[l].empty()) continue;
      const int bf = p.blocking_factor;
      for (const auto& fine : p.fixed_boxes[l]) {
        amr::Box<D> c = fine.coarsen(p.ratios[l - 1]).grow(p.nesting_buffer);
        for (int d = 0; d < D; ++d) {
          c.lo[d] = amr::floor_div(c.lo[d], bf) * bf;
          c.hi[d] = (amr::floor_div(c.hi[d], bf) + 1) * bf - 1;
        }
        // Beyond a periodic side the buffer wraps to the other side (the nesting domain does too).
        const amr::Geometry<D>& gc = geoms[l - 1];
        for (const auto& s : amr::CopyPlan<D>::periodic_shifts(&gc)) {
          const amr::Box<D> piece = c.shift(s) & gc.domain;
          if (!piece.empty() && !amr::covers(p.fixed_boxes[l - 1], piece))
            p.fixed_boxes[l - 1].push_back(piece);
        }
      }
      p.fixed_boxes[l - 1] = amr::make_disjoint(p.fixed_boxes[l - 1]);
    }
    for (auto& boxes : p.fixed_boxes) boxes = amr::make_disjoint(boxes);
  }
  return p;
}

double finest_spacing(const Scene& scene) {
  const double extent = scene.get_doubles("domain.hi")[0] - scene.get_doubles("domain.lo")[0];
  const double fine = static_cast<double>(scene.get_int("grid.n")) *
                      std::pow(static_cast<double>(scene.get_int("amr.ratio")),
                               static_cast<double>(scene.get_int("amr.levels") - 1));
  return extent / fine;
}

template amr::Geometry<2> scene_geometry<2>(const Scene&);
template amr::Geometry<3> scene_geometry<3>(const Scene&);
template amr::HierarchyParams<2> scene_hierarchy_params<2>(const Scene&);
template amr::HierarchyParams<3> scene_hierarchy_params<3>(const Scene&);

}  // namespace valveflow::driver
