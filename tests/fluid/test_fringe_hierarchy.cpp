// Fringe forcing (paper (2.58)–(2.61)) on a hierarchy: every level forces its own cells within
// fringe_width cells of a prescribed-velocity side. In a channel started from rest with a parabolic
// inflow, with a fine level over the inflow end, the fine fringe cells are pulled towards the
// prescribed velocity (deviation measured with and without); on 2 levels with the fine box at two
// walls, a two-cell fringe keeps the velocity order of the Dirichlet Taylor–Green vortex.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "amr/Error.h"
#include "hypre_env.h"
#include "ins_boundary_setup.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

namespace {

// [0,2]×[0,1] on 32×16 cells, level 1 (ratio 2) over x ≤ ½: the inflow side x = 0 is on the fine level;
// or over 1 ≤ x ≤ 1.5, away from it (the inflow side on the coarse level); or no level 1.
enum class Fine { at_inflow, away, none };
std::unique_ptr<Hierarchy<2>> channel(Fine fine = Fine::at_inflow) {
  HierarchyParams<2> p;
  p.max_levels = 2;
  p.ratios = {2};
  auto h = std::make_unique<Hierarchy<2>>(
      Geometry<2>(Box<2>({0, 0}, {31, 15}), {0, 0}, {2.0, 1.0}, {false, false}), p, Comm());
  h->set_level(0, amr::testing::tile(h->geometry(0).domain, 16));
  if (fine != Fine::none)
    h->set_level(1,
                 BoxList<2>{fine == Fine::at_inflow ? Box<2>({0, 0}, {15, 31}) : Box<2>({32, 0}, {47, 31})});
  return h;
}

// max over the first `w` cell columns of level `level` of |u − u_b(y)| and of |v| after `steps` steps
// from rest (level 1 with the fine level at the inflow; level 0 with it away or absent).
double inflow_deviation(int fringe, int w, int steps, int level = 1, Fine fine = Fine::at_inflow) {
  auto h = channel(fine);
  INSOptions opts;
  opts.fringe_width = fringe;
  opts.solver.rel_tol = 1e-10;
  INSHierarchyIntegrator<2> ins(*h, FluidProperties{1.0, 0.01}, opts,
                                fringe_channel_boundary(h->geometry(0)));
  ins.initialize([](const std::array<double, 2>&, int) { return 0.0; });
  const double dt = 0.25 / 16;  // the one-level test's Courant number on the fine spacing
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  double dev = 0;
  const LevelData<2>& u = ins.fields()(ins.velocity_field(), level);
  const Geometry<2>& g = h->geometry(level);
  for (int li = 0; li < u.num_local(); ++li)
    for_each_cell(u.patch(li).box(), [&](const IntVect<2>& i) {
      if (i[0] >= w) return;
      const double y = g.center(1, i[1]);
      dev = std::max({dev, std::abs(u.patch(li)(i, 0) - 4 * y * (1 - y)), std::abs(u.patch(li)(i, 1))});
    });
  return Comm().max(dev);
}

// u and p L2 errors of the Dirichlet vortex on 2 levels (level 1 over [0,½]², ratio 2) at base n.
std::array<double, 2> taylor_green_errors(int n, int fringe) {
  Config<2> c;
  c.n0 = 16;
  c.ratios = {2};
  c.boxes = {{Box<2>({0, 0}, {7, 7})}};
  auto h = make_hierarchy(c, n / 16);
  INSOptions opts = tgd_options();
  opts.fringe_width = fringe;
  INSHierarchyIntegrator<2> ins(*h, FluidProperties{1.0, tg_walls_nu}, opts,
                                tg_walls_boundary(h->geometry(0)));
  ins.initialize([](const auto& x, int comp) { return tg_walls_u(x, comp, 0.0); });
  const double t_end = 0.125, hf = 0.5 / n;
  const int steps = static_cast<int>(std::ceil(t_end / (0.5 * hf) - 1e-9));
  const double dt = t_end / steps;
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  const TGDErrors e = tgd_errors(ins, t_end, dt);
  return {e.u.L2, e.p.L2};
}

}  // namespace

TEST(FringeHierarchy, NegativeWidthIsAnInputError) {
  auto h = channel();
  INSOptions opts;
  opts.fringe_width = -1;
  EXPECT_THROW(INSHierarchyIntegrator<2>(*h, FluidProperties{1.0, 0.01}, opts,
                                         fringe_channel_boundary(h->geometry(0))),
               InputError);
}

TEST(FringeHierarchy, PullsTheFineFringeCellsTowardsThePrescribedInflow) {
  for (int w : {1, 2}) {
    const double without = inflow_deviation(0, w, 4), with = inflow_deviation(w, w, 4);
    std::printf(
        "fringe width %d: max deviation in the fine fringe cells after 4 steps %.3e without, %.3e with\n", w,
        without, with);
    // Measured 5.33e-2 → 2.17e-2 (width 1) and 1.69e-1 → 6.05e-2 (width 2): more than on one level
    // (tests/fluid/test_fringe.cpp) at this Δt, half the one-level test's, so κ = ρ/(2Δt) is twice
    // as large.
    EXPECT_LT(with, 0.5 * without) << w;
  }
}

TEST(FringeHierarchy, TwoCellFringeKeepsVelocityOrderOfDirichletTaylorGreenOnTwoLevels) {
  const auto a = taylor_green_errors(16, 2), b = taylor_green_errors(32, 2);
  const auto b0 = taylor_green_errors(32, 0);
  std::printf(
      "2 levels, fringe 2: u L2 %.3e %.3e order %.2f, p L2 %.3e %.3e order %.2f; no fringe at 32: u %.3e p "
      "%.3e\n",
      a[0], b[0], std::log2(a[0] / b[0]), a[1], b[1], std::log2(a[1] / b[1]), b0[0], b0[1]);
  // Measured: u order 1.96, 6.48e-4 against 6.32e-4 without a fringe; p order 1.61 (1.53 on one
  // level): the fringe force is not a gradient and the pressure absorbs it near the sides.
  EXPECT_GE(std::log2(a[0] / b[0]), 1.9);
  EXPECT_LT(b[0], 1.1 * b0[0]);
  EXPECT_GE(std::log2(a[1] / b[1]), 1.4);
}

TEST(FringeHierarchy, ACoarseLevelForcesItsOwnFringeCellsWhenTheFineLevelIsAway) {
  // The fine level over 1 ≤ x ≤ 1.5 does not reach the inflow side: the coarse level forces its own
  // first `w` columns (width in its own cells) exactly as when it is the only level. Measured: the
  // same deviations to 3 digits (w = 1: 1.541e-1 without a fringe, 6.84e-2 with; w = 2: 2.316e-1,
  // 1.424e-1 — at w = 2 the first column is pulled less than at w = 1 after 4 steps, on one level too).
  for (int w : {1, 2}) {
    const double without = inflow_deviation(0, w, 4, 0, Fine::away),
                 with = inflow_deviation(w, w, 4, 0, Fine::away),
                 alone = inflow_deviation(w, w, 4, 0, Fine::none);
    std::printf(
        "coarse fringe width %d: max deviation after 4 steps %.4e without, %.4e with, %.4e with no fine "
        "level\n",
        w, without, with, alone);
    EXPECT_LT(with, 0.7 * without) << w;
    EXPECT_NEAR(with, alone, 0.01 * alone) << w;
  }
}
