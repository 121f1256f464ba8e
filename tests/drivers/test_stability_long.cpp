// 10⁴ steps at the Courant limit max_cfl = 1 and at 0.9 on 64²: the decaying Taylor–Green vortex and
// the lid cavity at Re 1000. Minutes each: labelled `long` and skipped unless VALVEFLOW_LONG_TESTS=1
// (README, "Long tests"); test_stability.cpp runs 10³ steps on 32² in the default suite. The results
// (energy ratio, max|D·u|, wall time) are printed and recorded in docs/verification.md § Stability.
#include <cstdlib>
#include <iostream>

#include "StabilityRuns.h"

namespace {
using namespace valveflow::driver::testing;
constexpr std::int64_t kSteps = 10000;

bool long_tests_enabled() {
  const char* v = std::getenv("VALVEFLOW_LONG_TESTS");
  return v && std::string(v) == "1";
}
#define SKIP_UNLESS_LONG() \
  if (!long_tests_enabled()) GTEST_SKIP() << "a long test: set VALVEFLOW_LONG_TESTS=1 to run it"

void print(const char* what, const StabilityResult& r) {
  std::cout << what << ": max KE / KE0 " << r.ke_max / r.ke0 << ", max|D.u| " << r.div_max
            << " (first 10 %: " << r.div_early << "), wall " << r.wall_s << " s\n";
}
}  // namespace

TEST(StabilityLong, TaylorGreenAtCfl1For10000StepsNeverGainsEnergy) {
  SKIP_UNLESS_LONG();
  const auto r = taylor_green_at_cfl(64, 1.0, kSteps);
  print("taylor_green 64^2 cfl 1", r);
  expect_taylor_green_stable(r, kSteps);
}
TEST(StabilityLong, TaylorGreenAtCfl09For10000StepsNeverGainsEnergy) {
  SKIP_UNLESS_LONG();
  const auto r = taylor_green_at_cfl(64, 0.9, kSteps);
  print("taylor_green 64^2 cfl 0.9", r);
  expect_taylor_green_stable(r, kSteps);
}
TEST(StabilityLong, LidCavityRe1000AtCfl1For10000StepsStaysBounded) {
  SKIP_UNLESS_LONG();
  const auto r = cavity_at_cfl(64, 1.0, kSteps);
  print("lid_cavity Re 1000 64^2 cfl 1", r);
  expect_cavity_stable(r, kSteps);
}
TEST(StabilityLong, LidCavityRe1000AtCfl09For10000StepsStaysBounded) {
  SKIP_UNLESS_LONG();
  const auto r = cavity_at_cfl(64, 0.9, kSteps);
  print("lid_cavity Re 1000 64^2 cfl 0.9", r);
  expect_cavity_stable(r, kSteps);
}
