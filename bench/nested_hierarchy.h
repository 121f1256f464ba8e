// The fixed hierarchies of the composite Poisson benchmarks: the unit square/cube with n cells per
// axis on level 0, ratio 2 (or `ratio`), each finer level over the middle half (per axis) of the one
// below, boxes of 32 cells per side; Dirichlet or periodic.
#pragma once

#include <algorithm>
#include <memory>

#include "amr/BoxList.h"
#include "amr/Hierarchy.h"

namespace valveflow::bench {

template <int D>
std::unique_ptr<amr::Hierarchy<D>> nested(int n, int levels, const Comm& comm, bool periodic = false,
                                          int ratio = 2) {
  using namespace valveflow::amr;
  std::array<double, D> lo{}, hi;
  hi.fill(1.0);
  std::array<bool, D> per;
  per.fill(periodic);
  const Box<D> dom(IntVect<D>::zero(), IntVect<D>::constant(n - 1));
  HierarchyParams<D> p;
  p.max_levels = levels;
  p.ratios.assign(std::max(levels - 1, 1), ratio);
  auto h = std::make_unique<Hierarchy<D>>(Geometry<D>(dom, lo, hi, per), p, comm);
  h->set_level(0, tile(dom, 32));
  // Level l covers the middle 2^-l of the domain per axis: cells [m/2 − w, m/2 + w) of level l−1's
  // m-cell index range, w = m/2^(l+1), refined.
  int m = n;  // cells per axis of the whole domain on level l−1
  for (int l = 1; l < levels; ++l, m *= ratio) {
    const int w = m / (1 << (l + 1));
    const Box<D> region(IntVect<D>::constant(m / 2 - w), IntVect<D>::constant(m / 2 + w - 1));
    h->set_level(l, tile(region.refine(ratio), 32));
  }
  return h;
}

}  // namespace valveflow::bench
