// The Navier–Stokes step with Dirichlet velocity on every side of [0,1]², against the exact 2D
// Taylor–Green vortex of NUMERICS §2.2 with its time-dependent boundary velocity: fitted orders of
// u (L1, L2, max) and of p (mean removed, at t^{n+½}) over 32/64/128 cells, with the Brown–Cortez–
// Minion tangential correction and the (I − (μΔt/2ρ)L) pressure update (NUMERICS §9.1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "amr/Error.h"
#include "fluid/FlowErrors.h"
#include "fluid/INSLevelIntegrator.h"
#include "hypre_env.h"
#include "taylor_green_walls.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

namespace {
constexpr double nu = tg_walls_nu;
constexpr auto u_exact = tg_walls_u;
constexpr auto p_exact = tg_walls_p;

Level<2> unit_square(int n) {
  Level<2> L;
  L.geom = Geometry<2>(Box<2>({0, 0}, {n - 1, n - 1}), {0, 0}, {1, 1}, {false, false});
  BoxList<2> boxes;
  const int b = n / 2;
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) boxes.push_back(Box<2>({i * b, j * b}, {i * b + b - 1, j * b + b - 1}));
  L.layout = Layout<2>(boxes);
  L.owners.assign(boxes.size(), 0);
  return L;
}

struct Errors {
  double u1 = 0, u2 = 0, umax = 0, p1 = 0, p2 = 0, pmax = 0;
};

Errors run(int n, double t_end) {
  const Level<2> L = unit_square(n);
  INSOptions opts;
  opts.solver.rel_tol = 1e-10;
  INSLevelIntegrator<2> ins(L, FluidProperties{1.0, nu}, opts, tg_walls_boundary(L.geom));
  ins.initialize([](const auto& x, int c) { return u_exact(x, c, 0.0); });
  const double h = 1.0 / n;
  const int steps = static_cast<int>(std::ceil(t_end / (0.5 * h)));
  const double dt = t_end / steps;
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  Errors e;
  const double tp = t_end - 0.5 * dt;  // p^{n+½} after the last step
  const FlowErrors f = flow_errors<2>(
      ins.velocity(), ins.pressure(), L.geom, [&](const auto& x, int c) { return u_exact(x, c, t_end); },
      [&](const auto& x) { return p_exact(x, tp); });
  e.u1 = f.u.L1, e.u2 = f.u.L2, e.umax = f.u.max, e.p1 = f.p.L1, e.p2 = f.p.L2, e.pmax = f.p.max;
  return e;
}

double order(double coarse, double fine) { return std::log2(coarse / fine); }
}  // namespace

TEST(TaylorGreenDirichlet, SecondOrderVelocityAndPressureWithBoundaryData) {
  const double t_end = 0.125;
  const Errors a = run(32, t_end), b = run(64, t_end), c = run(128, t_end);
  std::printf("u  L1 %.3e %.3e %.3e  L2 %.3e %.3e %.3e  max %.3e %.3e %.3e\n", a.u1, b.u1, c.u1, a.u2, b.u2,
              c.u2, a.umax, b.umax, c.umax);
  std::printf("p  L1 %.3e %.3e %.3e  L2 %.3e %.3e %.3e  max %.3e %.3e %.3e\n", a.p1, b.p1, c.p1, a.p2, b.p2,
              c.p2, a.pmax, b.pmax, c.pmax);
  std::printf("orders (64->128) u L1 %.2f L2 %.2f max %.2f  p L1 %.2f L2 %.2f max %.2f\n", order(b.u1, c.u1),
              order(b.u2, c.u2), order(b.umax, c.umax), order(b.p1, c.p1), order(b.p2, c.p2),
              order(b.pmax, c.pmax));
  EXPECT_GE(order(b.u1, c.u1), 1.9);
  EXPECT_GE(order(b.u2, c.u2), 1.9);
  EXPECT_GE(order(b.umax, c.umax), 1.8);
  EXPECT_GE(order(b.p1, c.p1), 1.8);
  EXPECT_GE(order(b.p2, c.p2), 1.8);
}
