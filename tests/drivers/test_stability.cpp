// Short stability runs at the Courant limit max_cfl = 1 and at 0.9: 10³ steps on 32² of the decaying
// Taylor–Green vortex and of the lid cavity at Re 1000 (the 10⁴-step runs on 64² are in
// test_stability_long.cpp).
#include "StabilityRuns.h"

namespace {
using namespace valveflow::driver::testing;
constexpr std::int64_t kSteps = 1000;
}  // namespace

TEST(Stability, TaylorGreenAtCfl1For1000StepsNeverGainsEnergy) {
  expect_taylor_green_stable(taylor_green_at_cfl(32, 1.0, kSteps), kSteps);
}
TEST(Stability, TaylorGreenAtCfl09For1000StepsNeverGainsEnergy) {
  expect_taylor_green_stable(taylor_green_at_cfl(32, 0.9, kSteps), kSteps);
}
TEST(Stability, LidCavityRe1000AtCfl1For1000StepsStaysBounded) {
  expect_cavity_stable(cavity_at_cfl(32, 1.0, kSteps), kSteps);
}
TEST(Stability, LidCavityRe1000AtCfl09For1000StepsStaysBounded) {
  expect_cavity_stable(cavity_at_cfl(32, 0.9, kSteps), kSteps);
}
