// The Navier–Stokes step on a two-level hierarchy distributed over 2 ranks agrees with the same run
// on one rank (each rank repeats it alone on MPI_COMM_SELF) to the solvers' tolerance.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "hypre_env.h"
#include "ins_hierarchy_setup.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

TEST(INSHierarchyMpi, TwoRanksAgreeWithOne) {
  Config<2> c;
  c.n0 = 16;
  c.ratios = {2};
  c.boxes = {{Box<2>({4, 4}, {7, 11}), Box<2>({8, 4}, {11, 11})}};  // one fine box per rank
  TGRun par = tg_setup(c, 1, AdvectionScheme::centered, 0.05, Comm());
  TGRun one = tg_setup(c, 1, AdvectionScheme::centered, 0.05, Comm::self());
  ASSERT_EQ(Comm().size(), 2);
  for (int s = 0; s < par.steps; ++s) {
    par.ins->step(s * par.dt, par.dt);
    one.ins->step(s * one.dt, one.dt);
  }
  const RankDifferences d = rank_differences(*par.ins, *one.ins);
  std::printf("%d steps: max|u_2 - u_1| %.2e, max|p_2 - p_1| %.2e\n", par.steps, d.du, d.dp);
  EXPECT_GT(d.umax, 0.5);
  EXPECT_LT(d.du, 1e-8);
  EXPECT_LT(d.dp, 1e-7);
}
