// Checkpoint and restart of the fluid scenes end to end: a run of 2N steps and a run restarted from
// the step-N checkpoint of the first end in the same state bit for bit (summary.json's
// state_digest), for each integrator and each kind of state it carries — Godunov advection on one
// level, a hierarchy regridded between the checkpoint and the end, the Adams–Bashforth history of the
// centred scheme with walls (the lagged φ of the tangential correction), traction sides, 3D. A
// checkpoint of another scene kind, dimension or grid is refused naming the file; a run that
// diverges names the step and keeps its last, finite, checkpoint; an interrupted run continues.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "RunOutputs.h"
#include "TempDir.h"
#include "amr/Checkpoint.h"
#include "amr/Loop.h"

namespace fs = std::filesystem;
using namespace valveflow::driver::testing;

namespace {

const std::string scenes = VALVEFLOW_SOURCE_DIR "/drivers/scenes/";

std::string cmd(const std::string& scene, const std::string& sets, const fs::path& out) {
  return valveflow_exe + " run " + scenes + scene + ".toml " + sets +
         " --set output.progress_interval=0 --out " + out.string();
}

std::string digest_of(const fs::path& out) {
  return json_string(slurp(out / "summary.json"), "state_digest");
}

// 2N steps straight, and N steps then a restart from the step-N checkpoint to 2N: the same state.
void expect_restart_bit_for_bit(const std::string& scene, const std::string& sets, int n) {
  TempDir dir;
  const auto a = dir / "a", b = dir / "b";
  const std::string steps = " --set time.max_steps=" + std::to_string(2 * n);
  ASSERT_EQ(run_quiet(cmd(scene, sets + steps + " --set output.checkpoint_interval=" + std::to_string(n), a)),
            0);
  const fs::path chk = a / "checkpoints" /
                       ("chk_" + std::string(8 - std::to_string(n).size(), '0') + std::to_string(n) + ".h5");
  ASSERT_TRUE(fs::exists(chk)) << chk;
  ASSERT_EQ(run_quiet(cmd(scene, sets + steps, b) + " --restart " + chk.string()), 0);
  const std::string full = digest_of(a);
  ASSERT_EQ(full.size(), 16u);
  EXPECT_EQ(digest_of(b), full) << scene << " " << sets;
  EXPECT_EQ(json_number(slurp(b / "summary.json"), "steps"), 2 * n);
  EXPECT_EQ(json_number(slurp(b / "summary.json"), "t_end"), json_number(slurp(a / "summary.json"), "t_end"));
}

}  // namespace

TEST(FluidRestart, TaylorGreenXsppm7OnOneLevelIsBitForBit) {
  expect_restart_bit_for_bit("taylor_green_2d", "--set grid.n=32 --set fluid.advection=xsppm7", 5);
}

TEST(FluidRestart, TaylorGreenOnARegriddedHierarchyIsBitForBit) {
  // Regrids at steps 3, 6 and 9: after the checkpoint at step 5, and one at the restart step itself.
  expect_restart_bit_for_bit("taylor_green_2d_amr",
                             "--set grid.n=16 --set amr.refine_boxes=[] --set amr.tag_vorticity=5 "
                             "--set amr.regrid_interval=3",
                             5);
}

TEST(FluidRestart, LidCavityCenteredWithAdamsBashforthHistoryIsBitForBit) {
  expect_restart_bit_for_bit("lid_cavity_2d", "--set grid.n=16 --set fluid.advection=centered", 5);
}

TEST(FluidRestart, PoiseuilleChannelWithTractionSidesIsBitForBit) {
  expect_restart_bit_for_bit("poiseuille_channel_2d", "--set grid.n=16", 5);
}

TEST(FluidRestart, BoundaryScenesOnTwoLevelsAreBitForBit) {
  // Walls and prescribed velocity with the fine level on two of them (the lagged φ of the tangential
  // correction on every level), and traction sides on a hierarchy.
  expect_restart_bit_for_bit("taylor_green_dirichlet_2d",
                             "--set grid.n=16 --set amr.levels=2 --set amr.refine_boxes=[1,0,0,0.5,0.5]", 4);
  expect_restart_bit_for_bit("poiseuille_channel_2d",
                             "--set grid.n=16 --set amr.levels=2 --set amr.refine_boxes=[1,0,0,2,0.25]", 4);
}

TEST(FluidRestart, EthierSteinman3dIsBitForBit) {
  expect_restart_bit_for_bit("ethier_steinman_3d", "--set grid.n=8 --set time.dt=0.002", 4);
}

TEST(FluidRestart, RegriddingAtTheRestartStepMatchesToo) {
  // The checkpoint at step 6 is followed at once by the regrid of step 6.
  expect_restart_bit_for_bit("taylor_green_2d_amr",
                             "--set grid.n=16 --set amr.refine_boxes=[] --set amr.tag_vorticity=5 "
                             "--set amr.regrid_interval=3",
                             6);
}

TEST(FluidRestart, CheckpointOfAnotherSceneKindDimensionOrGridIsAnInputErrorNamingTheFile) {
  TempDir dir;
  const auto a = dir / "a";
  ASSERT_EQ(run_quiet(cmd("taylor_green_2d", "--set grid.n=16 --set time.max_steps=2", a)), 0);
  const std::string chk = (a / "checkpoints" / "chk_00000002.h5").string();
  ASSERT_TRUE(fs::exists(chk));
  std::string err;
  // Another scene on the same grid: walled where the checkpoint's box is periodic.
  EXPECT_EQ(
      run_err(cmd("lid_cavity_2d", "--set grid.n=16", dir / "b") + " --restart " + chk, dir / "e1", err), 2);
  EXPECT_NE(err.find(chk), std::string::npos) << err;
  EXPECT_NE(err.find("(periodic [true, true])"), std::string::npos) << err;
  // Another scene kind.
  EXPECT_EQ(
      run_err(cmd("demo_blob_2d", "--set grid.n=16", dir / "b2") + " --restart " + chk, dir / "e1b", err), 2);
  EXPECT_NE(err.find("scene kind 'fluid'"), std::string::npos) << err;
  // Another dimension.
  EXPECT_EQ(
      run_err(cmd("taylor_green_3d", "--set grid.n=8", dir / "c") + " --restart " + chk, dir / "e2", err), 2);
  EXPECT_NE(err.find(chk), std::string::npos) << err;
  EXPECT_NE(err.find("2-dimensional"), std::string::npos) << err;
  // Another grid.
  EXPECT_EQ(
      run_err(cmd("taylor_green_2d", "--set grid.n=32", dir / "d") + " --restart " + chk, dir / "e3", err),
      2);
  EXPECT_NE(err.find(chk), std::string::npos) << err;
  EXPECT_NE(err.find("level-0 grid"), std::string::npos) << err;
  // The same kind on a fixed two-level hierarchy: a one-level state does not have its levels.
  EXPECT_EQ(run_err(cmd("taylor_green_2d_amr", "--set grid.n=16", dir / "f") + " --restart " + chk,
                    dir / "e4", err),
            2);
  EXPECT_NE(err.find(chk), std::string::npos) << err;
  EXPECT_NE(err.find("amr.refine_boxes"), std::string::npos) << err;
  // A two-level checkpoint with other refine boxes, or with fewer levels asked for.
  const auto g = dir / "g";
  ASSERT_EQ(run_quiet(cmd("taylor_green_2d_amr", "--set grid.n=16 --set time.max_steps=2", g)), 0);
  const std::string chk2 = (g / "checkpoints" / "chk_00000002.h5").string();
  EXPECT_EQ(run_err(cmd("taylor_green_2d_amr",
                        "--set grid.n=16 --set \"amr.refine_boxes=[1, 0.0, 0.0, 0.5, 0.5]\"", dir / "h") +
                        " --restart " + chk2,
                    dir / "e5", err),
            2);
  EXPECT_NE(err.find("other boxes on level 1"), std::string::npos) << err;
  EXPECT_EQ(run_err(cmd("taylor_green_2d_amr", "--set grid.n=16 --set amr.levels=1 --set amr.refine_boxes=[]",
                        dir / "i") +
                        " --restart " + chk2,
                    dir / "e6", err),
            2);
  EXPECT_NE(err.find("2 levels, the scene allows 1"), std::string::npos) << err;
}

TEST(FluidRestart, DivergedRunNamesTheStepAndKeepsItsLastFiniteCheckpoint) {
  // Δt = 10 on a 16² cavity with the CFL check lifted and the explicit predictor (νΔt/h² ≈ 26, which
  // the implicit predictor would survive): Courant number 160; the velocity overflows in
  // the third step (measured), after checkpoints at steps 1 and 2.
  TempDir dir;
  const auto a = dir / "a";
  std::string err;
  const int rc = run_err(cmd("lid_cavity_2d",
                             "--set grid.n=16 --set time.dt=10 --set fluid.max_cfl=1e300 --set "
                             "fluid.implicit_predictor_above=1e300 "
                             "--set output.checkpoint_interval=1 --set time.max_steps=50",
                             a),
                         dir / "err", err);
  EXPECT_EQ(rc, 1);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(err, m, std::regex("diverged at step ([0-9]+), t = ([0-9.e+]+)"))) << err;
  const int bad = std::stoi(m[1]);
  EXPECT_EQ(std::stod(m[2]), 10.0 * bad);
  EXPECT_GE(bad, 2);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(a / "checkpoints"))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  ASSERT_EQ(names.size(), static_cast<std::size_t>(bad - 1));  // no checkpoint of the failed step, no .tmp
  const std::string last = (a / "checkpoints" / names.back()).string();
  EXPECT_NE(err.find(last + ", is kept"), std::string::npos) << err;
  // The kept checkpoint holds a finite velocity.
  using namespace valveflow::amr;
  const CheckpointReader<2> in(last, valveflow::Comm::self());
  EXPECT_EQ(in.meta().step, bad - 1);
  const Level<2> level{in.geometry(), Layout<2>(in.level_boxes(0)), Owners(in.level_boxes(0).size(), 0), 1,
                       valveflow::Comm::self()};
  LevelData<2> u(level.layout, level.owners, 2, 0, level.comm);
  in.read_field("u", 0, u);
  double umax = 0;
  bool finite = true;
  for (int li = 0; li < u.num_local(); ++li)
    for_each_cell(u.patch(li).box(), [&](const IntVect<2>& i) {
      for (int c = 0; c < 2; ++c) {
        finite = finite && std::isfinite(u.patch(li)(i, c));
        umax = std::max(umax, std::abs(u.patch(li)(i, c)));
      }
    });
  EXPECT_TRUE(finite);
  EXPECT_GT(umax, 0.0);
}

// Far too long to finish: `signal` half a second into stepping (to the run, through `launch`): exit 3,
// "interrupted", one checkpoint, from which the run continues 2 steps.
void expect_interrupt_continues(const std::string& launch, const std::string& signal) {
  TempDir dir;
  const auto a = dir / "a", b = dir / "b";
  const std::string sets = "--set grid.n=64 --set time.end=1e6 --set flow.steady_tol=1e-300";
  const int rc =
      interrupt_run(launch + cmd("poiseuille_channel_2d", sets, a), a / "timeseries.csv", 0.5, signal);
  ASSERT_EQ(WEXITSTATUS(rc), 3);
  EXPECT_EQ(json_string(slurp(a / "summary.json"), "status"), "interrupted");
  const double steps = json_number(slurp(a / "summary.json"), "steps");
  std::vector<fs::path> chk;
  for (const auto& e : fs::directory_iterator(a / "checkpoints")) chk.push_back(e.path());
  ASSERT_EQ(chk.size(), 1u);
  ASSERT_EQ(run_quiet(launch +
                      cmd("poiseuille_channel_2d",
                          sets + " --set time.max_steps=" + std::to_string(static_cast<long>(steps) + 2), b) +
                      " --restart " + chk[0].string()),
            0);
  EXPECT_EQ(json_string(slurp(b / "summary.json"), "status"), "finished");
  EXPECT_EQ(json_number(slurp(b / "summary.json"), "steps"), steps + 2);
}

TEST(FluidRestart, InterruptWritesACheckpointThatContinuesTheRun) { expect_interrupt_continues("", "INT"); }

TEST(FluidRestart, SigusrToMpiexecStopsEveryRankWithExitCodeThree) {
  // Open MPI's mpiexec forwards SIGUSR1 to the ranks (Ctrl-C and SIGTERM it answers by terminating
  // them and exiting 1): every rank finishes its step, the checkpoint and summary are written, and
  // mpiexec exits with the ranks' 3. The checkpoint continues the run on 2 ranks.
  expect_interrupt_continues(clean_mpiexec, "USR1");
}

TEST(FluidRestart, RefineRegionsThatTheNestingReshapesRestartBitForBit) {
  // A level-2 region against a periodic side (the coarser level's buffer wraps to the other side) and
  // a level-2 region across the edge of the level-1 region (a block on the seam of two pieces of the
  // nesting domain): the levels built were not the boxes asked for, and every restart was refused.
  expect_restart_bit_for_bit(
      "taylor_green_2d",
      "--set grid.n=32 --set amr.levels=3 --set \"amr.refine_boxes=[2, 0, 0.25, 0.25, 0.75]\"", 2);
  expect_restart_bit_for_bit("lid_cavity_2d",
                             "--set grid.n=32 --set amr.levels=3 --set "
                             "\"amr.refine_boxes=[1, 0, 0, 0.5, 1, 2, 0.375, 0.375, 0.625, 0.625]\"",
                             2);
}
