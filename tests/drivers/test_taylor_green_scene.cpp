// The taylor_green scene through the executable: second-order velocity error between two grids, the
// same answer on 2 ranks (to solver tolerance), and the fluid keys' checks.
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
const std::string scene = VALVEFLOW_SOURCE_DIR "/drivers/scenes/taylor_green_2d.toml";

// errors.<field>.<norm> from summary.json.
}  // namespace

TEST(TaylorGreenScene, VelocityErrorFallsAtSecondOrder) {
  valveflow::driver::testing::TempDir dir;
  ASSERT_EQ(
      run_quiet(valveflow_exe + " run " + scene + " --set grid.n=32 --out " + (dir.path() / "a").string()),
      0);
  ASSERT_EQ(
      run_quiet(valveflow_exe + " run " + scene + " --set grid.n=64 --out " + (dir.path() / "b").string()),
      0);
  const std::string a = slurp(dir.path() / "a" / "summary.json"),
                    b = slurp(dir.path() / "b" / "summary.json");
  EXPECT_GE(std::log2(json_error(a, "u", "L2") / json_error(b, "u", "L2")), 1.9);
  EXPECT_GE(std::log2(json_error(a, "u", "max") / json_error(b, "u", "max")), 1.8);
  EXPECT_GE(std::log2(json_error(a, "p", "L2") / json_error(b, "p", "L2")), 1.5);
}

TEST(TaylorGreenScene, TwoRanksAgreeWithOneToSolverTolerance) {
  valveflow::driver::testing::TempDir dir;
  ASSERT_EQ(run_quiet(valveflow_exe + " run " + scene + " --set grid.n=32 --set amr.max_box_size=16 --out " +
                      (dir.path() / "a").string()),
            0);
  ASSERT_EQ(run_quiet(clean_mpiexec + valveflow_exe + " run " + scene +
                      " --set grid.n=32 --set amr.max_box_size=16 --out " + (dir.path() / "b").string()),
            0);
  const std::string a = slurp(dir.path() / "a" / "summary.json"),
                    b = slurp(dir.path() / "b" / "summary.json");
  const double ea = json_error(a, "u", "L2"), eb = json_error(b, "u", "L2");
  ASSERT_GT(ea, 0);
  EXPECT_NEAR(ea, eb, 1e-8 * ea + 1e-12);
}

TEST(TaylorGreenScene, BadViscosityIsAnInputErrorAndNothingIsWritten) {
  valveflow::driver::testing::TempDir dir;
  EXPECT_EQ(WEXITSTATUS(run_quiet(valveflow_exe + " run " + scene + " --set fluid.mu=-1 --out " +
                                  (dir.path() / "b").string())),
            2);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "b"));
}
