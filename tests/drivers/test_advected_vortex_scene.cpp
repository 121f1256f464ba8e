// The advected_vortex scene (drivers/scenes/advected_vortex_2d.toml, here on the unit square with the
// vortex at its centre to keep the runs short) through the executable: second-order convergence on
// uniform grids, levels that follow the vortex reaching the error of the uniform grid of their finest
// spacing with fewer cells, and the Courant check of the hierarchy integrator (time.cfl_violation).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "RunOutputs.h"
#include "StabilityRuns.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;

const std::string scene_file = VALVEFLOW_SOURCE_DIR "/drivers/scenes/advected_vortex_2d.toml";
const std::string unit_box =
    " --set domain.hi=[1,1] --set constants.cx=0.5 --set constants.cy=0.5 --set time.end=0.25";
const std::string follow = " --set amr.tag_vorticity=1 --set amr.regrid_interval=4";

struct Result {
  double L1 = NAN, L2 = NAN, cells = NAN;
};

Result run_scene(const std::filesystem::path& out, const std::string& sets) {
  Result r;
  if (run_quiet(valveflow_exe + " run " + scene_file + unit_box + sets + " --out " + out.string()) != 0)
    return r;
  const std::string j = slurp(out / "summary.json");
  r.L1 = json_error(j, "u", "L1");
  r.L2 = json_error(j, "u", "L2");
  r.cells = json_number(j, "cells");
  return r;
}

// The summary of a run of the unit-box scene with `sets` into out (expecting success).
std::string slurp_summary(const std::filesystem::path& out, const std::string& sets) {
  EXPECT_EQ(run_quiet(valveflow_exe + " run " + scene_file + unit_box + sets + " --out " + out.string()), 0)
      << sets;
  return slurp(out / "summary.json");
}

int run_logged(const std::string& cmd, const std::filesystem::path& log) {
  return std::system((cmd + " > " + log.string() + " 2>&1").c_str());
}

}  // namespace

TEST(AdvectedVortexScene, UniformVelocityErrorFallsAtSecondOrder) {
  TempDir dir;
  const Result a = run_scene(dir.path() / "a", " --set grid.n=64"),
               b = run_scene(dir.path() / "b", " --set grid.n=128");
  const double o1 = std::log2(a.L1 / b.L1), o2 = std::log2(a.L2 / b.L2);
  std::printf("uniform: u L1 %.3e %.3e (order %.2f), L2 %.3e %.3e (order %.2f)\n", a.L1, b.L1, o1, a.L2, b.L2,
              o2);
  // Measured 2.13 and 2.09 (L1, L2) at t = 0.25 (2.16 and 2.09 at t = 0.5).
  EXPECT_GT(o1, 1.9);
  EXPECT_GT(o2, 1.9);
  EXPECT_LT(o1, 2.4);
  EXPECT_LT(o2, 2.4);
}

TEST(AdvectedVortexScene, TwoLevelsFollowingTheVortexMatchTheUniformFineGridWithFewerCells) {
  TempDir dir;
  const Result amr = run_scene(dir.path() / "a", " --set grid.n=32 --set amr.levels=2" + follow);
  const Result uni = run_scene(dir.path() / "u", " --set grid.n=64");
  std::printf("2 levels (n = 32): u L1 %.3e, %g cells; uniform 64: %.3e, %g cells; ratio %.4f\n", amr.L1,
              amr.cells, uni.L1, uni.cells, amr.L1 / uni.L1);
  // Measured 1.000 (L1 and L2) with 2048 cells against 4096: the interface lies where the
  // velocity is the uniform background to 1e-3, so it adds nothing measurable.
  EXPECT_LT(amr.L1 / uni.L1, 1.05);
  EXPECT_LT(amr.L2 / uni.L2, 1.05);
  EXPECT_GT(amr.L1 / uni.L1, 0.95);
  EXPECT_LT(amr.cells, 0.6 * uni.cells);
}

TEST(AdvectedVortexScene, ThreeLevelsAndRatioFourMatchTheUniformFineGrid) {
  TempDir dir;
  const Result a3 = run_scene(dir.path() / "a3", " --set grid.n=16 --set amr.levels=3" + follow);
  const Result a4 =
      run_scene(dir.path() / "a4", " --set grid.n=16 --set amr.levels=2 --set amr.ratio=4" + follow);
  const Result uni = run_scene(dir.path() / "u", " --set grid.n=64");
  std::printf("3 levels: u L1 %.3e (%g cells), ratio 4: %.3e (%g cells), uniform 64: %.3e (%g cells)\n",
              a3.L1, a3.cells, a4.L1, a4.cells, uni.L1, uni.cells);
  EXPECT_LT(a3.L1 / uni.L1, 1.3);
  EXPECT_LT(a4.L1 / uni.L1, 1.3);
  EXPECT_LT(a3.L2 / uni.L2, 1.3);
  EXPECT_LT(a4.L2 / uni.L2, 1.3);
  EXPECT_LT(a3.cells, uni.cells);
  EXPECT_LT(a4.cells, uni.cells);
}

TEST(AdvectedVortexScene, CflViolationOnAHierarchyStopsOrReduces) {
  TempDir dir;
  // Δt = 0.02 with max|u| ≈ 1.9 on the finest spacing 1/64: max|u|Δt/h ≈ 2.4.
  const std::string base = valveflow_exe + " run " + scene_file + unit_box + follow +
                           " --set grid.n=32 --set amr.levels=2 --set time.end=0.1 --set time.dt=0.02"
                           " --set flow.speed=0.7";  // passes the check before the run (U Δt/h = 0.9)
  const auto log = dir.path() / "log";
  EXPECT_EQ(run_logged(base + " --out " + (dir.path() / "s").string(), log), 2 << 8);
  const std::string text = slurp(log);
  EXPECT_NE(text.find("time.dt"), std::string::npos) << text;
  EXPECT_NE(text.find("time.cfl"), std::string::npos) << text;
  EXPECT_NE(text.find("hierarchy"), std::string::npos) << text;
  const auto out = dir.path() / "r";
  ASSERT_EQ(run_logged(base + " --set time.cfl_violation=reduce --out " + out.string(), log), 0)
      << slurp(log);
  const std::string s = slurp(out / "summary.json");
  EXPECT_EQ(json_number(s, "cfl_reductions"), 1.0);
  EXPECT_NEAR(json_number(s, "t_end"), 0.1, 1e-12);
  // time.cfl = 0.5: Δt = 0.5 h/max|u⁰| at most (the last step shortened to end at 0.1).
  const auto dt = read_timeseries(out / "timeseries.csv")["dt"];
  ASSERT_FALSE(dt.empty());
  EXPECT_LT(dt.front(), 0.5 / 64 / 1.5);
  EXPECT_GT(dt.front(), 0.4 / 64 / 2.2);
}

TEST(AdvectedVortexScene, VorticityThresholdsPerLevel) {
  // Three levels following the vortex (grid.n = 16): one threshold for both refining levels is
  // amr.tag_vorticity; a list [1, 1] is the same run to the bit; [1, 1e9] keeps the third level empty
  // (two levels, fewer cells). Too many numbers, a negative one, or both keys are refused.
  TempDir dir;
  const std::string base = " --set grid.n=16 --set amr.levels=3 --set amr.regrid_interval=4";
  const std::string one = slurp_summary(dir / "one", base + " --set amr.tag_vorticity=1");
  const std::string same = slurp_summary(dir / "same", base + " --set 'amr.tag_vorticity_levels=[1, 1]'");
  const std::string two = slurp_summary(dir / "two", base + " --set 'amr.tag_vorticity_levels=[1, 1e9]'");
  EXPECT_EQ(json_string(same, "state_digest"), json_string(one, "state_digest"));
  EXPECT_EQ(json_number(one, "levels"), 3);
  EXPECT_EQ(json_number(two, "levels"), 2);
  EXPECT_LT(json_number(two, "cells"), json_number(one, "cells"));
  for (const auto& [set, expect] : std::vector<std::pair<std::string, std::string>>{
           {"'amr.tag_vorticity_levels=[1, 1, 1]'", "amr.tag_vorticity_levels has 3 numbers"},
           {"'amr.tag_vorticity_levels=[1, -1]'", "each must be ≥ 0"},
           {"'amr.tag_vorticity_levels=[1]' --set amr.tag_vorticity=1", "not both"},
           {"'amr.tag_vorticity_levels=[0, 1]'", "starts with 0, so nothing makes level 1"}}) {
    std::string err;
    EXPECT_EQ(
        run_err(valveflow_exe + " check " + scene_file + unit_box + base + " --set " + set, dir / "e", err),
        2)
        << err;
    EXPECT_NE(err.find(expect), std::string::npos) << set << ": " << err;
  }
}
