// One beat of the 2D aortic valve (drivers/scenes/aortic_valve_2d.toml on 64 × 32, half a minute):
// the valve opens, ejects and closes again, and holds the Windkessel's diastolic pressure with a small
// leak; with the paper's zero-pressure faces beside the vessel it runs only with the backflow
// stabilization of those faces (boundary.F.backflow). Labelled `long`, skipped unless VALVEFLOW_LONG_TESTS=1
// (README, "Long tests"); the numbers are those of docs/valves.md.
#include <filesystem>

#include "RunOutputs.h"
#include "TempDir.h"
#include "tests/support/long_tests.h"

namespace {
using namespace valveflow::driver::testing;
constexpr double kMmHg = 1333.224;
}  // namespace

TEST(AorticValve2DLong, OneBeatOpensEjectsClosesAndHoldsTheDiastolicPressure) {
  SKIP_UNLESS_LONG();
  TempDir dir;
  const std::string s = run_scene_summary("aortic_valve_2d", "", dir / "beat");
  // Measured: forward 51.3 cm², back 21.0 cm² (closing and the diastolic leak), peak 355 cm²/s,
  // closed for 0.523 s at a mean 71.1 mmHg with a mean leak of 38.3 cm²/s, the aorta at 66 mmHg at 0.8 s.
  EXPECT_GT(json_number(s, "valve.forward_volume"), 40.0);
  EXPECT_LT(json_number(s, "valve.forward_volume"), 65.0);
  EXPECT_LT(json_number(s, "valve.regurgitant_volume"), 0.5 * json_number(s, "valve.forward_volume"));
  EXPECT_GT(json_number(s, "valve.peak_flow_rate"), 250.0);
  EXPECT_GT(json_number(s, "valve.closed_time"), 0.45);
  EXPECT_GT(json_number(s, "valve.closed_pressure_difference"), 55 * kMmHg);
  EXPECT_LT(json_number(s, "valve.closed_leak_rate"), 50.0);
  EXPECT_LT(json_number(s, "valve.stretch.leaflet.max"), 1.4);
  EXPECT_GT(json_number(s, "x_hi_model_value"), 55 * kMmHg);
  EXPECT_LT(json_number(s, "valve_p_upstream"), 5 * kMmHg);
}

TEST(AorticValve2DLong, WithThePapersOpenSideFacesTheBeatRunsOnlyWithBackflowStabilization) {
  SKIP_UNLESS_LONG();
  // The paper's aortic set-up has zero pressure on the faces beside the vessel (y = ±2 here). Measured
  // on 64 × 32 (docs/valves.md): unstabilized the run diverged at t = 0.599 s, a wall node pushed out
  // of the domain as fluid came in through those faces; stabilized it ran the whole beat (0.8 s), but in
  // 87 552 steps: from t = 0.3 s a checkerboard in a corner of the exterior, where y = 2 meets the
  // wall of x = 8, cut the Courant-limited Δt 17-fold (3.5 minutes, against 25 s with walls).
  TempDir dir;
  const std::string open =
      "--set boundary.y_lo.kind=pressure --set boundary.y_hi.kind=pressure --set boundary.y_lo.backflow=all "
      "--set boundary.y_hi.backflow=all";
  const std::string s = run_scene_summary("aortic_valve_2d", open + " --set time.end=0.7", dir / "open");
  EXPECT_EQ(json_string(s, "status"), "finished");
  EXPECT_GT(json_number(s, "valve.forward_volume"), 40.0);
  EXPECT_GT(json_number(s, "valve.closed_time"), 0.1);
}
