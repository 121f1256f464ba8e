// On 2 ranks: a fluid run restarted from its own checkpoint ends bit for bit where the uninterrupted
// run does, and a checkpoint written on 1 rank continues on 2 to the solvers' tolerance of the 1-rank
// run (the reductions of the solves are grouped by rank, so not bit for bit).
#include <gtest/gtest.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "RunOutputs.h"
#include "amr/Comm.h"
#include "drivers/Run.h"
#include "drivers/Scene.h"
#include "fluid/Hypre.h"

namespace fs = std::filesystem;
using valveflow::Comm;
using namespace valveflow::driver;
using namespace valveflow::driver::testing;

namespace {

const std::string scenes = VALVEFLOW_SOURCE_DIR "/drivers/scenes/";

// One directory for both ranks, made by rank 0 and removed by it at the end.
class SharedDir {
 public:
  SharedDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            (std::string("valveflow_np2_") + info->test_suite_name() + "_" + info->name());
    if (Comm().rank() == 0) {
      fs::remove_all(path_);
      fs::create_directories(path_);
    }
    Comm().barrier();
  }
  ~SharedDir() {
    Comm().barrier();
    if (Comm().rank() == 0) fs::remove_all(path_);
  }
  fs::path operator/(const std::string& name) const { return path_ / name; }

 private:
  fs::path path_;
};

void run(const std::string& scene, std::vector<std::string> sets, const fs::path& out,
         const fs::path& restart, Comm comm) {
  sets.push_back("output.progress_interval=0");
  RunOptions o;
  o.out_dir = out;
  if (!restart.empty()) o.restart = restart;
  // A failure on one rank must not leave the other waiting in a collective call of the next run.
  bool ok = false;
  try {
    const valveflow::fluid::HypreSession hypre;
    ok = execute_run(Scene::load(scenes + scene + ".toml", sets), o, comm);
  } catch (const std::exception& e) {
    ADD_FAILURE() << scene << ": " << e.what();
  }
  EXPECT_TRUE(ok) << scene;
  comm.barrier();
}

std::string summary(const fs::path& out) {
  Comm().barrier();
  return slurp(out / "summary.json");
}
std::string digest(const fs::path& out) {
  std::smatch m;
  const std::string s = summary(out);
  return std::regex_search(s, m, std::regex("\"state_digest\": \"([0-9a-f]{16})\"")) ? std::string(m[1]) : "";
}

std::vector<std::string> with(std::vector<std::string> sets, const std::string& more) {
  sets.push_back(more);
  return sets;
}

void expect_two_rank_restart_bit_for_bit(const std::string& scene, const std::vector<std::string>& sets) {
  SharedDir dir;
  const auto a = dir / "a", b = dir / "b";
  const auto full = with(sets, "time.max_steps=8");
  run(scene, with(full, "output.checkpoint_interval=4"), a, {}, Comm());
  run(scene, full, b, a / "checkpoints" / "chk_00000004.h5", Comm());
  const std::string d = digest(a);
  ASSERT_EQ(d.size(), 16u);
  EXPECT_EQ(digest(b), d) << scene;
}

// The 1-rank run of 8 steps with a checkpoint at 4 on rank 0 alone, then 4 more steps on 2 ranks from
// that checkpoint: instrument `key` within rel_tol of the 1-rank value.
void expect_one_rank_checkpoint_continues(const std::string& scene, const std::vector<std::string>& sets,
                                          const std::string& key, double rel_tol) {
  SharedDir dir;
  const auto a = dir / "a", b = dir / "b";
  const auto full = with(sets, "time.max_steps=8");
  MPI_Comm one;
  MPI_Comm_split(MPI_COMM_WORLD, Comm().rank() == 0 ? 0 : MPI_UNDEFINED, 0, &one);
  if (Comm().rank() == 0) {
    run(scene, with(full, "output.checkpoint_interval=4"), a, {}, Comm(one));
    MPI_Comm_free(&one);
  }
  Comm().barrier();
  run(scene, full, b, a / "checkpoints" / "chk_00000004.h5", Comm());
  const double ref = json_number(summary(a), key), two = json_number(summary(b), key);
  ASSERT_TRUE(std::isfinite(ref) && ref != 0) << key;
  if (Comm().rank() == 0)
    std::printf("%s: %s 1 rank %.17g, 2 ranks %.17g, relative difference %.2e\n", scene.c_str(), key.c_str(),
                ref, two, std::abs(two - ref) / std::abs(ref));
  EXPECT_LT(std::abs(two - ref) / std::abs(ref), rel_tol) << key << ": 1 rank " << ref << ", 2 ranks " << two;
  EXPECT_EQ(json_number(summary(b), "steps"), 8);
}

// Four boxes, so both ranks own some.
const std::vector<std::string> tg = {"grid.n=32", "amr.max_box_size=16", "fluid.advection=xsppm7"};
const std::vector<std::string> cavity = {"grid.n=16", "amr.max_box_size=8", "fluid.advection=centered"};
const std::vector<std::string> channel = {"grid.n=16", "amr.max_box_size=8"};

}  // namespace

TEST(FluidRestart, TwoRankRestartOfTaylorGreenIsBitForBit) {
  expect_two_rank_restart_bit_for_bit("taylor_green_2d", tg);
}

TEST(FluidRestart, TwoRankRestartOfTheCenteredCavityIsBitForBit) {
  expect_two_rank_restart_bit_for_bit("lid_cavity_2d", cavity);
}

TEST(FluidRestart, TwoRankRestartOfARegriddedHierarchyIsBitForBit) {
  expect_two_rank_restart_bit_for_bit(
      "taylor_green_2d_amr",
      {"grid.n=16", "amr.refine_boxes=[]", "amr.tag_vorticity=5", "amr.regrid_interval=3"});
}

TEST(FluidRestart, OneRankCheckpointContinuesOnTwoRanksWithinSolverTolerance) {
  // Measured relative differences: kinetic energy 0 and flux 0 (to 16 digits), max|Δu|/Δt 4.2e-16.
  expect_one_rank_checkpoint_continues("taylor_green_2d", tg, "kinetic_energy", 1e-12);
  expect_one_rank_checkpoint_continues("poiseuille_channel_2d", channel, "flux_x_lo", 1e-12);
  expect_one_rank_checkpoint_continues("lid_cavity_2d", cavity, "max_du_dt", 1e-12);
}

TEST(FluidRestart, OneRankHierarchyCheckpointContinuesOnTwoRanksWithinSolverTolerance) {
  // Fixed boxes at two walls (2D), a level regridded from vorticity tags after the checkpoint (the
  // cavity makes its fine level at the regrid of step 6), and the 3D hierarchy on three faces.
  expect_one_rank_checkpoint_continues(
      "taylor_green_dirichlet_2d",
      {"grid.n=16", "amr.max_box_size=8", "amr.levels=2", "amr.refine_boxes=[1, 0, 0, 0.5, 0.5]"},
      "max_du_dt", 1e-8);
  expect_one_rank_checkpoint_continues(
      "lid_cavity_2d",
      {"grid.n=16", "amr.max_box_size=8", "amr.levels=2", "amr.tag_vorticity=5", "amr.regrid_interval=3"},
      "max_du_dt", 1e-8);
  expect_one_rank_checkpoint_continues(
      "ethier_steinman_3d",
      {"grid.n=8", "time.end=0.2", "amr.blocking_factor=4", "amr.max_box_size=4", "amr.levels=2",
       "amr.refine_boxes=[1, -1, -1, -1, 0, 0, 0]"},
      "max_du_dt", 1e-8);
}

TEST(FluidRestart, OneRankCheckpointOfAMovingStructureRegridsOnTwoRanksWhereTheOneRankRunDoes) {
  // A membrane carried across two levels that follow it: the regrid after the restart on 2 ranks
  // balances the checkpoint's cells anew (only their owners change); the structure must take it as
  // the 1-rank run takes its regrid there (which keeps the levels), or its next regrid comes at
  // another step (before the fix: 2560 cells instead of 2304 from step 22 to 33).
  SharedDir dir;
  const auto a = dir / "a", b = dir / "b";
  const std::vector<std::string> sets = {"amr.levels=2",          "grid.n=32",
                                         "flow.u=[\"1\", \"1\"]", "structure.semi_axes=[0.15, 0.1]",
                                         "time.max_steps=40",     "output.checkpoint_interval=20"};
  MPI_Comm one;
  MPI_Comm_split(MPI_COMM_WORLD, Comm().rank() == 0 ? 0 : MPI_UNDEFINED, 0, &one);
  if (Comm().rank() == 0) {
    run("membrane_ellipse_2d", sets, a, {}, Comm(one));
    MPI_Comm_free(&one);
  }
  Comm().barrier();
  run("membrane_ellipse_2d", sets, b, a / "checkpoints" / "chk_00000020.h5", Comm());
  if (Comm().rank() != 0) return;
  const Table ta = read_csv(a / "timeseries.csv"), tb = read_csv(b / "timeseries.csv");
  const auto sa = ta.column("step"), ca = ta.column("cells"), sb = tb.column("step"), cb = tb.column("cells");
  ASSERT_EQ(sb.size(), 20u);
  int regrids = 0;
  for (std::size_t i = 0; i < sb.size(); ++i) {
    const auto at = static_cast<std::size_t>(std::find(sa.begin(), sa.end(), sb[i]) - sa.begin());
    ASSERT_LT(at, sa.size()) << "step " << sb[i];
    EXPECT_EQ(cb[i], ca[at]) << "cells after step " << sb[i];
    if (at > 0 && ca[at] != ca[at - 1]) ++regrids;
  }
  EXPECT_GE(regrids,
            1);  // the membrane moves across the grid: the history has a regrid that changes the cells
  const double ka = ta.column("kinetic_energy").back(), kb = tb.column("kinetic_energy").back();
  // To the solvers' tolerance (2.5e-9 measured; 2.6e-6 before the fix).
  EXPECT_LT(std::abs(kb - ka), 1e-8 * ka) << "kinetic energy 1 rank " << ka << ", 2 ranks " << kb;
}
