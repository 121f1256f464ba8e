// The exact solution of the advected_vortex scene (drivers/AdvectedVortex.h) satisfies the
// incompressible Navier–Stokes equations: the residuals of continuity and momentum by centred
// differences fall at second order in the difference step and are far below the size of each term.
// The formulas of drivers/scenes/advected_vortex_2d.toml are that solution: the same u and p at points
// over the whole box (across its periodic sides too), at ρ ≠ 1, on a box of other sides.
#include "drivers/AdvectedVortex.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "drivers/Expression.h"
#include "drivers/Scene.h"

namespace {

using valveflow::driver::AdvectedVortex;

AdvectedVortex<2> vortex() {
  AdvectedVortex<2> v;
  v.rho = 1.3;
  v.nu = 2e-3;
  v.swirl = 0.8;
  v.core = 0.05;
  v.center = {0.4, 0.55};
  v.background = {0.7, -0.3};
  v.length = {1.0, 1.0};
  return v;
}

// max over sample points near the core of |residual| of continuity and of momentum, with step e.
std::array<double, 2> residuals(const AdvectedVortex<2>& v, double e, double t) {
  double div = 0, mom = 0;
  for (double a = -0.12; a <= 0.121; a += 0.02)
    for (double b = -0.12; b <= 0.121; b += 0.02) {
      const std::array<double, 2> x{v.center[0] + v.background[0] * t + a,
                                    v.center[1] + v.background[1] * t + b};
      auto shifted = [&](int d, double s) {
        auto y = x;
        y[d] += s;
        return y;
      };
      double dv = 0;
      for (int d = 0; d < 2; ++d) dv += (v.u(shifted(d, e), d, t) - v.u(shifted(d, -e), d, t)) / (2 * e);
      div = std::max(div, std::abs(dv));
      for (int c = 0; c < 2; ++c) {
        const double ut = (v.u(x, c, t + e) - v.u(x, c, t - e)) / (2 * e);
        double adv = 0, lap = 0;
        for (int d = 0; d < 2; ++d) {
          adv += v.u(x, d, t) * (v.u(shifted(d, e), c, t) - v.u(shifted(d, -e), c, t)) / (2 * e);
          lap += (v.u(shifted(d, e), c, t) - 2 * v.u(x, c, t) + v.u(shifted(d, -e), c, t)) / (e * e);
        }
        const double gp = (v.p(shifted(c, e), t) - v.p(shifted(c, -e), t)) / (2 * e);
        mom = std::max(mom, std::abs(v.rho * (ut + adv) + gp - v.rho * v.nu * lap));
      }
    }
  return {div, mom};
}

}  // namespace

TEST(AdvectedVortex, SatisfiesNavierStokesToTheDifferenceStepSquared) {
  const AdvectedVortex<2> v = vortex();
  const auto r1 = residuals(v, 2e-3, 0.3), r2 = residuals(v, 1e-3, 0.3);
  // The size of the terms: ρ|u·∇u| ~ ρ W²/σ ≈ 17; a wrong sign of p or a missing ν-term leaves O(1).
  std::printf("momentum residual %.3e (e = 2e-3), %.3e (e = 1e-3), order %.2f; continuity %.3e\n", r1[1],
              r2[1], std::log2(r1[1] / r2[1]), r2[0]);
  EXPECT_LT(r2[1], 2e-2);
  EXPECT_NEAR(std::log2(r1[1] / r2[1]), 2.0, 0.1);
  // |∇u| ~ W/σ = 16: the divergence is the truncation of the differences alone.
  EXPECT_LT(r2[0], 1e-3);
  EXPECT_NEAR(std::log2(r1[0] / r2[0]), 2.0, 0.1);
}

TEST(AdvectedVortex, SwirlPeaksAtTheCoreRadiusAndVanishesFarAway) {
  AdvectedVortex<2> v = vortex();
  v.background = {0, 0};
  const auto at = [&](double r) { return v.u({v.center[0] + r, v.center[1]}, 1, 0.0); };
  EXPECT_NEAR(at(v.core), v.swirl, 1e-14);
  EXPECT_LT(at(0.99 * v.core), v.swirl);
  EXPECT_LT(at(1.01 * v.core), v.swirl);
  EXPECT_LT(std::abs(at(0.45)), 1e-15);
  EXPECT_NEAR(v.vorticity(v.center, 0.0), 2 * v.amplitude() / (v.core * v.core), 1e-12);
}

TEST(AdvectedVortex, TheScenesFormulasAreThisSolutionAcrossThePeriodicSides) {
  // The vortex of vortex() (ν = 2e-3 = fluid.mu/fluid.rho) in the box [0, 1.2] × [0, 0.9], its centre
  // carried by (0.7, −0.3) across the side x = 1.2 (to x = 1.31 ≡ 0.11 at t = 1.3, 0.25 at t = 1.5)
  // while its core (σ₀ = 0.05) reaches across y = 0 (y = 0.16, then 0.10).
  using valveflow::driver::Scene;
  const AdvectedVortex<2> v = [] {
    AdvectedVortex<2> w = vortex();
    w.length = {1.2, 0.9};
    return w;
  }();
  const Scene s = Scene::load(
      VALVEFLOW_SOURCE_DIR "/drivers/scenes/advected_vortex_2d.toml",
      {"fluid.rho=1.3", "fluid.mu=0.0026", "domain.hi=[1.2, 0.9]", "constants.W=0.8", "constants.s0=0.05",
       "constants.cx=0.4", "constants.cy=0.55", "constants.Ux=0.7", "constants.Uy=-0.3"});
  const auto u = valveflow::driver::vector_expression<2>(s, "flow.exact_u");
  const auto p = valveflow::driver::scalar_expression<2>(s, "flow.exact_p");
  const auto u0 = valveflow::driver::vector_expression<2>(s, "flow.u");
  double du = 0, dp = 0, umax = 0, pmax = 0;
  for (double t : {0.0, 0.9, 1.3, 1.5})
    for (double x = 0.005; x < 1.2; x += 0.01)
      for (double y = 0.005; y < 0.9; y += 0.01) {
        const std::array<double, 2> X{x, y};
        for (int c = 0; c < 2; ++c) {
          du = std::max(du, std::abs(u(X, c, t) - v.u(X, c, t)));
          umax = std::max(umax, std::abs(v.u(X, c, t) - v.background[c]));
          if (t == 0.0) du = std::max(du, std::abs(u0(X, c, t) - v.u(X, c, 0.0)));
        }
        dp = std::max(dp, std::abs(p(X, t) - v.p(X, t)));
        pmax = std::max(pmax, std::abs(v.p(X, t)));
      }
  std::printf(
      "scene formulas against AdvectedVortex.h: max |du| %.2e (swirl %.2f), max |dp| %.2e (of %.2f)\n", du,
      umax, dp, pmax);
  EXPECT_GT(umax, 0.5);  // the vortex was sampled
  EXPECT_LT(du, 1e-13);
  EXPECT_LT(dp, 1e-13 * pmax);
}
