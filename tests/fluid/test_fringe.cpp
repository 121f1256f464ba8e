// Fringe forcing (paper (2.58)–(2.61)) next to prescribed-velocity sides: in a channel started from
// rest with a parabolic inflow, the velocity of the fringe cells is pulled towards the prescribed one
// (deviation measured with and without); a two-cell fringe keeps the velocity order of the Dirichlet
// Taylor–Green vortex, and lowers that of the pressure (measured).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "amr/Error.h"
#include "fluid/FlowErrors.h"
#include "hypre_env.h"
#include "one_level_ins.h"
#include "taylor_green_walls.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

namespace {

Level<2> box_level(int nx, int ny, double Lx, double Ly) {
  Level<2> L;
  L.geom = Geometry<2>(Box<2>({0, 0}, {nx - 1, ny - 1}), {0, 0}, {Lx, Ly}, {false, false});
  L.layout = Layout<2>(tile(L.geom.domain, 16));
  L.owners.assign(L.layout.size(), 0);
  return L;
}

// max over the first `w` cell columns of |u − u_b(y)| and of |v|, after `steps` steps from rest with a
// parabolic inflow of peak 1 on x = 0 and zero pressure on x = 2.
double inflow_deviation(int fringe, int w, int steps) {
  const Level<2> L = box_level(32, 16, 2.0, 1.0);
  const VelocityBoundary<2> bc = fringe_channel_boundary(L.geom);
  INSOptions opts;
  opts.fringe_width = fringe;
  valveflow::fluid::testing::OneLevelINS<2> ins(L, FluidProperties{1.0, 0.01}, opts, bc);
  ins.initialize([](const std::array<double, 2>&, int) { return 0.0; });
  const double dt = 0.5 / 16;
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  double dev = 0;
  const auto& u = ins.velocity();
  for (int li = 0; li < u.num_local(); ++li)
    for_each_cell(u.patch(li).box(), [&](const IntVect<2>& i) {
      if (i[0] >= w) return;
      const double y = L.geom.center(1, i[1]);
      dev = std::max({dev, std::abs(u.patch(li)(i, 0) - 4 * y * (1 - y)), std::abs(u.patch(li)(i, 1))});
    });
  return dev;
}

constexpr double nu = tg_walls_nu;
constexpr auto u_exact = tg_walls_u;
constexpr auto p_exact = tg_walls_p;

// L2 errors of u and p (mean removed) of the Dirichlet Taylor–Green vortex at t = 0.125.
std::array<double, 2> taylor_green_errors(int n, int fringe) {
  const Level<2> L = box_level(n, n, 1.0, 1.0);
  const VelocityBoundary<2> bc = tg_walls_boundary(L.geom);
  INSOptions opts;
  opts.fringe_width = fringe;
  valveflow::fluid::testing::OneLevelINS<2> ins(L, FluidProperties{1.0, nu}, opts, bc);
  ins.initialize([](const auto& x, int c) { return u_exact(x, c, 0.0); });
  const double t_end = 0.125, h = 1.0 / n;
  const int steps = static_cast<int>(std::ceil(t_end / (0.5 * h)));
  const double dt = t_end / steps, tp = t_end - 0.5 * dt;
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  const FlowErrors e = flow_errors<2>(
      ins.velocity(), ins.pressure(), L.geom, [&](const auto& x, int c) { return u_exact(x, c, t_end); },
      [&](const auto& x) { return p_exact(x, tp); });
  return {e.u.L2, e.p.L2};
}

}  // namespace

TEST(Fringe, PullsTheFringeCellsTowardsThePrescribedInflow) {
  for (int w : {1, 2}) {
    const double without = inflow_deviation(0, w, 4), with = inflow_deviation(w, w, 4);
    std::printf("fringe width %d: max deviation in the fringe cells after 4 steps %.3e without, %.3e with\n",
                w, without, with);
    // Measured 5.42e-2 → 5.16e-2 (width 1) and 1.67e-1 → 1.25e-1 (width 2): κ = ρ/(2Δt) halves the
    // gap per step, but the Helmholtz solve and the projection spread the correction again.
    EXPECT_LT(with, (w == 1 ? 0.98 : 0.8) * without) << w;
  }
}

TEST(Fringe, TwoCellFringeKeepsVelocityOrderOfDirichletTaylorGreenButDegradesPressure) {
  const auto a = taylor_green_errors(32, 2), b = taylor_green_errors(64, 2), c = taylor_green_errors(128, 2);
  const auto b0 = taylor_green_errors(64, 0);
  std::printf(
      "fringe 2: u L2 %.3e %.3e %.3e  p L2 %.3e %.3e %.3e  orders u %.2f p %.2f; no fringe at 64: u %.3e p "
      "%.3e\n",
      a[0], b[0], c[0], a[1], b[1], c[1], std::log2(b[0] / c[0]), std::log2(b[1] / c[1]), b0[0], b0[1]);
  // Velocity keeps its order (measured 2.03, error as without a fringe); the pressure does not: its
  // L2 error grows tenfold and its order falls to 1.53 (measured), because the fringe force is not
  // a gradient and the pressure absorbs it near the sides. Recorded in docs/verification.md.
  EXPECT_GE(std::log2(b[0] / c[0]), 1.9);
  EXPECT_LT(b[0], 1.1 * b0[0]);
  EXPECT_GE(std::log2(b[1] / c[1]), 1.4);
}
