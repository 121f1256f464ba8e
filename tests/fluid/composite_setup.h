// Fixed AMR hierarchies on [0,1]^D for the composite-operator and composite-solver tests, refined as a
// whole by an integer scale (every level's boxes and the base grid scale together), and small helpers.
#pragma once

#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "amr/Hierarchy.h"
#include "amr/LevelData.h"
#include "fluid/CompositeOperators.h"
#include "tests/amr/two_levels.h"

namespace valveflow::fluid::testing {

using amr::Box;
using amr::IntVect;
using amr::testing::cbox;  // a box from 3-vectors (the first D entries)

// boxes[l-1]: the boxes of level l in level-(l-1) index space of the scale-1 hierarchy with n0 cells.
template <int D>
struct Config {
  int n0 = 16;
  std::vector<int> ratios;
  std::vector<amr::BoxList<D>> boxes;
  std::array<bool, D> periodic{};
};

template <int D>
Box<D> scaled(const Box<D>& b, int s) {
  return Box<D>(b.lo * s, (b.hi + IntVect<D>::constant(1)) * s - IntVect<D>::constant(1));
}

// Level-l box b of the scale-1 configuration in level-l index space of the scale-s hierarchy: the
// scale applies once, the refinement ratios below level l do not change.
template <int D>
std::unique_ptr<amr::Hierarchy<D>> make_hierarchy(const Config<D>& c, int scale, Comm comm = Comm()) {
  std::array<double, D> lo{}, hi;
  hi.fill(1.0);
  const int n = c.n0 * scale;
  const Box<D> dom(IntVect<D>::zero(), IntVect<D>::constant(n - 1));
  amr::HierarchyParams<D> p;
  p.max_levels = 1 + static_cast<int>(c.boxes.size());
  p.ratios = c.ratios;
  p.ratios.resize(std::max<std::size_t>(p.ratios.size(), 1), 2);
  auto h = std::make_unique<amr::Hierarchy<D>>(amr::Geometry<D>(dom, lo, hi, c.periodic), p, comm);
  h->set_level(0, amr::testing::tile(dom, std::max(8, n / 2)));
  for (std::size_t l = 1; l <= c.boxes.size(); ++l) {
    amr::BoxList<D> fine;
    for (const auto& b : c.boxes[l - 1]) fine.push_back(scaled(b, scale).refine(c.ratios[l - 1]));
    h->set_level(static_cast<int>(l), fine);
  }
  return h;
}

// One field on every level of h.
template <int D>
struct Field {
  std::vector<amr::LevelData<D>> data;
  Field(const amr::Hierarchy<D>& h, int ncomp, int ghost) {
    for (int l = 0; l < h.num_levels(); ++l)
      data.emplace_back(h.level(l).layout, h.level(l).owners, ncomp, ghost, h.comm());
  }
  LevelFields<D> ptrs() {
    LevelFields<D> p;
    for (auto& d : data) p.push_back(&d);
    return p;
  }
  void set(const amr::Hierarchy<D>& h, const std::function<double(const std::array<double, D>&, int)>& f) {
    for (int l = 0; l < h.num_levels(); ++l) data[l].set(h.level(l).geom, f);
  }
};

// Calls f(l, li, cell) for every uncovered valid cell of this rank.
template <int D, typename F>
void for_each_uncovered(const amr::Hierarchy<D>& h, const Field<D>& q, F&& f) {
  for (int l = 0; l < h.num_levels(); ++l) {
    amr::BoxList<D> cov;
    if (l < h.finest_level()) cov = amr::coarsen(h.level(l + 1).layout.boxes(), h.ratio(l + 1));
    for (int li = 0; li < q.data[l].num_local(); ++li)
      amr::for_each_cell(q.data[l].patch(li).box(), [&](const IntVect<D>& i) {
        if (!amr::contains(cov, i)) f(l, li, i);
      });
  }
}

// True when uncovered cell i of level l has a face neighbour across a coarse-fine interface: a
// covered cell (coarse side) or a cell outside level l inside the domain (fine side).
template <int D>
bool at_interface(const amr::Hierarchy<D>& h, int l, const IntVect<D>& i) {
  const auto& g = h.level(l).geom;
  amr::BoxList<D> cov;
  if (l < h.finest_level()) cov = amr::coarsen(h.level(l + 1).layout.boxes(), h.ratio(l + 1));
  for (int d = 0; d < D; ++d)
    for (int s : {-1, 1}) {
      IntVect<D> n = i + IntVect<D>::unit(d) * s;
      if (!g.periodic[d] && (n[d] < g.domain.lo[d] || n[d] > g.domain.hi[d])) continue;
      const int N = g.domain.size(d);
      n[d] = ((n[d] % N) + N) % N;
      if (amr::contains(cov, n) || !amr::contains(h.level(l).layout.boxes(), n)) return true;
    }
  return false;
}

}  // namespace valveflow::fluid::testing
