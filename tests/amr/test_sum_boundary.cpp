// LevelData::sum_boundary, the additive ghost exchange: point sources deposited into each patch and its
// ghosts, then summed into their owners, give the deposit into one box holding the whole domain, to
// round-off (periodic and walled, 2D and 3D); it is the adjoint of fill_boundary; ghosts that no box
// covers are dropped.
#include <gtest/gtest.h>

#include <cmath>

#include "sum_boundary_cases.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::amr::testing;

namespace {

template <int D>
void spread_matches_one_box(bool periodic) {
  std::array<bool, D> per;
  per.fill(periodic);
  const Level<D> L = tiled_level<D>(32, 8, per, Comm());
  const Level<D> one = tiled_level<D>(32, 32, per, Comm());
  LevelData<D> f(L.layout, L.owners, 1, 2, L.comm), g(one.layout, one.owners, 1, 2, one.comm);
  const auto pts = test_points<D>(40);
  for (const auto& x : pts) {
    const int li = holder(f, L.geom, x);
    deposit(f.patch(li), f.patch(li).ghost_box(), L.geom, x, 1.0, false);
    // The whole domain in one box: its periodic images wrap into its own cells.
    deposit(g.patch(0), g.patch(0).box(), one.geom, x, 1.0, true);
  }
  f.sum_boundary(L.geom);
  double diff = 0, size = 0;
  for (int li = 0; li < f.num_local(); ++li)
    for_each_cell(f.patch(li).box(), [&](const IntVect<D>& i) {
      diff = std::max(diff, std::abs(f.patch(li)(i) - g.patch(0)(i)));
      size = std::max(size, std::abs(g.patch(0)(i)));
    });
  EXPECT_GT(size, 1.0);
  EXPECT_LT(diff, 1e-13 * size) << D << "D " << (periodic ? "periodic" : "walled");
  // Walled: the part of each support beyond the sides is dropped, as in the one-box deposit.
  EXPECT_NEAR(f.sum(0), g.sum(0), 1e-12 * std::abs(g.sum(0)));
}

// Σ_valid a·(S g) = Σ_valid a·g + Σ_ghosts (F a)·g, F the ghost fill, S the ghost sum: S is the
// adjoint of F.
template <int D>
void is_the_adjoint_of_the_ghost_fill(bool periodic) {
  std::array<bool, D> per;
  per.fill(periodic);
  const Level<D> L = tiled_level<D>(16, 8, per, Comm());
  LevelData<D> a(L.layout, L.owners, 1, 2, L.comm), g(L.layout, L.owners, 1, 2, L.comm);
  for (int li = 0; li < a.num_local(); ++li) {
    int k = 0;
    for_each_cell(a.patch(li).ghost_box(), [&](const IntVect<D>& i) {
      a.patch(li)(i) = std::sin(0.3 * i[0] + 0.7 * i[D - 1] + li);
      g.patch(li)(i) = std::cos(0.11 * (k++) + 0.5 * li);
    });
  }
  a.fill_boundary(L.geom);  // F a: the ghosts the fill sets; the others keep their values
  double lhs = 0, rhs = 0;
  for (int li = 0; li < a.num_local(); ++li) {
    const auto& pa = a.patch(li);
    const auto& pg = g.patch(li);
    for_each_cell(pa.box(), [&](const IntVect<D>& i) { rhs += pa(i) * pg(i); });
    // Ghosts that a box covers: only those take part in either exchange.
    for_each_cell(pa.ghost_box(), [&](const IntVect<D>& i) {
      if (pa.box().contains(i)) return;
      IntVect<D> p = i;
      for (int d = 0; d < D; ++d)
        if (per[d]) p[d] = ((p[d] % 16) + 16) % 16;
      if (!L.geom.domain.contains(p)) return;
      rhs += pa(i) * pg(i);
    });
  }
  g.sum_boundary(L.geom);
  for (int li = 0; li < a.num_local(); ++li)
    for_each_cell(a.patch(li).box(), [&](const IntVect<D>& i) { lhs += a.patch(li)(i) * g.patch(li)(i); });
  EXPECT_NEAR(lhs, rhs, 1e-12 * std::abs(rhs));
}

}  // namespace

TEST(SumBoundary, SpreadIntoPatchesAndGhostsEqualsSpreadIntoOneBoxPeriodicIn2D) {
  spread_matches_one_box<2>(true);
}
TEST(SumBoundary, SpreadIntoPatchesAndGhostsEqualsSpreadIntoOneBoxWalledIn2D) {
  spread_matches_one_box<2>(false);
}
TEST(SumBoundary, SpreadIntoPatchesAndGhostsEqualsSpreadIntoOneBoxPeriodicIn3D) {
  spread_matches_one_box<3>(true);
}
TEST(SumBoundary, SpreadIntoPatchesAndGhostsEqualsSpreadIntoOneBoxWalledIn3D) {
  spread_matches_one_box<3>(false);
}
TEST(SumBoundary, IsTheAdjointOfTheGhostFillPeriodicIn2D) { is_the_adjoint_of_the_ghost_fill<2>(true); }
TEST(SumBoundary, IsTheAdjointOfTheGhostFillWalledIn3D) { is_the_adjoint_of_the_ghost_fill<3>(false); }

TEST(SumBoundary, GhostsKeepTheirValuesAndACellCoveredByItsOwnImageGetsItOnce) {
  // One 8² box, periodic: each ghost layer is the box's own image across the period.
  const Level<2> L = tiled_level<2>(8, 8, {true, true}, Comm());
  LevelData<2> f(L.layout, L.owners, 1, 1, L.comm);
  f.patch(0).fill(1.0);
  f.sum_boundary(L.geom);
  // Corner cells are in 3 ghost images (two edges and a corner), edge cells in 1, interior in none.
  EXPECT_DOUBLE_EQ(f.patch(0)(IntVect<2>{0, 0}), 4.0);
  EXPECT_DOUBLE_EQ(f.patch(0)(IntVect<2>{0, 3}), 2.0);
  EXPECT_DOUBLE_EQ(f.patch(0)(IntVect<2>{3, 3}), 1.0);
  EXPECT_DOUBLE_EQ(f.patch(0)(IntVect<2>{-1, -1}), 1.0);  // ghosts keep their values
  EXPECT_DOUBLE_EQ(f.sum(0), 64.0 + 36.0);                // 36 ghost cells, each added once
}
