// The Navier–Stokes step with Dirichlet velocity on every side of a unit square ([0,1]², or shifted), against
// the exact 2D Taylor–Green vortex of docs/numerics.md §2.2 with its time-dependent boundary velocity: fitted
// orders of u (L1, L2, max) and of p (mean removed, at t^{n+½}) over 32/64/128 cells, with the
// Brown–Cortez–Minion tangential correction and the (I − (μΔt/2ρ)L) pressure update (docs/numerics.md §9.1).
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
constexpr double nu = tg_walls_nu;
constexpr auto u_exact = tg_walls_u;
constexpr auto p_exact = tg_walls_p;

// n² cells on the unit square with lower corner lo, in 4 boxes.
Level<2> square(int n, std::array<double, 2> lo = {0, 0}) {
  Level<2> L;
  L.geom = Geometry<2>(Box<2>({0, 0}, {n - 1, n - 1}), lo, {lo[0] + 1, lo[1] + 1}, {false, false});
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

// The vortex to t_end at Δt = h/2 (or one step of h/2 if t_end = 0); with `exact_p0` the run starts
// from the exact p^{−½} rather than from the iterated first step.
Errors run(int n, double t_end, std::array<double, 2> lo = {0, 0}, bool exact_p0 = false) {
  const Level<2> L = square(n, lo);
  INSOptions opts;
  opts.solver.rel_tol = 1e-10;
  valveflow::fluid::testing::OneLevelINS<2> ins(L, FluidProperties{1.0, nu}, opts, tg_walls_boundary(L.geom));
  const double h = 1.0 / n;
  const int steps = t_end > 0 ? static_cast<int>(std::ceil(t_end / (0.5 * h))) : 1;
  const double dt = t_end > 0 ? t_end / steps : 0.5 * h;
  t_end = steps * dt;
  if (exact_p0)
    ins.initialize([](const auto& x, int c) { return u_exact(x, c, 0.0); },
                   [dt](const auto& x) { return p_exact(x, -0.5 * dt); });
  else
    ins.initialize([](const auto& x, int c) { return u_exact(x, c, 0.0); });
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

TEST(TaylorGreenDirichlet, PressureMeetingTheSidesWithANormalDerivative) {
  // On [0.1, 1.1] × [0.2, 1.2] the exact pressure has ∂p/∂n ≠ 0 on every side (on the unit square it
  // is 0 there). φ̃ of (2.55) has ∂φ̃/∂n = 0, and (2.56) recovers ∂p/∂n only through the boundary layer
  // of ũ*: the pressure-correction boundary layer, sharpest at the corners (two sides), where p max
  // barely converges (3.3e-3, 2.5e-3, 1.7e-3 on 64, 128, 256) and max|D·u| falls at order 0.9 (the
  // next step's G p^{n−½} carries the corner error). The L2 order of p is limited to about 1.5, the
  // O(Δt^{3/2}) of rotational pressure-correction schemes (Guermond & Shen, Math. Comp. 73, 2004);
  // L1 stays second order; the velocity is second order in every norm. With the advection term off
  // (the Stokes pressure of this vortex is constant) every order is 2: the advection term's gradient
  // is what meets the sides. Measured 64→128: u 2.10 / 2.14 / 1.89, p L1 2.04, L2 1.59, max 0.41.
  const double t_end = 0.125;
  const Errors a = run(32, t_end, {0.1, 0.2}), b = run(64, t_end, {0.1, 0.2}),
               c = run(128, t_end, {0.1, 0.2});
  std::printf(
      "orders 32->64, 64->128: u L1 %.2f %.2f L2 %.2f %.2f max %.2f %.2f | p L1 %.2f %.2f L2 %.2f %.2f "
      "max %.2f %.2f\n",
      order(a.u1, b.u1), order(b.u1, c.u1), order(a.u2, b.u2), order(b.u2, c.u2), order(a.umax, b.umax),
      order(b.umax, c.umax), order(a.p1, b.p1), order(b.p1, c.p1), order(a.p2, b.p2), order(b.p2, c.p2),
      order(a.pmax, b.pmax), order(b.pmax, c.pmax));
  EXPECT_GE(order(b.u1, c.u1), 1.9);
  EXPECT_GE(order(b.u2, c.u2), 1.9);
  EXPECT_GE(order(b.umax, c.umax), 1.8);
  EXPECT_GE(order(b.p1, c.p1), 1.9);
  EXPECT_GE(order(b.p2, c.p2), 1.45);
  EXPECT_LT(c.pmax, 3e-3);
}

TEST(TaylorGreenDirichlet, AGivenInitialPressureIsAlsoTheFirstLaggedPhi) {
  // initialize(u0, p0) takes p0 as p^{−½} and as the lagged φ̃ of the first step's tangential
  // correction of ũ* (φ̃ ≈ p). With φ̃ = 0 that correction is missing and p^{½} is worse than from the
  // iterated start (measured at n = 64: L1 7.6e-3 with φ̃ = 0, 3.4e-3 with φ̃ = p0, 3.6e-3 iterated;
  // on the Ethier–Steinman cube 1.57, 0.45 and 0.61). Shifted box, one step.
  for (int n : {32, 64}) {
    const Errors iterated = run(n, 0.0, {0.1, 0.2}), given = run(n, 0.0, {0.1, 0.2}, true);
    std::printf("n %d: p^1/2 L1 %.3e (iterated start) %.3e (exact p0); u L2 %.3e %.3e\n", n, iterated.p1,
                given.p1, iterated.u2, given.u2);
    EXPECT_LT(given.p1, iterated.p1);
    EXPECT_LT(given.u2, 1.1 * iterated.u2);
  }
}
