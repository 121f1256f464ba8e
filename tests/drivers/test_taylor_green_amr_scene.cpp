// The taylor_green scene on two levels (drivers/scenes/taylor_green_2d_amr.toml) through the
// executable: the composite velocity error converges at second order under grid.n, and its size
// against the uniform grid of the finest spacing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "RunOutputs.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;
const std::string amr_scene = VALVEFLOW_SOURCE_DIR "/drivers/scenes/taylor_green_2d_amr.toml";
const std::string uniform_scene = VALVEFLOW_SOURCE_DIR "/drivers/scenes/taylor_green_2d.toml";

}  // namespace

TEST(TaylorGreenAmrScene, TwoLevelVelocityErrorFallsAtSecondOrder) {
  valveflow::driver::testing::TempDir dir;
  const auto a = dir.path() / "a", b = dir.path() / "b", u = dir.path() / "u";
  ASSERT_EQ(run_quiet(valveflow_exe + " run " + amr_scene + " --set grid.n=32 --out " + a.string()), 0);
  ASSERT_EQ(run_quiet(valveflow_exe + " run " + amr_scene + " --set grid.n=64 --out " + b.string()), 0);
  ASSERT_EQ(run_quiet(valveflow_exe + " run " + uniform_scene + " --set grid.n=64 --out " + u.string()), 0);
  const std::string ja = slurp(a / "summary.json"), jb = slurp(b / "summary.json"),
                    ju = slurp(u / "summary.json");
  ASSERT_NE(ja.find("\"levels\": 2"), std::string::npos);
  const double ea = json_error(ja, "u", "L1"), eb = json_error(jb, "u", "L1"), eu = json_error(ju, "u", "L1");
  ASSERT_GT(ea, 0);
  ASSERT_GT(eb, 0);
  ASSERT_GT(eu, 0);
  const double order = std::log2(ea / eb);
  std::printf("2 levels: u L1 %.3e (n=32) %.3e (n=64), order %.2f; uniform n=64 %.3e, ratio %.2f\n", ea, eb,
              order, eu, ea / eu);
  EXPECT_GT(order, 1.85);
  EXPECT_LT(order, 2.3);
  // Measured 6.0 (7.4 before the face-averaged composite gradient): 1.6× the uniform n=32 error. The
  // rest is the vortex sheet that the level-wise O(h²) truncation of G p and N leaves on an interface
  // that cuts the vortex along a separatrix (docs/verification.md, "Navier–Stokes on a hierarchy").
  EXPECT_LT(ea / eu, 6.3);
}
