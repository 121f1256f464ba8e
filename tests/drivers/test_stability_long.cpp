// 10⁴ steps at the Courant limit max_cfl = 1 and at 0.9 on 64²: the decaying Taylor–Green vortex and
// the lid cavity at Re 1000. Minutes each: labelled `long` and skipped unless VALVEFLOW_LONG_TESTS=1
// (README, "Long tests"); test_stability.cpp runs 10³ steps on 32² in the default suite. The results
// (energy ratio, max|D·u|, wall time) are printed and recorded in docs/verification.md § Stability.
// Also the lid cavity at Re 400 and 1000 on the grids its comparison with Ghia et al. needs.
#include <iostream>

#include "StabilityRuns.h"
#include "tests/support/long_tests.h"

namespace {
using namespace valveflow::driver::testing;
constexpr std::int64_t kSteps = 10000;

void print(const char* what, const StabilityResult& r) {
  std::cout << what << ": KE first " << r.ke0 << " max " << r.ke_max << " min " << r.ke_min << ", max|D.u| "
            << r.div_max << " (first 10 %: " << r.div_early << "), wall " << r.wall_s << " s\n";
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

// The lid cavity at Re 400 on 64² and Re 1000 on 128² (CFL 0.8) against Ghia, Ghia & Shin (1982):
// steady, and within the deviations measured in docs/verification.md § Lid-driven cavity.
TEST(LidCavityLong, Re400On64AndRe1000On128AreSteadyAndWithinGhiaDeviationMeasured) {
  SKIP_UNLESS_LONG();
  struct Case {
    const char* re;
    const char* mu;  // 1/Re: the lid speed and the side are 1
    const char* n;
    double u_max, v_max, u_rms, v_rms;  // measured
  };
  for (const Case& c : {Case{"400", "0.0025", "64", 0.0095, 0.0081, 0.0054, 0.0049},
                        Case{"1000", "0.001", "128", 0.0061, 0.0078, 0.0031, 0.0040}}) {
    TempDir dir;
    const auto out = dir.path() / "out";
    ASSERT_EQ(run_quiet(valveflow_exe + " run " VALVEFLOW_SOURCE_DIR "/drivers/scenes/lid_cavity_2d.toml" +
                        " --set fluid.mu=" + c.mu + " --set grid.n=" + c.n +
                        " --set time.end=150 --set output.progress_interval=0 --out " + out.string()),
              0);
    const std::string s = slurp(out / "summary.json");
    EXPECT_EQ(json_number(s, "steady"), 1.0) << c.re;
    EXPECT_LT(json_number(s, "ghia_max_dev_u"), 1.1 * c.u_max) << c.re;
    EXPECT_LT(json_number(s, "ghia_max_dev_v"), 1.1 * c.v_max) << c.re;
    EXPECT_LT(json_number(s, "ghia_rms_dev_u"), 1.1 * c.u_rms) << c.re;
    EXPECT_LT(json_number(s, "ghia_rms_dev_v"), 1.1 * c.v_rms) << c.re;
    std::cout << "lid_cavity Re " << c.re << " " << c.n << "^2: wall " << json_number(s, "wall_s") << " s\n";
  }
}
