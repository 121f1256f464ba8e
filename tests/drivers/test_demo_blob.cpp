// The default scene end to end: it runs, follows the rotating blob with an error that a broken ghost
// fill or regrid would blow up, restarts from a checkpoint bit for bit, and gives the same state on
// 2 ranks as on 1 (checkpoints are read on any number of ranks).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "RunOutputs.h"
#include "TempDir.h"

namespace fs = std::filesystem;

namespace {
const std::string exe = VALVEFLOW_BINARY_DIR "/valveflow";
const std::string scene = VALVEFLOW_SOURCE_DIR "/drivers/scenes/demo_blob_2d.toml";
// A clean environment: this test process is itself an MPI singleton, whose variables would confuse
// a nested mpiexec.
const std::string mpi =
    "env -i PATH=/usr/local/bin:/usr/bin:/bin HOME=/tmp OMPI_ALLOW_RUN_AS_ROOT=1 "
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
    "mpiexec --oversubscribe -n 2 ";

using valveflow::driver::testing::json_string;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
double json_number(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": ([-0-9.eE+]+)"))) return -1;
  return std::stod(m[1]);
}
int run(const std::string& cmd) { return std::system((cmd + " > /dev/null 2>&1").c_str()); }
}  // namespace

TEST(DemoBlob, FollowsTheRotatingBlobAccurately) {
  valveflow::driver::testing::TempDir dir;
  ASSERT_EQ(run(exe + " run " + scene + " --out " + (dir.path() / "a").string()), 0);
  const std::string s = slurp(dir.path() / "a" / "summary.json");
  EXPECT_EQ(json_number(s, "levels"), 2);
  EXPECT_EQ(json_number(s, "t_end"), 0.25);
  // Measured 1.20e-3 / 5.25e-3 / 9.07e-2 on 64 + 1 level of ratio 2 (minmod-limited, so the peak clips).
  EXPECT_LT(json_number(s, "L1"), 1.5e-3);
  EXPECT_LT(json_number(s, "L2"), 6.5e-3);
  EXPECT_LT(json_number(s, "max"), 0.12);
  // After a quarter turn counter-clockwise about (0.5, 0.5) the centre (0.5, 0.75) is at (0.25, 0.5).
  EXPECT_NEAR(json_number(s, "centroid_x"), 0.25, 2e-3);
  EXPECT_NEAR(json_number(s, "centroid_y"), 0.5, 2e-3);
  EXPECT_TRUE(fs::exists(dir.path() / "a" / "viz" / "blob_00000250.hdf"));
}

TEST(DemoBlob, RestartReproducesTheUninterruptedRunBitForBit) {
  valveflow::driver::testing::TempDir dir;
  const auto a = dir.path() / "a", b = dir.path() / "b";
  ASSERT_EQ(run(exe + " run " + scene + " --out " + a.string()), 0);
  ASSERT_EQ(run(exe + " run " + scene + " --out " + b.string() + " --restart " +
                (a / "checkpoints" / "chk_00000100.h5").string()),
            0);
  const std::string full = json_string(slurp(a / "summary.json"), "state_digest");
  ASSERT_EQ(full.size(), 16u);
  EXPECT_EQ(json_string(slurp(b / "summary.json"), "state_digest"), full);
}

TEST(DemoBlob, TwoRanksGiveTheSameStateAndReadOneRankCheckpoints) {
  valveflow::driver::testing::TempDir dir;
  const auto a = dir.path() / "a", b = dir.path() / "b", c = dir.path() / "c";
  ASSERT_EQ(run(exe + " run " + scene + " --out " + a.string()), 0);
  ASSERT_EQ(run(mpi + exe + " run " + scene + " --out " + b.string()), 0);
  ASSERT_EQ(run(mpi + exe + " run " + scene + " --out " + c.string() + " --restart " +
                (a / "checkpoints" / "chk_00000200.h5").string()),
            0);
  const std::string full = json_string(slurp(a / "summary.json"), "state_digest");
  EXPECT_EQ(json_string(slurp(b / "summary.json"), "state_digest"), full);
  EXPECT_EQ(json_string(slurp(c / "summary.json"), "state_digest"), full);
}

TEST(DemoBlob, RestartFromAnotherDimensionIsAnInputError) {
  valveflow::driver::testing::TempDir dir;
  const auto a = dir.path() / "a";
  ASSERT_EQ(run(exe + " run " + scene + " --out " + a.string()), 0);
  const int rc = run(exe + " run " + scene + " --set dim=3 --set domain.lo=[0,0,0] --set domain.hi=[1,1,1] " +
                     "--set blob.center=[0.5,0.75,0.5] --out " + (dir.path() / "b").string() + " --restart " +
                     (a / "checkpoints" / "chk_00000100.h5").string());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
}

TEST(DemoBlob, InterruptWritesACheckpointAndTheRunContinuesFromIt) {
  valveflow::driver::testing::TempDir dir;
  const auto a = dir.path() / "a";
  // A run far too long to finish, stopped by SIGINT half a second into stepping: exit code 3, a checkpoint, a
  // summary that says so; the checkpoint restarts.
  const int rc = valveflow::driver::testing::interrupt_run(
      exe + " run " + scene + " --set grid.n=128 --set time.end=100 --out " + a.string(),
      a / "timeseries.csv", 0.5);
  ASSERT_EQ(WEXITSTATUS(rc), 3);
  EXPECT_EQ(json_string(slurp(a / "summary.json"), "status"), "interrupted");
  std::vector<fs::path> chk;
  for (const auto& e : fs::directory_iterator(a / "checkpoints")) chk.push_back(e.path());
  ASSERT_FALSE(chk.empty());
  std::sort(chk.begin(), chk.end());
  const auto b = dir.path() / "b";
  ASSERT_EQ(run(exe + " run " + scene + " --set grid.n=128 --set time.max_steps=5 --out " + b.string() +
                " --restart " + chk.back().string()),
            0);
  EXPECT_EQ(json_string(slurp(b / "summary.json"), "status"), "finished");
}
