// The scenes with physical boundaries through the executable: the lid-driven cavity at Re 100 on 64²
// and Re 400 on 32² against Ghia, Ghia & Shin (1982), the traction-driven channel against exact
// Poiseuille flow, the Dirichlet Taylor–Green vortex at second order, a time step past the CFL limit
// refused with its key or reduced (time.cfl_violation), the implicit predictor at a large νΔt/h², and
// the cavity refined where |ω| > amr.tag_vorticity against the uniform fine grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>

#include "RunOutputs.h"
#include "StabilityRuns.h"
#include "TempDir.h"
#include "amr/Checkpoint.h"
#include "amr/Comm.h"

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
  // The exact flux G H³/12μ = 1/12 through both ends.
  const double Q = 1.0 / 12;
  const auto flux_error = [&](const std::string& s) { return std::abs(json_number(s, "flux_x_lo") - Q) / Q; };
  std::printf("channel flux error 32: %.3e  64: %.3e; u max error %.3e -> %.3e, p max %.3e\n", flux_error(a),
              flux_error(b), json_error(a, "u", "max"), json_error(b, "u", "max"), json_error(b, "p", "max"));
  EXPECT_GE(std::log2(flux_error(a) / flux_error(b)), 1.9);
  EXPECT_NEAR(json_number(b, "flux_x_hi"), json_number(b, "flux_x_lo"), 1e-6 * Q);
  EXPECT_GE(std::log2(json_error(a, "u", "L2") / json_error(b, "u", "L2")), 1.9);
  // The linear pressure to the solver tolerance (2.4e-11 on 32 cells across), and to the remaining
  // transient where the steady tolerance stops the run (1.3e-7 on 64).
  EXPECT_LT(json_error(a, "p", "max"), 1e-8);
  EXPECT_LT(json_error(b, "p", "max"), 1e-6);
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

TEST(LidCavityScene, Re400On32CellsIsSteadyAndWithinGhiaDeviationMeasured) {
  valveflow::driver::testing::TempDir dir;
  ASSERT_EQ(
      run_quiet(valveflow_exe + " run " + scene("lid_cavity_2d") +
                    " --set fluid.mu=0.0025 --set grid.n=32 --set time.cfl=0.5 --set time.end=100 --out " +
                    (dir.path() / "a").string(),
                dir.path() / "log"),
      0);
  const std::string s = slurp(dir.path() / "a" / "summary.json");
  EXPECT_EQ(json_number(s, "steady"), 1.0);
  // Measured on 32² at CFL 0.5: max 0.0500 (u), 0.0482 (v); RMS 0.0279, 0.0337 (docs/verification.md).
  EXPECT_LT(json_number(s, "ghia_max_dev_u"), 0.055);
  EXPECT_LT(json_number(s, "ghia_max_dev_v"), 0.053);
  EXPECT_LT(json_number(s, "ghia_rms_dev_u"), 0.031);
  EXPECT_LT(json_number(s, "ghia_rms_dev_v"), 0.037);
  EXPECT_GT(json_number(s, "ghia_rms_dev_v"), 0.01);  // 32² is far from Ghia's 129²: the deviation is real
}

TEST(CflViolation, StopEndsTheRunWithAnInputErrorNamingTimeDtBeforeAnyNan) {
  valveflow::driver::testing::TempDir dir;
  const auto log = dir.path() / "log";
  // Δt = 0.05 on 32² cells: max|u|Δt/h ≈ 1.6 at the first step of the vortex. The velocity scale
  // flow.speed = 0.5 passes the check before the run (0.8), so the step's own check stops it.
  EXPECT_EQ(run_quiet(valveflow_exe + " run " + scene("taylor_green_2d") +
                          " --set grid.n=32 --set time.dt=0.05 --set flow.speed=0.5 --out " +
                          (dir.path() / "a").string(),
                      log),
            2 << 8);  // exit status 2: an input error
  const std::string text = slurp(log);
  EXPECT_NE(text.find("time.dt"), std::string::npos) << text;
  EXPECT_NE(text.find("time.cfl"), std::string::npos) << text;
  EXPECT_EQ(text.find("nan"), std::string::npos) << text;
  EXPECT_EQ(slurp(dir.path() / "a" / "timeseries.csv").find("nan"), std::string::npos);
  EXPECT_NE(slurp(dir.path() / "a" / "summary.json").find("\"status\": \"refused\""), std::string::npos);
}

TEST(CflViolation, ReduceLowersDtToTimeCflOverMaxUAndCountsIt) {
  valveflow::driver::testing::TempDir dir;
  const auto out = dir.path() / "a";
  ASSERT_EQ(run_quiet(valveflow_exe + " run " + scene("taylor_green_2d") +
                          " --set grid.n=32 --set time.dt=0.05 --set time.cfl_violation=reduce --out " +
                          out.string(),
                      dir.path() / "log"),
            0);
  const std::string s = slurp(out / "summary.json");
  EXPECT_EQ(json_number(s, "cfl_reductions"), 1.0);
  EXPECT_NEAR(json_number(s, "t_end"), 0.25, 1e-12);  // still ends at time.end
  // time.cfl = 0.5 of the scene: Δt ≤ 0.5 h / max|u⁰| with max|u⁰| < 1, and not much smaller.
  const auto dt = read_timeseries(out / "timeseries.csv")["dt"];
  ASSERT_FALSE(dt.empty());
  // (The last step is shortened to land on time.end.)
  EXPECT_GT(dt.front(), 0.45 / 32);
  EXPECT_LE(dt.front() * 32 * 0.999, 0.5 / 0.99);
  EXPECT_NE(slurp(out / "log.txt").find("dt reduced"), std::string::npos);
  // The lid cavity checks every step: u = 0 passes the first, the flow it starts fails a later one.
  const auto cav = dir.path() / "cav";
  ASSERT_EQ(run_quiet(valveflow_exe + " run " + scene("lid_cavity_2d") +
                          " --set grid.n=32 --set time.dt=0.05 --set time.max_steps=20"
                          " --set time.cfl_violation=reduce --out " +
                          cav.string(),
                      dir.path() / "log"),
            0);
  EXPECT_GE(json_number(slurp(cav / "summary.json"), "cfl_reductions"), 1.0);
  const auto cdt = read_timeseries(cav / "timeseries.csv")["dt"];
  ASSERT_EQ(cdt.size(), 20u);
  EXPECT_EQ(cdt.front(), 0.05);
  EXPECT_LT(cdt.back(), 0.05);
}

TEST(LidCavityScene, ImplicitPredictorKeepsTheTimeStepAtViscousNumber25) {
  // Re 1 on 32² at CFL 0.8: νΔt/h² = 25.6. The explicit predictor throws max|u| to ~160 in the first
  // step, so that time.cfl_violation = "reduce" shrinks Δt 200-fold; the implicit one keeps max|u|
  // near the lid speed (CN still overshoots it once: one reduction to about 0.014).
  valveflow::driver::testing::TempDir dir;
  auto final_dt = [&](const std::string& above, const std::string& name) {
    EXPECT_EQ(run_quiet(valveflow_exe + " run " + scene("lid_cavity_2d") +
                            " --set grid.n=32 --set fluid.mu=1 --set time.max_steps=50"
                            " --set \"flow.diagnostics=['centre_lines']\""  // Ghia has no Re 1
                            " --set time.cfl_violation=reduce --set fluid.implicit_predictor_above=" +
                            above + " --out " + (dir.path() / name).string(),
                        dir.path() / "log"),
              0);
    const auto dt = read_timeseries(dir.path() / name / "timeseries.csv")["dt"];
    return dt.empty() ? NAN : dt.back();
  };
  EXPECT_GT(final_dt("1", "implicit"), 0.01);
  EXPECT_LT(final_dt("1e9", "explicit"), 0.001);
}

TEST(LidCavityScene, VorticityTagsUnderTheLidOn16CellsStayWithinTheUniform32GhiaDeviation) {
  // Re 100, base 16² with a second level (ratio 2) where |ω| > 7 (amr.tag_vorticity), regridded every
  // 10 steps, against the uniform grid of the fine spacing, both to t = 30 (CFL 0.8 on the finest
  // spacing; neither falls below flow.steady_tol there: the bounded xsPPM7 oscillation).
  valveflow::driver::testing::TempDir dir;
  ASSERT_EQ(run_quiet(valveflow_exe + " run " + scene("lid_cavity_2d") +
                          " --set grid.n=16 --set amr.levels=2 --set amr.tag_vorticity=7 --set "
                          "amr.regrid_interval=10 --out " +
                          (dir.path() / "amr").string(),
                      dir.path() / "log"),
            0)
      << slurp(dir.path() / "log");
  ASSERT_EQ(run_quiet(valveflow_exe + " run " + scene("lid_cavity_2d") + " --set grid.n=32 --out " +
                          (dir.path() / "u32").string(),
                      dir.path() / "log"),
            0);
  const std::string a = slurp(dir.path() / "amr" / "summary.json"),
                    u = slurp(dir.path() / "u32" / "summary.json");
  std::printf("tagged 16 + 32: Ghia u %.4f v %.4f, %g cells | uniform 32²: u %.4f v %.4f\n",
              json_number(a, "ghia_max_dev_u"), json_number(a, "ghia_max_dev_v"), json_number(a, "cells"),
              json_number(u, "ghia_max_dev_u"), json_number(u, "ghia_max_dev_v"));
  // From rest nothing is tagged; the first regrids make the fine level; it covers a small part.
  const auto cells = read_timeseries(dir.path() / "amr" / "timeseries.csv")["cells"];
  ASSERT_FALSE(cells.empty());
  EXPECT_EQ(cells.front(), 256.0);
  EXPECT_GT(cells.back(), 256.0);
  EXPECT_LE(cells.back(), 256.0 + 0.25 * 1024);
  // The fine boxes of the last checkpoint sit in the upper half and cover both lid corners, where the
  // moving lid meets the walls (measured: the one box [(0,24)..(31,31)], the lid's shear layer).
  std::vector<std::filesystem::path> chk;
  for (const auto& e : std::filesystem::directory_iterator(dir.path() / "amr" / "checkpoints"))
    chk.push_back(e.path());
  ASSERT_FALSE(chk.empty());
  std::sort(chk.begin(), chk.end());
  const valveflow::amr::CheckpointReader<2> in(chk.back().string(), valveflow::Comm::self());
  ASSERT_EQ(in.num_levels(), 2);
  const auto boxes = in.level_boxes(1);
  ASSERT_FALSE(boxes.empty());
  bool left = false, right = false;
  for (const auto& b : boxes) {
    std::cout << "level 1 box " << b << "\n";
    EXPECT_GE(b.lo[1], 16) << b;
    left = left || b.contains(valveflow::amr::IntVect<2>(0, 31));
    right = right || b.contains(valveflow::amr::IntVect<2>(31, 31));
  }
  EXPECT_TRUE(left && right);
  // Measured 0.0057 / 0.0052 against 0.0053 / 0.0060 (docs/verification.md): the largest deviation
  // below the uniform one, u within 10 % of it, v below it.
  const double au = json_number(a, "ghia_max_dev_u"), av = json_number(a, "ghia_max_dev_v");
  const double uu = json_number(u, "ghia_max_dev_u"), uv = json_number(u, "ghia_max_dev_v");
  EXPECT_LT(std::max(au, av), std::max(uu, uv));
  EXPECT_LT(au, 1.1 * uu);
  EXPECT_LT(av, uv);
}
