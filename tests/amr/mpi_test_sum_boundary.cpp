// LevelData::sum_boundary on 2 ranks gives the same sums, bit for bit, as on one rank (each rank
// holding the whole level on MPI_COMM_SELF): the contributions to a cell are added in a fixed order.
#include <gtest/gtest.h>

#include <cstring>

#include "sum_boundary_cases.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::amr::testing;

namespace {

template <int D>
void same_sums_on_two_ranks_as_on_one() {
  ASSERT_EQ(Comm().size(), 2);
  std::array<bool, D> per;
  per.fill(true);
  per[0] = false;  // walls on x, periodic otherwise
  const Level<D> L2 = tiled_level<D>(32, 8, per, Comm()), L1 = tiled_level<D>(32, 8, per, Comm::self());
  LevelData<D> f2(L2.layout, L2.owners, 2, 2, L2.comm), f1(L1.layout, L1.owners, 2, 2, L1.comm);
  const auto pts = test_points<D>(60);
  for (const auto& x : pts)
    for (LevelData<D>* f : {&f2, &f1}) {
      const int li = holder(*f, L2.geom, x);  // the rank that holds x spreads it
      if (li < 0) continue;
      deposit(f->patch(li), f->patch(li).ghost_box(), L2.geom, x, 1.0 / 3.0, false);
      // component 1: another weight, to check the component offset of the exchange
      CellData<D> tmp(f->patch(li).box(), 1, 2);
      deposit(tmp, tmp.ghost_box(), L2.geom, x, 0.7, false);
      for_each_cell(tmp.ghost_box(), [&](const IntVect<D>& i) { f->patch(li)(i, 1) += tmp(i); });
    }
  f2.sum_boundary(L2.geom, 0, 1);
  f1.sum_boundary(L1.geom, 0, 1);
  f2.sum_boundary(L2.geom, 1, 1);
  f1.sum_boundary(L1.geom, 1, 1);
  int mismatches = 0;
  for (int li = 0; li < f2.num_local(); ++li) {
    const auto& p = f2.patch(li);
    const auto& q = f1.patch(f1.local_index(f2.box_index(li)));
    for (int c = 0; c < 2; ++c)
      for_each_cell(p.box(), [&](const IntVect<D>& i) {
        const double x = p(i, c), y = q(i, c);
        if (std::memcmp(&x, &y, sizeof(double)) != 0) ++mismatches;
      });
  }
  EXPECT_EQ(Comm().sum(static_cast<double>(mismatches)), 0.0);
  EXPECT_GT(f2.sum(0), 0.0);
}

}  // namespace

TEST(SumBoundary, TwoRanksSumBitForBitAsOneIn2D) { same_sums_on_two_ranks_as_on_one<2>(); }
TEST(SumBoundary, TwoRanksSumBitForBitAsOneIn3D) { same_sums_on_two_ranks_as_on_one<3>(); }
