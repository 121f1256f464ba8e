// The Navier–Stokes step on a periodic level against the exact 2D Taylor–Green vortex: fitted orders
// of the velocity (L1, L2, max) and of the pressure (mean removed, compared at t^{n+½}), and max |D·u|
// falling at second order (the approximate projection makes u divergence-free to O(h²) only).
#include <gtest/gtest.h>

#include <cmath>

#include "hypre_env.h"
#include "taylor_green_level.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing::tg_level;

// The lower bounds on the orders fitted from the grids 32 and 128 (half the log2 of the error ratio).
struct OrderBands {
  double u_l1 = 1.9, u_l2 = 1.9, u_max = 1.8, p = 1.8, div = 1.8;
};

struct Study {
  Errors n32, n64, n128;
};

Study expect_second_order(AdvectionScheme scheme, const OrderBands& bands) {
  const Errors a = run(32, scheme, 0.25), b = run(64, scheme, 0.25), c = run(128, scheme, 0.25);
  const auto fit = [&](double Errors::*m) { return 0.5 * order(a.*m, c.*m); };
  std::printf("u L2: %.3e %.3e %.3e  p L2: %.3e %.3e %.3e  max|D.u|: %.3e %.3e %.3e\n", a.u2, b.u2, c.u2,
              a.p2, b.p2, c.p2, a.div, b.div, c.div);
  std::printf("fitted orders: u L1 %.2f L2 %.2f max %.2f  p L1 %.2f L2 %.2f  max|D.u| %.2f\n",
              fit(&Errors::u1), fit(&Errors::u2), fit(&Errors::umax), fit(&Errors::p1), fit(&Errors::p2),
              fit(&Errors::div));
  EXPECT_GE(fit(&Errors::u1), bands.u_l1);
  EXPECT_GE(fit(&Errors::u2), bands.u_l2);
  EXPECT_GE(fit(&Errors::umax), bands.u_max);
  EXPECT_GE(fit(&Errors::p1), bands.p);
  EXPECT_GE(fit(&Errors::p2), bands.p);
  EXPECT_GE(fit(&Errors::div), bands.div);
  return {a, b, c};
}

void expect_second_order(AdvectionScheme scheme, double p_order) {
  OrderBands bands;
  bands.p = p_order;
  expect_second_order(scheme, bands);
}

TEST(TaylorGreen2D, SecondOrderVelocityWithTheCentredScheme) {
  // Centred N with Adams–Bashforth in time: velocity and pressure second order (p measured 1.98 L1,
  // 1.99 L2). When N^n was advected by the t^{n+½} velocity, the extrapolation carried that velocity to
  // t^{n+1}: an O(Δt) error in N, all of it a gradient here, so the velocity kept its order while the
  // pressure fell to 1.73, 1.61, 1.45 on 32→64→128→256. This band fails on that code.
  expect_second_order(AdvectionScheme::centered, 1.9);
}

TEST(TaylorGreen2D, StokesWithoutAdvectionIsSecondOrder) {
  // With the advection term off the exact vortex still solves the equations (its N is a gradient,
  // absorbed by the pressure), so velocity converges while the pressure picks up that gradient.
  const Errors a = run(32, AdvectionScheme::none, 0.25), b = run(64, AdvectionScheme::none, 0.25);
  EXPECT_GE(order(a.u2, b.u2), 1.9);
}

TEST(TaylorGreen2D, SecondOrderWithGodunovXsPPM7) {
  // Pressure and max|D·u| meet the second-order bands (measured 2.05, 2.05 and 2.45). The velocity does
  // not on these grids, and the cause is not a defect of order: xsPPM7 keeps the smooth extrema (its
  // unlimited seventh-order edges, and even unlimited fourth-order ones, give the same errors to three
  // digits), and the Navier-Stokes advection term alone, from exact data, converges at 2.00 in L2 and
  // max. The velocity error is mostly the decay-rate error of the vortex mode. Its amplitude error fits
  // (0.61 + 0.58) h^2 - 38 h^3 (Laplacian, then the Godunov predictor; fitted on 32 and 64, it gives the
  // 128-grid value to 6%): the predictor's third-order term has the opposite sign and at n = 32
  // (kh = 0.2) cancels the h^2 terms almost exactly. The coarse error is therefore too small, and the
  // local orders 1.27 (32->64), 1.54 (64->128), 1.81 (128->256) rise towards 2 and reach 1.91 over
  // 256->512, where test_taylor_green_long.cpp (label `long`, minutes) asserts the second-order bands.
  // So the velocity bands here are the measured fitted orders (1.38, 1.40, 1.49) rounded down, and the
  // local order must rise.
  OrderBands bands;
  bands.u_l1 = 1.35;
  bands.u_l2 = 1.35;
  bands.u_max = 1.45;
  const Study s = expect_second_order(AdvectionScheme::godunov_xsppm7, bands);
  EXPECT_GE(order(s.n64.u2, s.n128.u2), order(s.n32.u2, s.n64.u2) + 0.2);
  EXPECT_GE(order(s.n64.u2, s.n128.u2), 1.5);
  // On the finest grid the error is still within a factor of two of the centred scheme's (2.3e-5).
  EXPECT_LE(s.n128.u2, 4.0e-5);
}

TEST(TaylorGreen2D, SecondOrderWithGodunovPPM) {
  // Classic PPM clips smooth extrema (docs/numerics.md §7.1 step 3 sets both edge values to the cell
  // average): from exact data the advection term then has a first-order max error (1.00) on the lines of
  // extrema and order 1.5 in L2. The approximate projection passes that on to max|D·u|, measured at orders
  // 1.46 and 1.53, and the velocity L1 order is 1.85. The other bands hold (u L2 1.97, max 2.17, p 2.03).
  OrderBands bands;
  bands.u_l1 = 1.8;
  bands.div = 1.4;
  expect_second_order(AdvectionScheme::godunov_ppm, bands);
}
