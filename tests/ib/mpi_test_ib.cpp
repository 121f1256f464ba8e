// The immersed boundary step on 2 ranks against the same run on one rank (each rank repeats it alone
// on MPI_COMM_SELF): the replicated positions agree to round-off, on a hierarchy of two levels made by
// the structure's tags, the fine boxes dealt to both ranks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "amr/Hierarchy.h"
#include "fluid/INSHierarchyIntegrator.h"
#include "ib/IBMethod.h"
#include "tests/fluid/hypre_env.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::ib;

namespace {
std::vector<Vec<2>> run(Comm comm) {
  HierarchyParams<2> p;
  p.max_levels = 2;
  p.ratios = {2};
  p.max_box_size = 16;
  Hierarchy<2> h(Geometry<2>(Box<2>({0, 0}, {31, 31}), {0, 0}, {1, 1}, {true, true}), p, comm);
  INSOptions o;
  o.scheme = AdvectionScheme::godunov_xsppm7;
  INSHierarchyIntegrator<2> ins(h, FluidProperties{1.0, 0.1}, o);
  ins.initialize([](const std::array<double, 2>&, int) { return 0.0; });
  auto ib = IBMethod<2>::attach(ins, ellipse("membrane", {0.5, 0.5}, 0.3, 0.18, 160, 1.0));
  ins.init_from_scratch(0.0);
  EXPECT_EQ(h.num_levels(), 2);
  if (comm.size() == 2) {
    // Both ranks own boxes of both levels.
    for (int l = 0; l < 2; ++l)
      for (int r = 0; r < 2; ++r)
        EXPECT_GT(std::count(h.level(l).owners.begin(), h.level(l).owners.end(), r), 0) << "level " << l;
  }
  for (int s = 0; s < 20; ++s) ins.step(s * 1e-3, 1e-3);
  return ib->positions();
}
}  // namespace

TEST(IBMpi, TwoRanksMoveTheNodesAsOneDoes) {
  ASSERT_EQ(Comm().size(), 2);
  const auto two = run(Comm()), one = run(Comm::self());
  double d = 0, moved = 0;
  for (std::size_t q = 0; q < two.size(); ++q)
    for (int c = 0; c < 2; ++c) d = std::max(d, std::abs(two[q][c] - one[q][c]));
  const auto start = ellipse("m", {0.5, 0.5}, 0.3, 0.18, 160, 1.0).X;
  for (std::size_t q = 0; q < two.size(); ++q) moved = std::max(moved, std::abs(two[q][0] - start[q][0]));
  std::printf("max |X_2 − X_1| %.2e after nodes moved up to %.2e\n", d, moved);
  EXPECT_GT(moved, 1e-3);
  EXPECT_LT(d, 1e-12);
}
