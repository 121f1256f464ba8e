// The time-step checks of INSHierarchyIntegrator: the advective
// Courant number on each level's own spacing, the refusal of a Δt past max_cfl before the state is
// touched, and the implicit viscous term of the predictor above INSOptions::implicit_predictor_above.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "amr/Composite.h"
#include "amr/Error.h"
#include "hypre_env.h"
#include "ins_hierarchy_setup.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

namespace {

// Level 1 over [1/4, 3/4]^2 with ratio 4: h = 1/8 and 1/32.
Config<2> two_levels() {
  Config<2> c;
  c.n0 = 8;
  c.ratios = {4};
  c.boxes = {{Box<2>({2, 2}, {5, 5})}};
  return c;
}

std::uint64_t state(const INSHierarchyIntegrator<2>& ins) {
  return digest(ins.hierarchy(), ins.fields(), {ins.velocity_field(), ins.pressure_field()});
}

}  // namespace

TEST(INSHierarchyCourant, CourantNumberTakesEachLevelOnItsOwnSpacing) {
  TGRun r = tg_setup(two_levels(), 1, AdvectionScheme::centered, 0.25);
  const double U = 0.7, dt = 1e-3;
  // u_x = U left of the fine level (coarse cells only), 0.2 U elsewhere: the coarse level gives
  // U dt/(1/8) = 8 U dt, the fine one 0.2 U dt/(1/32) = 6.4 U dt. A check of max|u| on the finest
  // spacing alone would say 32 U dt.
  r.ins->initialize(
      [&](const std::array<double, 2>& x, int c) { return c == 0 ? (x[0] < 0.2 ? U : 0.2 * U) : 0.0; });
  EXPECT_NEAR(r.ins->courant_number(dt), 8 * U * dt, 1e-15);
  r.ins->initialize([&](const std::array<double, 2>&, int c) { return c == 1 ? -U : 0.0; });
  EXPECT_NEAR(r.ins->courant_number(dt), 32 * U * dt, 1e-15);
  EXPECT_EQ(r.ins->max_cfl(), 1.0);
  EXPECT_NEAR(r.ins->viscous_number(dt), tg_nu * dt * 32 * 32, 1e-15);
}

TEST(INSHierarchyCourant, AStepPastTheLimitIsAnInputErrorAndLeavesTheStateUntouched) {
  TGRun r = tg_setup(two_levels(), 1, AdvectionScheme::centered, 0.25);
  const double h = 1.0 / 32, dt = 1.5 * h;  // max|u⁰| ≈ 1 on the fine level: Courant number ≈ 1.5
  ASSERT_GT(r.ins->courant_number(dt), 1.0);
  const std::uint64_t before = state(*r.ins);
  try {
    r.ins->step(0.0, dt);
    FAIL() << "the step past the Courant limit was taken";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("time.dt"), std::string::npos) << what;
    EXPECT_NE(what.find("time.cfl"), std::string::npos) << what;
  }
  EXPECT_EQ(state(*r.ins), before);
  // The largest Δt it names passes.
  EXPECT_NO_THROW(r.ins->step(0.0, 0.99 * dt / r.ins->courant_number(dt)));
  EXPECT_NE(state(*r.ins), before);
}

namespace {

struct PredictorRun {
  TGErrors e;
  bool implicit = false;
  int first_step_helmholtz = 0;
};

PredictorRun predictor_run(int scale, double implicit_above) {
  const Config<2> c = two_levels();
  const double T = 0.25;
  auto h = make_hierarchy(periodic(c), scale);
  INSOptions o = tg_options(AdvectionScheme::godunov_xsppm7);
  o.implicit_predictor_above = implicit_above;
  INSHierarchyIntegrator<2> ins(*h, FluidProperties{1.0, tg_nu}, o);
  ins.initialize([](const auto& x, int comp) { return tg_u(x, comp, 0.0); });
  const int steps = static_cast<int>(std::ceil(T / (0.5 * finest_h(c, scale)) - 1e-9));
  const double dt = T / steps;
  PredictorRun r;
  r.implicit = ins.implicit_predictor(dt);
  for (int s = 0; s < steps; ++s) {
    ins.step(s * dt, dt);
    if (s == 1) r.first_step_helmholtz = ins.stats().helmholtz_iterations;
  }
  r.e = tg_errors(ins, T, dt);
  return r;
}

}  // namespace

TEST(INSHierarchyPredictor, ImplicitViscousTermKeepsTheErrorAndSecondOrder) {
  // implicit_predictor_above = 0: always implicit; 1e300: never.
  const PredictorRun ea = predictor_run(1, 1e300), eb = predictor_run(2, 1e300);
  const PredictorRun ia = predictor_run(1, 0.0), ib = predictor_run(2, 0.0);
  EXPECT_FALSE(ea.implicit);
  EXPECT_TRUE(ia.implicit);
  // D more Helmholtz solves per step (2 to 4 iterations each).
  EXPECT_GE(ia.first_step_helmholtz, ea.first_step_helmholtz + 2);
  const double oe = std::log2(ea.e.u.L2 / eb.e.u.L2), oi = std::log2(ia.e.u.L2 / ib.e.u.L2);
  std::printf(
      "u L2 explicit %.4e %.4e (order %.2f), implicit %.4e %.4e (order %.2f); helmholtz its %d / %d\n",
      ea.e.u.L2, eb.e.u.L2, oe, ia.e.u.L2, ib.e.u.L2, oi, ea.first_step_helmholtz, ia.first_step_helmholtz);
  EXPECT_GT(oi, 1.9);
  EXPECT_NEAR(ia.e.u.L2 / ea.e.u.L2, 1.0, 0.05);
  EXPECT_NEAR(ib.e.u.L2 / eb.e.u.L2, 1.0, 0.05);
  EXPECT_NE(ia.e.u.L2, ea.e.u.L2);  // the two paths differ
}
