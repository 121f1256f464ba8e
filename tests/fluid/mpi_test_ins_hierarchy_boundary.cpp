// The Navier–Stokes step with Dirichlet velocity on every side, on a two-level hierarchy whose fine
// boxes touch two walls, distributed over 2 ranks, agrees with the same run on one rank (each rank
// repeats it alone on MPI_COMM_SELF) to the solvers' tolerance.
#include <gtest/gtest.h>

#include <cstdio>

#include "hypre_env.h"
#include "ins_boundary_setup.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

TEST(INSHierarchyBoundaryMpi, TwoRanksAgreeWithOneWithWalls) {
  Config<2> c;
  c.n0 = 16;
  c.ratios = {2};
  c.boxes = {{Box<2>({0, 0}, {3, 7}), Box<2>({4, 0}, {7, 7})}};  // one fine box per rank, on x = 0 and y = 0
  ASSERT_EQ(Comm().size(), 2);
  auto hp = make_hierarchy(c, 1, Comm()), h1 = make_hierarchy(c, 1, Comm::self());
  INSHierarchyIntegrator<2> par(*hp, FluidProperties{1.0, tgd_nu}, tgd_options(),
                                tgd_boundary(hp->geometry(0)));
  INSHierarchyIntegrator<2> one(*h1, FluidProperties{1.0, tgd_nu}, tgd_options(),
                                tgd_boundary(h1->geometry(0)));
  for (auto* ins : {&par, &one}) ins->initialize([](const auto& x, int comp) { return tgd_u(x, comp, 0.0); });
  const double dt = 0.5 / 32;
  const int steps = 6;
  for (int s = 0; s < steps; ++s) {
    par.step(s * dt, dt);
    one.step(s * dt, dt);
  }
  double du = 0, dp = 0, umax = 0;
  for (int l = 0; l < hp->num_levels(); ++l) {
    const LevelData<2>& u = par.fields()(par.velocity_field(), l);
    const LevelData<2>& u1 = one.fields()(one.velocity_field(), l);
    const LevelData<2>& p = par.fields()(par.pressure_field(), l);
    const LevelData<2>& p1 = one.fields()(one.pressure_field(), l);
    for (int li = 0; li < u.num_local(); ++li) {
      const int b = u.box_index(li), lj = u1.local_index(b);
      ASSERT_GE(lj, 0);
      for_each_cell(u.patch(li).box(), [&](const IntVect<2>& i) {
        for (int k = 0; k < 2; ++k) {
          du = std::max(du, std::abs(u.patch(li)(i, k) - u1.patch(lj)(i, k)));
          umax = std::max(umax, std::abs(u.patch(li)(i, k)));
        }
        dp = std::max(dp, std::abs(p.patch(li)(i) - p1.patch(lj)(i)));
      });
    }
  }
  du = Comm().max(du);
  dp = Comm().max(dp);
  std::printf("%d steps: max|u_2 - u_1| %.2e, max|p_2 - p_1| %.2e\n", steps, du, dp);
  EXPECT_GT(Comm().max(umax), 0.5);
  EXPECT_LT(du, 1e-8);
  EXPECT_LT(dp, 1e-7);
}
