// The scenes with physical boundaries through the executable: the lid-driven cavity at Re 100 on 64²
// against Ghia et al. (1982), the traction-driven channel against exact Poiseuille flow, the Dirichlet
// Taylor–Green vortex at second order, and a time step past the CFL limit refused with its key.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "RunOutputs.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;
std::string scene(const std::string& name) {
  return VALVEFLOW_SOURCE_DIR "/drivers/scenes/" + name + ".toml";
}
int run_quiet(const std::string& cmd, const std::filesystem::path& log) {
  return std::system((cmd + " > " + log.string() + " 2>&1").c_str());
}
}  // namespace

TEST(LidCavityScene, Re100On64CellsIsSteadyAndWithinGhiaDeviationMeasured) {
  valveflow::driver::testing::TempDir dir;
  ASSERT_EQ(
      run_quiet(valveflow_exe + " run " + scene("lid_cavity_2d") + " --out " + (dir.path() / "a").string(),
                dir.path() / "log"),
      0);
  const std::string s = slurp(dir.path() / "a" / "summary.json");
  EXPECT_EQ(json_number(s, "steady"), 1.0);
  // Measured 0.0034 (u) and 0.0080 (v) at 64² (docs/verification.md).
  EXPECT_LT(json_number(s, "ghia_max_dev_u"), 0.0040);
  EXPECT_LT(json_number(s, "ghia_max_dev_v"), 0.0090);
  EXPECT_GT(json_number(s, "ghia_max_dev_u"), 0.0);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "a" / "probe_u_vertical.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "a" / "probe_v_horizontal.csv"));
}

TEST(PoiseuilleChannelScene, SteadyWithSecondOrderFluxAndPeakAtRoundOffLevel) {
  valveflow::driver::testing::TempDir dir;
  for (const char* n : {"32", "64"})
    ASSERT_EQ(run_quiet(valveflow_exe + " run " + scene("poiseuille_channel_2d") + " --set grid.n=" + n +
                            " --out " + (dir.path() / n).string(),
                        dir.path() / "log"),
              0);
  const std::string a = slurp(dir.path() / "32" / "summary.json"),
                    b = slurp(dir.path() / "64" / "summary.json");
  EXPECT_EQ(json_number(b, "steady"), 1.0);
  EXPECT_GE(std::log2(json_number(a, "flux_rel_error") / json_number(b, "flux_rel_error")), 1.9);
  EXPECT_LT(json_number(b, "peak_rel_error"),
            1e-5);  // the centre-cell mean is exact for the discrete parabola
}

TEST(TaylorGreenDirichletScene, VelocityAndPressureFallAtSecondOrder) {
  valveflow::driver::testing::TempDir dir;
  for (const char* n : {"32", "64"})
    ASSERT_EQ(run_quiet(valveflow_exe + " run " + scene("taylor_green_dirichlet_2d") + " --set grid.n=" + n +
                            " --out " + (dir.path() / n).string(),
                        dir.path() / "log"),
              0);
  const std::string a = slurp(dir.path() / "32" / "summary.json"),
                    b = slurp(dir.path() / "64" / "summary.json");
  EXPECT_GE(std::log2(json_error(a, "u", "L2") / json_error(b, "u", "L2")), 1.9);
  EXPECT_GE(std::log2(json_error(a, "p", "L2") / json_error(b, "p", "L2")), 1.8);
}

TEST(BoundaryScenes, ADtPastTheCflLimitIsAnInputErrorNamingTheKey) {
  valveflow::driver::testing::TempDir dir;
  const auto log = dir.path() / "log";
  EXPECT_NE(run_quiet(valveflow_exe + " run " + scene("lid_cavity_2d") + " --set time.dt=0.5 --out " +
                          (dir.path() / "a").string(),
                      log),
            0);
  const std::string text = slurp(log);
  EXPECT_NE(text.find("time.dt"), std::string::npos) << text;
  EXPECT_EQ(text.find("nan"), std::string::npos) << text;
}

TEST(TaylorGreenDirichletScene, OnTwoLevelsAtTheWallsVelocityFallsAtSecondOrder) {
  // amr.levels = 2 over the corner quarter [0, ½]² (touching the walls x = 0 and y = 0): the hierarchy
  // integrator; the summary's errors are composite norms over uncovered cells.
  valveflow::driver::testing::TempDir dir;
  for (const char* n : {"16", "32"})
    ASSERT_EQ(run_quiet(valveflow_exe + " run " + scene("taylor_green_dirichlet_2d") + " --set grid.n=" + n +
                            " --set amr.levels=2 --set \"amr.refine_boxes=[1, 0.0, 0.0, 0.5, 0.5]\" --out " +
                            (dir.path() / n).string(),
                        dir.path() / "log"),
              0)
        << slurp(dir.path() / "log");
  const std::string a = slurp(dir.path() / "16" / "summary.json"),
                    b = slurp(dir.path() / "32" / "summary.json");
  EXPECT_EQ(json_number(b, "levels"), 2.0);
  EXPECT_GE(std::log2(json_error(a, "u", "L1") / json_error(b, "u", "L1")), 1.9);
  EXPECT_GE(std::log2(json_error(a, "u", "L2") / json_error(b, "u", "L2")), 1.9);
}
