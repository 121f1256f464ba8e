// A level that a fluid scene asks for is made or is an error, never dropped in silence, and
// `valveflow check` says so as `run` does: amr.levels > 1 without refine regions or vorticity tags,
// and more levels than the refine regions name, exit with code 2 naming amr.levels; vorticity tags
// beside a fixed refine box refine as well.
#include <gtest/gtest.h>

#include <string>

#include "RunOutputs.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;
const std::string scenes = VALVEFLOW_SOURCE_DIR "/drivers/scenes/";

void both_refuse(const std::string& scene, const std::string& sets, const std::string& expect) {
  TempDir dir;
  for (const char* verb : {"check", "run"}) {
    std::string err;
    const std::string out = std::string(verb) == "run" ? " --out " + (dir / "out").string() : "";
    EXPECT_EQ(
        run_err(valveflow_exe + " " + verb + " " + scenes + scene + ".toml " + sets + out, dir / "e", err), 2)
        << verb << " " << scene << " " << sets << ": " << err;
    EXPECT_NE(err.find(expect), std::string::npos) << verb << ": " << err;
    EXPECT_NE(err.find("amr.levels"), std::string::npos) << verb << ": " << err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}
}  // namespace

TEST(SceneLevels, MoreLevelsWithoutRefineRegionsOrTagsAreRefusedByCheckAndRun) {
  for (const char* scene : {"taylor_green_2d", "lid_cavity_2d", "advected_vortex_2d", "ethier_steinman_3d",
                            "poiseuille_channel_2d"})
    both_refuse(scene, "--set amr.levels=2", "neither is given");
}

TEST(SceneLevels, MoreLevelsThanTheRefineRegionsNameAreRefused) {
  // taylor_green_2d_amr has a region for level 1 only.
  both_refuse("taylor_green_2d_amr", "--set amr.levels=3", "names regions up to level 1 only");
  both_refuse("taylor_green_2d", "--set amr.levels=4 --set \"amr.refine_boxes=[2, 0.25, 0.25, 0.75, 0.75]\"",
              "up to level 2 only");
}

TEST(SceneLevels, ARegionForTheFinestLevelMakesTheCoarserOnesToo) {
  // A region names the finest level that must cover it: with levels = 3 a box for level 2 alone ran on
  // one level, a level-2 box beside the level-1 one on two, and a larger nesting buffer cut levels
  // away; each now runs on 3 levels.
  for (const char* sets :
       {"--set \"amr.refine_boxes=[2, 0.25, 0.25, 0.75, 0.75]\"",
        "--set \"amr.refine_boxes=[1, 0, 0, 0.25, 0.25, 2, 0.5, 0.5, 0.75, 0.75]\"",
        "--set \"amr.refine_boxes=[2, 0.25, 0.25, 0.75, 0.75]\" --set amr.nesting_buffer=4"}) {
    TempDir dir;
    ASSERT_EQ(run_quiet(valveflow_exe + " run " + scenes +
                        "taylor_green_2d.toml --set grid.n=32 --set time.max_steps=1 --set amr.levels=3 " +
                        sets + " --out " + (dir / "out").string()),
              0)
        << sets;
    EXPECT_EQ(json_number(slurp(dir / "out" / "summary.json"), "levels"), 3) << sets;
  }
}

TEST(SceneLevels, VorticityTagsBesideAFixedBoxRefineToo) {
  // taylor_green_2d_amr refines [¼, ¾]² (32² fine cells on 32² coarse ones: 2048 cells in all). With
  // tags where |ω| > 5 (most of the vortex: max|ω| = 4π) and regrids every 4 steps, level 1 covers the
  // box and the tagged cells, so it has more cells; and a restart continues on those levels.
  TempDir dir;
  const std::string run = valveflow_exe + " run " + scenes + "taylor_green_2d_amr.toml --set grid.n=32 ";
  ASSERT_EQ(run_quiet(run + "--out " + (dir / "box").string()), 0);
  ASSERT_EQ(run_quiet(run +
                      "--set amr.tag_vorticity=5 --set amr.regrid_interval=4 "
                      "--set output.checkpoint_interval=8 --out " +
                      (dir / "tags").string()),
            0);
  const double box = json_number(slurp(dir / "box" / "summary.json"), "cells");
  const std::string tags = slurp(dir / "tags" / "summary.json");
  EXPECT_EQ(box, 2048.0);
  EXPECT_GT(json_number(tags, "cells"), 1.5 * box);
  EXPECT_EQ(json_number(tags, "levels"), 2.0);
  ASSERT_EQ(run_quiet(run + "--set amr.tag_vorticity=5 --set amr.regrid_interval=4 --restart " +
                      (dir / "tags" / "checkpoints" / "chk_00000016.h5").string() + " --out " +
                      (dir / "again").string()),
            0);
  EXPECT_EQ(json_string(slurp(dir / "again" / "summary.json"), "state_digest"),
            json_string(tags, "state_digest"));
}
