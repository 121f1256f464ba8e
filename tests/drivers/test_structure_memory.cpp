// The memory check of a fluid scene counts the finer levels that an immersed structure's tags make
// (validate_structure's estimate, drivers/StructureModule.h), not only level 0 and the fixed refine
// regions: the estimate against the cells the levels hold after the structures made them.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "RunOutputs.h"
#include "TempDir.h"
#include "drivers/Scene.h"
#include "drivers/StructureModule.h"

namespace {
using namespace valveflow::driver;
using namespace valveflow::driver::testing;
const std::string scenes = VALVEFLOW_SOURCE_DIR "/drivers/scenes/";

struct Case {
  std::string scene;
  std::vector<std::string> sets;
};

std::string as_sets(const std::vector<std::string>& sets) {
  std::string s;
  for (const auto& x : sets) s += " --set '" + x + "'";
  return s;
}
}  // namespace

TEST(StructureMemory, TheEstimateOfTheLevelsTheStructuresMakeIsNearTheirCells) {
  const std::vector<Case> cases = {
      {"membrane_ellipse_2d", {"amr.levels=2", "grid.n=32"}},
      {"membrane_ellipse_2d", {"amr.levels=3", "grid.n=32"}},
      {"aortic_valve_2d", {"amr.levels=2", "grid.n=32"}},
      {"mitral_valve_2d", {"amr.levels=3", "grid.n=48"}},
      {"aortic_valve_3d", {"grid.n=8"}},
  };
  TempDir dir;
  int i = 0;
  for (const Case& c : cases) {
    const Scene s = Scene::load(scenes + c.scene + ".toml", c.sets);
    const double estimate = validate_structure(s);
    double level0 = 1;
    for (int n : s.base_cells()) level0 *= n;
    const std::string sum =
        run_scene_summary(c.scene, as_sets(c.sets) + " --set time.max_steps=1", dir / std::to_string(i++));
    const double fine = json_number(sum, "cells") - level0;
    std::printf("%s%s: structures' levels estimated %.0f cells, made %.0f (ratio %.2f)\n", c.scene.c_str(),
                as_sets(c.sets).c_str(), estimate, fine, estimate / fine);
    ASSERT_GT(fine, 0) << c.scene;
    EXPECT_GT(estimate / fine, 0.8) << c.scene << as_sets(c.sets);
    EXPECT_LT(estimate / fine, 1.25) << c.scene << as_sets(c.sets);
  }
  // One level: nothing beyond level 0.
  EXPECT_EQ(validate_structure(Scene::load(scenes + "membrane_ellipse_2d.toml")), 0.0);
}
