// time.start: a fluid scene may start before t = 0 (a settling or pressurization phase). The run from
// time.start = −0.1 of a scene whose formulas see t + 0.1 is the run from 0 of the scene that sees t,
// to round-off; it restarts bit for bit; time.end must come after it; other scene kinds refuse it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "RunOutputs.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;
namespace fs = std::filesystem;

// The exact 2D Taylor–Green vortex with its velocity on the walls, shifted in time by the constant s.
const std::string kVortex = unit_square_2d(false) + R"toml([grid]
n = 32
[constants]
k = 3.141592653589793
[time]
end = 0.125
cfl = 0.5
[fluid]
rho = 1.0
mu = 0.05
[flow]
u = ["-cos(k*x)*sin(k*y)*exp(-2*k^2*nu*(t + s))", "sin(k*x)*cos(k*y)*exp(-2*k^2*nu*(t + s))"]
exact_u = ["-cos(k*x)*sin(k*y)*exp(-2*k^2*nu*(t + s))", "sin(k*x)*cos(k*y)*exp(-2*k^2*nu*(t + s))"]
exact_p = "-0.25*rho*(cos(2*k*x) + cos(2*k*y))*exp(-4*k^2*nu*(t + s))"
exact_boundary = true
speed = 1.0
)toml";

std::string run(const fs::path& scene, const fs::path& out, const std::string& sets) {
  return valveflow_exe + " run " + scene.string() + " --set output.progress_interval=0 " + sets + " --out " +
         out.string();
}
}  // namespace

TEST(TimeStart, ARunFromMinusATenthIsTheShiftedRunFromZero) {
  TempDir dir;
  const fs::path scene = dir.write("vortex.toml", kVortex);
  ASSERT_EQ(run_quiet(run(scene, dir / "zero", "--set constants.s=0")), 0);
  ASSERT_EQ(run_quiet(run(scene, dir / "early",
                          "--set constants.s=0.1 --set time.start=-0.1 --set time.end=0.025 "
                          "--set output.checkpoint_interval=4")),
            0);
  const std::string zero = slurp(dir / "zero" / "summary.json"),
                    early = slurp(dir / "early" / "summary.json");
  EXPECT_EQ(json_number(early, "steps"), json_number(zero, "steps"));
  EXPECT_NEAR(json_number(early, "t_end"), 0.025, 1e-14);
  for (const char* k : {"L1", "L2", "kinetic_energy"}) {  // the first L1, L2: those of u
    ASSERT_FALSE(std::isnan(json_number(zero, k))) << k;
    EXPECT_NEAR(json_number(early, k), json_number(zero, k), 1e-9 * std::abs(json_number(zero, k))) << k;
  }
  // The time series counts from time.start.
  const Table t = read_csv(dir / "early" / "timeseries.csv");
  const auto T = t.column("t");
  ASSERT_EQ(T.size(), 8u);  // Δt = 0.5 h
  EXPECT_NEAR(T.front(), -0.1 + 0.125 / 8, 1e-14);
  EXPECT_NEAR(T.back(), 0.025, 1e-14);
  // A restart from a checkpoint before t = 0 continues to the same state.
  ASSERT_EQ(run_quiet(run(scene, dir / "again",
                          "--set constants.s=0.1 --set time.start=-0.1 --set time.end=0.025 --restart " +
                              (dir / "early" / "checkpoints" / "chk_00000004.h5").string())),
            0);
  EXPECT_EQ(json_string(slurp(dir / "again" / "summary.json"), "state_digest"),
            json_string(early, "state_digest"));
}

TEST(TimeStart, AnEndNotAfterTheStartAndOtherSceneKindsAreRefused) {
  TempDir dir;
  const fs::path scene = dir.write("vortex.toml", kVortex);
  std::string err;
  EXPECT_EQ(run_err(run(scene, dir / "a", "--set constants.s=0 --set time.start=0.2"), dir / "err", err), 2);
  EXPECT_NE(err.find("time.end = 0.125 is not after time.start = 0.2"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "a" / "summary.json"));
  expect_refused("demo_blob_2d", "--set time.start=-1",
                 {"key 'time.start' applies only to scene = \"fluid\""}, dir.path());
}
