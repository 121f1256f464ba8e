// Cases for LevelData::sum_boundary, the additive ghost exchange (the reverse of fill_boundary): a
// "spread" of point sources through 4×…×4 stencils into the cells of each patch and its ghosts,
// summed into the owners, against the same spread into one box that holds the whole domain.
#pragma once

#include <array>
#include <cmath>
#include <type_traits>
#include <vector>

#include "amr/Level.h"
#include "amr/LevelData.h"

namespace valveflow::amr::testing {

template <int D>
Level<D> tiled_level(int n, int tile_size, const std::array<bool, D>& periodic, Comm comm) {
  Level<D> L;
  std::array<double, D> lo{}, hi;
  hi.fill(1.0);
  L.geom = Geometry<D>(Box<D>(IntVect<D>::zero(), IntVect<D>::constant(n - 1)), lo, hi, periodic);
  L.layout = Layout<D>(tile(L.geom.domain, tile_size));
  L.comm = comm;
  L.owners.resize(L.layout.size());
  for (int b = 0; b < L.layout.size(); ++b) L.owners[b] = b % comm.size();
  return L;
}

// Deterministic points spread over the domain, and a stencil weight that is not symmetric (so a
// shifted or mirrored contribution shows).
template <int D>
std::vector<std::array<double, D>> test_points(int count) {
  std::vector<std::array<double, D>> pts;
  for (int k = 0; k < count; ++k) {
    std::array<double, D> x;
    for (int d = 0; d < D; ++d) x[d] = std::fmod(0.137 + 0.618034 * (k + 1) * (d + 1.3), 1.0);
    pts.push_back(x);
  }
  return pts;
}

// Adds to every cell of `region` within the 4-point support of x (cells whose index is within
// [⌊x/h − ½⌋ − 1, ⌊x/h − ½⌋ + 2] per axis) a weight w(offsets); with `wrap` also to the periodic
// images of the support (a box that holds the whole domain), without it the support as it is (the
// patch that holds x, into its ghosts: what a spread does before the ghost sum).
template <int D>
void deposit(CellData<D>& patch, const Box<D>& region, const Geometry<D>& g,
             const std::type_identity_t<std::array<double, D>>& x, double strength, bool wrap) {
  IntVect<D> base;
  for (int d = 0; d < D; ++d) base[d] = static_cast<int>(std::floor(x[d] / g.dx(d) - 0.5)) - 1;
  const Box<D> support(base, base + IntVect<D>::constant(3));
  // Every periodic image of the support that meets the region.
  std::vector<IntVect<D>> shifts{IntVect<D>::zero()};
  for (int d = 0; d < D && wrap; ++d) {
    if (!g.periodic[d]) continue;
    std::vector<IntVect<D>> more;
    for (const auto& s : shifts)
      for (int k : {-1, 1}) more.push_back(s + IntVect<D>::unit(d) * (k * g.domain.size(d)));
    shifts.insert(shifts.end(), more.begin(), more.end());
  }
  for (const auto& s : shifts) {
    const Box<D> img = support.shift(s) & region;
    for_each_cell(img, [&](const IntVect<D>& i) {
      double w = strength;
      for (int d = 0; d < D; ++d) w *= 1.0 + 0.25 * (i[d] - s[d] - base[d]) + 0.01 * d;
      patch(i) += w;
    });
  }
}

// The local patch of f whose valid box holds the cell of x, or -1.
template <int D>
int holder(const LevelData<D>& f, const Geometry<D>& g,
           const std::type_identity_t<std::array<double, D>>& x) {
  IntVect<D> i;
  for (int d = 0; d < D; ++d) i[d] = static_cast<int>(std::floor(x[d] / g.dx(d)));
  for (int li = 0; li < f.num_local(); ++li)
    if (f.patch(li).box().contains(i)) return li;
  return -1;
}

}  // namespace valveflow::amr::testing
