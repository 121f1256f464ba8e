// Boundary models named in scene files (boundary.FACE.model): the resistance outlet of
// fluid_resistance_outlet_2d has the pressure R·Q at its steady state, Q the exact channel-and-outlet
// value, and its model's state restarts bit for bit; every misuse of the keys is an input error that
// names the key, before anything is written.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "RunOutputs.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;
}  // namespace

TEST(BoundaryModelKeys, AResistanceOutletHasPressureRTimesItsOutflowAndRestartsBitForBit) {
  TempDir dir;
  const std::string sets = "--set grid.n=16 --set time.dt=0.02 --set output.checkpoint_interval=50";
  const std::string a = run_scene_summary("fluid_resistance_outlet_2d", sets, dir / "a");
  const double p = json_number(a, "x_hi_model_value"), Q = json_number(a, "x_hi_model_outflow");
  const double Q_exact = 1.0 / 24;
  std::printf("outlet p %.8e, R Q %.8e, Q %.8e (exact %.8e, rel err %.2e)\n", p, 12 * Q, Q, Q_exact,
              std::abs(Q - Q_exact) / Q_exact);
  EXPECT_NEAR(p, 12 * Q, 1e-6 * p);  // lagged by one step: equal at the steady state
  EXPECT_NEAR(Q, Q_exact, 2e-2 * Q_exact);
  EXPECT_NEAR(json_number(a, "flux_x_hi"), Q, 1e-12);
  EXPECT_NEAR(json_number(a, "flux_x_lo"), Q, 1e-5 * Q);  // 1.3e-6: the steady residual
  // From the checkpoint of step 50 to the end: the same state, the model's included.
  const std::string b = run_scene_summary(
      "fluid_resistance_outlet_2d",
      sets + " --restart " + (dir / "a" / "checkpoints" / "chk_00000050.h5").string(), dir / "b");
  EXPECT_EQ(json_string(a, "state_digest"), json_string(b, "state_digest"));
  EXPECT_EQ(json_number(a, "x_hi_model_value"), json_number(b, "x_hi_model_value"));
}

TEST(BoundaryModelKeys, MisusedModelKeysAreInputErrorsNamingTheKeyAndNothingIsWritten) {
  TempDir dir;
  struct Case {
    std::string set, expect;
  };
  for (const Case& k :
       {Case{"boundary.x_hi.model=resistence", "did you mean 'resistance'"},
        Case{"boundary.x_hi.model_parameters=[1,2]", "takes 1 parameter"},
        Case{"boundary.x_hi.model_parameters=[-1]", "must not be negative"},
        Case{"boundary.x_hi.pressure=3", "drop 'boundary.x_hi.pressure'"},
        Case{"boundary.x_lo.model_parameters=[1]", "names no model"},
        Case{"boundary.x_hi.kind=velocity --set boundary.x_hi.speed=1", "not \"velocity\""}}) {
    expect_refused("fluid_resistance_outlet_2d", "--set " + k.set, {k.expect}, dir.path());
  }
}
