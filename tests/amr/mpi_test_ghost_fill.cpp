// Same-level ghost fill on 2 ranks: every ghost cell covered by another box or by a periodic image
// holds exactly the value of the cell it images; ghosts outside non-periodic sides are untouched.
// Run with boxes all on one rank and spread over both, so 1- and 2-rank fills are compared.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "amr/LevelData.h"

using namespace valveflow;
using namespace valveflow::amr;

namespace {
template <int D>
double field(const std::array<double, D>& x, int c) {
  double v = 1.0 + c;
  for (int d = 0; d < D; ++d) v *= std::sin(2 * M_PI * x[d] + 0.3 * (d + 1)) + 1.5;
  return v;
}

template <int D>
// only >= 0: fill_boundary of that component alone; the other's ghosts keep the sentinel.
// depth >= 0: the first `depth` ghost layers alone; the deeper ones keep the sentinel.
void check(const std::array<bool, D>& periodic, int ghost, bool spread, int only = -1, int depth = -1) {
  Comm comm;
  Box<D> dom(IntVect<D>::zero(), IntVect<D>::constant(15));
  std::array<double, D> lo{}, hi;
  hi.fill(1.0);
  Geometry<D> geom(dom, lo, hi, periodic);
  Layout<D> layout(tile(dom, 4));
  Owners owners(layout.size(), 0);
  if (spread)
    for (int b = 0; b < layout.size(); ++b) owners[b] = (b * 7 / 3) % comm.size();
  LevelData<D> f(layout, owners, 2, ghost, comm);
  const double sentinel = -12345.0;
  f.fill(sentinel);
  f.set(geom, field<D>);
  if (only >= 0)
    f.fill_boundary(geom, only, 1, depth);
  else
    f.fill_boundary(geom, 0, -1, depth);
  int checked = 0;
  for (int li = 0; li < f.num_local(); ++li) {
    const auto& p = f.patch(li);
    for (int c = 0; c < 2; ++c)
      for_each_cell(p.ghost_box(), [&](const IntVect<D>& i) {
        // Wrap periodic axes; cells outside a non-periodic side have no image.
        IntVect<D> w = i;
        bool outside = false;
        for (int d = 0; d < D; ++d) {
          const int L = dom.size(d);
          if (periodic[d])
            w[d] = ((w[d] % L) + L) % L;
          else if (w[d] < 0 || w[d] >= L)
            outside = true;
        }
        int layer = 0;  // the ghost layer of i (0 inside the box)
        for (int d = 0; d < D; ++d) layer = std::max({layer, p.box().lo[d] - i[d], i[d] - p.box().hi[d]});
        if (outside || (only >= 0 && c != only && layer > 0) || (depth >= 0 && layer > depth)) {
          ASSERT_EQ(p(i, c), sentinel) << i << " comp " << c;
        } else {
          ASSERT_EQ(p(i, c), field<D>(geom.center(w), c)) << i << " comp " << c;
          ++checked;
        }
      });
  }
  EXPECT_GT(comm.sum(static_cast<std::int64_t>(checked)), 0);
}
}  // namespace

TEST(GhostFill, PeriodicImagesAndNeighboursIn2DOnOneRank) { check<2>({true, true}, 3, false); }
TEST(GhostFill, PeriodicImagesAndNeighboursIn2DOnTwoRanks) { check<2>({true, true}, 3, true); }
TEST(GhostFill, MixedPeriodicity2DOnTwoRanks) { check<2>({true, false}, 2, true); }
TEST(GhostFill, PeriodicImagesAndNeighboursIn3DOnOneRank) { check<3>({true, false, true}, 2, false); }
TEST(GhostFill, PeriodicImagesAndNeighboursIn3DOnTwoRanks) { check<3>({true, false, true}, 2, true); }
TEST(GhostFill, GhostWiderThanABoxIn3DOnTwoRanks) { check<3>({true, true, true}, 5, true); }
TEST(GhostFill, OneComponentFillsThatComponentAloneOnTwoRanks) {
  check<2>({true, false}, 2, true, 1);
  check<3>({true, false, true}, 2, true, 0);
}

TEST(GhostFill, FirstLayersOnlyLeaveTheDeeperOnesOnTwoRanks) {
  check<2>({true, true}, 3, true, -1, 1);
  check<3>({true, false, true}, 4, true, 0, 2);
}

TEST(GhostFill, RankIndependentReductions) {
  Comm comm;
  Box<2> dom({0, 0}, {31, 31});
  Geometry<2> geom(dom, {0, 0}, {1, 1}, {true, true});
  Layout<2> layout(tile(dom, 8));
  Owners one(layout.size(), 0), spread(layout.size());
  for (int b = 0; b < layout.size(); ++b) spread[b] = b % comm.size();
  LevelData<2> a(layout, one, 1, 1, comm), b(layout, spread, 1, 1, comm);
  a.set(geom, field<2>);
  b.set(geom, field<2>);
  EXPECT_EQ(a.sum(0), b.sum(0));  // bit for bit: the sum runs in box order on every rank count
  EXPECT_EQ(a.max_abs(0), b.max_abs(0));
}
