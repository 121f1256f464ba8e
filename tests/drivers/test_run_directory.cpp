// What a run does with its directory and its time: a refused run writes nothing, a new run does not
// mix with an earlier one, a restart into the same directory continues its history, a restart with
// another Δt or time.end still ends at time.end, a run that fails says so in summary.json, and a grid
// too large for the machine is refused before anything is allocated (drivers/Run.h, FluidRun.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "tests/drivers/RunOutputs.h"
#include "tests/drivers/StabilityRuns.h"
#include "tests/drivers/TempDir.h"

namespace valveflow::driver {
namespace {

using namespace testing;
namespace fs = std::filesystem;

const std::string kTaylorGreen = VALVEFLOW_SOURCE_DIR "/drivers/scenes/taylor_green_2d.toml";

// taylor_green_2d on 32² (16 steps of 1/64 to t = 0.25) with a checkpoint every 10 steps.
std::string tg(const std::string& extra = "") {
  return valveflow_exe + " run " + kTaylorGreen + " --set grid.n=32 --set output.checkpoint_interval=10 " +
         extra;
}

int run_in(const TempDir& dir, const std::string& command) {
  return WEXITSTATUS(std::system(
      (command + " > " + (dir.path() / "stdout").string() + " 2> " + (dir.path() / "stderr").string())
          .c_str()));
}

// Every file under `dir` with its contents.
std::map<std::string, std::string> contents(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) m[fs::relative(e.path(), dir).string()] = slurp(e.path());
  return m;
}

TEST(RunDirectory, ARestartWithAnotherDtOrTimeEndEndsAtTimeEnd) {
  TempDir dir;
  const auto a = dir.path() / "a";
  ASSERT_EQ(run_in(dir, tg("--out " + a.string())), 0) << slurp(dir.path() / "stderr");
  const std::string chk = (a / "checkpoints" / "chk_00000010.h5").string();
  // Smaller and larger Δt than the checkpoint's 1/64: both end at time.end = 0.25.
  for (const char* dt : {"0.005", "0.03"}) {
    const auto out = dir.path() / (std::string("dt") + dt);
    ASSERT_EQ(
        run_in(dir, tg("--set time.dt=" + std::string(dt) + " --restart " + chk + " --out " + out.string())),
        0)
        << slurp(dir.path() / "stderr");
    const std::string s = slurp(out / "summary.json");
    EXPECT_NEAR(json_number(s, "t_end"), 0.25, 1e-14) << dt;
    const auto ts = read_timeseries(out / "timeseries.csv");
    ASSERT_FALSE(ts.at("t").empty());
    EXPECT_NEAR(ts.at("t").back(), 0.25, 1e-14);
    EXPECT_NE(slurp(out / "log.txt").find("the checkpoint's was 0.015625"), std::string::npos);
  }
  // A later time.end continues; one before the checkpoint's time is refused, writing nothing.
  const auto longer = dir.path() / "longer";
  ASSERT_EQ(run_in(dir, tg("--set time.end=0.5 --restart " + chk + " --out " + longer.string())), 0);
  EXPECT_NEAR(json_number(slurp(longer / "summary.json"), "t_end"), 0.5, 1e-14);
  EXPECT_EQ(json_number(slurp(longer / "summary.json"), "steps"), 32.0);  // the checkpoint's Δt kept
  const auto early = dir.path() / "early";
  EXPECT_EQ(run_in(dir, tg("--set time.end=0.05 --restart " + chk + " --out " + early.string())), 2);
  EXPECT_NE(slurp(dir.path() / "stderr").find("time.end = 0.05 is not after"), std::string::npos);
  EXPECT_FALSE(fs::exists(early));
}

TEST(RunDirectory, AFixedDtThatDoesNotLandOnTimeEndIsRefitAndLogged) {
  TempDir dir;
  const auto a = dir.path() / "a";
  ASSERT_EQ(run_in(dir, tg("--set time.dt=0.03 --out " + a.string())), 0);
  const auto dt = read_timeseries(a / "timeseries.csv").at("dt");
  ASSERT_FALSE(dt.empty());
  EXPECT_NEAR(dt.back(), 0.25 / 9, 1e-15);  // ⌈0.25/0.03⌉ = 9 equal steps
  EXPECT_NE(slurp(a / "log.txt").find("(not the 0.03 asked for): 9 equal steps"), std::string::npos);
}

TEST(RunDirectory, ARefusedRestartLeavesTheDirectoryAsItWas) {
  TempDir dir;
  const auto a = dir.path() / "a";
  ASSERT_EQ(run_in(dir, tg("--out " + a.string())), 0);
  const auto before = contents(a);
  const std::string chk = (a / "checkpoints" / "chk_00000010.h5").string();
  // Another grid, a truncated checkpoint, a checkpoint of another scene kind.
  EXPECT_EQ(run_in(dir, tg("--set grid.n=64 --restart " + chk + " --out " + a.string())), 2);
  EXPECT_NE(slurp(dir.path() / "stderr").find("grid.n"), std::string::npos);
  const auto cut = dir.path() / "cut.h5";
  {
    const std::string whole = slurp(chk);
    std::ofstream(cut, std::ios::binary) << whole.substr(0, whole.size() / 2);
  }
  EXPECT_EQ(run_in(dir, tg("--restart " + cut.string() + " --out " + a.string())), 2);
  EXPECT_EQ(run_in(dir, valveflow_exe +
                            " run " VALVEFLOW_SOURCE_DIR "/drivers/scenes/advected_vortex_2d.toml "
                            "--set grid.n=32 --restart " +
                            chk + " --out " + a.string()),
            2);
  EXPECT_EQ(contents(a), before);
}

TEST(RunDirectory, ARestartIntoItsOwnDirectoryContinuesItsHistory) {
  TempDir dir;
  const auto a = dir.path() / "a", whole = dir.path() / "whole";
  ASSERT_EQ(run_in(dir, tg("--out " + whole.string())), 0);
  ASSERT_EQ(run_in(dir, tg("--out " + a.string())), 0);
  // Continue a's run from step 10 in a itself: the rows and checkpoint after step 10 are replaced, not
  // duplicated, and the result is the uninterrupted run's to the bit.
  ASSERT_EQ(run_in(dir, tg("--restart " + (a / "checkpoints" / "chk_00000010.h5").string() + " --out " +
                           a.string())),
            0)
      << slurp(dir.path() / "stderr");
  const auto ts = read_timeseries(a / "timeseries.csv"), tw = read_timeseries(whole / "timeseries.csv");
  EXPECT_EQ(ts.at("step"), tw.at("step"));
  EXPECT_EQ(ts.at("kinetic_energy"), tw.at("kinetic_energy"));
  const std::string s = slurp(a / "summary.json"), w = slurp(whole / "summary.json");
  EXPECT_EQ(json_string(s, "state_digest"), json_string(w, "state_digest"));
  EXPECT_EQ(json_number(s, "cell_steps"), json_number(w, "cell_steps"));  // the work before the restart too
  EXPECT_EQ(json_number(s, "cell_steps"), 16.0 * 32 * 32);
  // From step 10 of a run that went on to 16: chk_16 is this run's again, and no other is left.
  std::vector<std::string> chks;
  for (const auto& e : fs::directory_iterator(a / "checkpoints"))
    chks.push_back(e.path().filename().string());
  std::sort(chks.begin(), chks.end());
  EXPECT_EQ(chks, (std::vector<std::string>{"chk_00000010.h5", "chk_00000016.h5"}));
}

TEST(RunDirectory, ContinueTakesTheNewestGoodCheckpointOrStartsTheRun) {
  // The same command for every job of a run longer than a job limit: --continue starts the run when
  // its directory has no checkpoint, and otherwise continues it from the newest complete one.
  TempDir dir;
  const auto a = dir.path() / "a", whole = dir.path() / "whole";
  ASSERT_EQ(run_in(dir, tg("--out " + whole.string())), 0);
  // First job: nothing there yet; it is stopped by its "job limit" after 10 steps.
  ASSERT_EQ(run_in(dir, tg("--continue --set time.max_steps=10 --out " + a.string())), 0)
      << slurp(dir.path() / "stderr");
  ASSERT_TRUE(fs::exists(a / "checkpoints" / "chk_00000010.h5"));
  // A later checkpoint that a killed job left half-written is passed over.
  {
    std::ofstream bad(a / "checkpoints" / "chk_00000014.h5");
    bad << "truncated";
  }
  ASSERT_EQ(run_in(dir, tg("--continue --out " + a.string())), 0) << slurp(dir.path() / "stderr");
  const std::string err = slurp(dir.path() / "stderr");
  EXPECT_NE(
      err.find("--continue passes over checkpoint '" + (a / "checkpoints" / "chk_00000014.h5").string()),
      std::string::npos)
      << err;
  EXPECT_NE(
      err.find("continuing " + a.string() + " from " + (a / "checkpoints" / "chk_00000010.h5").string()),
      std::string::npos)
      << err;
  const std::string s = slurp(a / "summary.json"), w = slurp(whole / "summary.json");
  EXPECT_EQ(json_string(s, "state_digest"), json_string(w, "state_digest"));
  EXPECT_EQ(read_timeseries(a / "timeseries.csv").at("step"),
            read_timeseries(whole / "timeseries.csv").at("step"));
  // With --restart it is an error: it picks the checkpoint itself.
  EXPECT_EQ(run_in(dir, tg("--continue --restart " + (a / "checkpoints" / "chk_00000010.h5").string() +
                           " --out " + a.string())),
            2);
}

TEST(RunDirectory, ANewRunIntoAnEarlierRunsDirectoryNeedsForceAndThenReplacesIt) {
  TempDir dir;
  const auto a = dir.path() / "a";
  ASSERT_EQ(run_in(dir, tg("--out " + a.string())), 0);
  EXPECT_EQ(run_in(dir, tg("--out " + a.string())), 2);
  EXPECT_NE(slurp(dir.path() / "stderr").find("holds an earlier run"), std::string::npos);
  EXPECT_NE(slurp(dir.path() / "stderr").find("--force"), std::string::npos);
  // A shorter run with --force: nothing of the longer one is left (its checkpoints included).
  dir.write("a/notes.txt", "mine");
  ASSERT_EQ(
      run_in(dir, tg("--set time.end=0.125 --set output.checkpoint_interval=0 --force --out " + a.string())),
      0);
  EXPECT_FALSE(fs::exists(a / "checkpoints" / "chk_00000010.h5"));
  EXPECT_FALSE(fs::exists(a / "checkpoints" / "chk_00000016.h5"));
  EXPECT_TRUE(fs::exists(a / "checkpoints" / "chk_00000008.h5"));
  EXPECT_EQ(read_timeseries(a / "timeseries.csv").at("step").size(), 8u);  // one row per step
  EXPECT_EQ(slurp(a / "notes.txt"), "mine");                               // not a run output: left alone
}

TEST(RunDirectory, ACourantStopMidRunIsAFailedRunWithItsSummaryAndLastCheckpoint) {
  TempDir dir;
  // A uniform body force accelerates the flow until max|u|Δt/h passes 1 at the 4th step.
  const auto scene =
      dir.write("accel.toml",
                "scene = \"fluid\"\ndim = 2\n[domain]\nperiodic = [true, true]\n[grid]\nn = 16\n"
                "[time]\nend = 1.0\ncfl = 0.5\n[flow]\nu = [\"0.5*sin(2*pi*y)\", \"0\"]\n"
                "force = [\"20\", \"0\"]\nspeed = 1.0\n[output]\ncheckpoint_interval = 2\n");
  const auto out = dir.path() / "out";
  EXPECT_EQ(run_in(dir, valveflow_exe + " run " + scene.string() + " --out " + out.string()), 1);
  const std::string err = slurp(dir.path() / "stderr");
  EXPECT_NE(err.find("stopped at step 4"), std::string::npos) << err;
  EXPECT_NE(err.find("chk_00000002.h5"), std::string::npos) << err;
  const std::string s = slurp(out / "summary.json");
  EXPECT_EQ(json_string(s, "status"), "failed");
  EXPECT_NE(json_string(s, "last_checkpoint").find("chk_00000002.h5"), std::string::npos);
  EXPECT_NE(json_string(s, "error").find("Courant"), std::string::npos);
  // What the run did before it stopped (before: only wall_s, status, error and last_checkpoint).
  EXPECT_EQ(json_number(s, "dim"), 2.0);
  EXPECT_EQ(json_number(s, "levels"), 1.0);
  EXPECT_EQ(json_number(s, "cells"), 256.0);
  EXPECT_EQ(json_number(s, "steps"), 3.0);
  EXPECT_GT(json_number(s, "t_end"), 0.0);
}

TEST(RunDirectory, AGridTooLargeForTheMachineIsRefusedBeforeAllocation) {
  TempDir dir;
  const auto out = dir.path() / "out";
  const std::string scene = VALVEFLOW_SOURCE_DIR "/drivers/scenes/taylor_green_3d.toml --set grid.n=4096";
  EXPECT_EQ(run_in(dir, valveflow_exe + " check " + scene), 2);
  EXPECT_EQ(run_in(dir, valveflow_exe + " run " + scene + " --out " + out.string()), 2);
  const std::string err = slurp(dir.path() / "stderr");
  EXPECT_NE(err.find("grid.n = 4096 makes about 6.87e+10 cells"), std::string::npos) << err;
  EXPECT_NE(err.find("GB available"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace valveflow::driver
