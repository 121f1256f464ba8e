// Backflow stabilization of traction faces (boundary.F.backflow, docs/numerics.md §9.3). A plug flow
// u = (U, 0) between free-slip faces is an exact steady solution whatever the pressure level. Entering
// through a stabilized traction face at x = 0 whose datum is P0, its pressure is the static pressure
// of fluid coming in at total pressure P0: p = P0 − ρU²/2 everywhere (Bernoulli); unstabilized, p = P0.
// Leaving through such a face, the stabilization does nothing: the same bits as without it.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "RunOutputs.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;
namespace fs = std::filesystem;

// s with its first `from` replaced by `to`.
std::string with(std::string s, const std::string& from, const std::string& to) {
  return s.replace(s.find(from), from.size(), to);
}

// U = 2, ρ = 1.5, P0 = 10: the static pressure of the inflow is 10 − 3 = 7.
std::string plug(bool inflow_through_traction, const std::string& backflow, double exact_p,
                 const std::string& extra = "") {
  std::string s = R"toml(scene = "fluid"
dim = 2
[domain]
lo = [0.0, 0.0]
hi = [1.0, 0.5]
periodic = [false, false]
[grid]
n = 16
[time]
end = 0.05
cfl = 0.5
[fluid]
rho = 1.5
mu = 0.01
[flow]
u = ["2", "0"]
exact_u = ["2", "0"]
speed = 2.0
diagnostics = ["errors"]
exact_p = "EXACT_P"
p = "EXACT_P"
pressure_planes = [0, 0.5, 0.0, 0.5]
[boundary.y_lo]
kind = "slip"
[boundary.y_hi]
kind = "slip"
)toml";
  s = with(with(s, "EXACT_P", std::to_string(exact_p)), "EXACT_P", std::to_string(exact_p));
  if (inflow_through_traction)
    s += "[boundary.x_lo]\nkind = \"pressure\"\npressure = 10.0\nbackflow = \"" + backflow +
         "\"\n[boundary.x_hi]\nkind = \"velocity\"\nspeed = -2.0\n";
  else
    s += "[boundary.x_lo]\nkind = \"velocity\"\nspeed = 2.0\n[boundary.x_hi]\nkind = \"pressure\"\n"
         "pressure = 10.0\nbackflow = \"" +
         backflow + "\"\n";
  return s + extra;
}

struct PlugRun {
  std::string summary;
  double pressure = 0;  // the mean pressure across x = 0.5 at the end
};

PlugRun run(TempDir& dir, const std::string& name, const std::string& scene) {
  const fs::path file = dir.write(name + ".toml", scene), out = dir / name;
  EXPECT_EQ(run_quiet(valveflow_exe + " run " + file.string() + " --set output.progress_interval=0 --out " +
                      out.string()),
            0)
      << name;
  return {slurp(out / "summary.json"), read_csv(out / "timeseries.csv").column("pressure_plane_0").back()};
}

const std::string kTwoLevels = "[amr]\nlevels = 2\nrefine_boxes = [1, 0.0, 0.0, 0.5, 0.25]\n";
}  // namespace

TEST(Backflow, InflowThroughAStabilizedTractionFaceHasTheStaticPressureOfItsTotalPressure) {
  // Started from its own steady pressure, each run must stay there: the plug flow to round-off, the
  // pressure at its level.
  TempDir dir;
  for (const std::string& extra : {std::string(), kTwoLevels}) {
    const std::string tag = extra.empty() ? "one level" : "two levels", sfx = extra.empty() ? "1" : "2";
    const PlugRun stab = run(dir, "stab" + sfx, plug(true, "all", 7.0, extra));
    const PlugRun none = run(dir, "none" + sfx, plug(true, "none", 10.0, extra));
    std::printf("%s: stabilized p %.12f (P0 - rho U^2/2 = 7), u error max %.3e; unstabilized p %.12f\n",
                tag.c_str(), stab.pressure, json_error(stab.summary, "u", "max"), none.pressure);
    EXPECT_NEAR(stab.pressure, 7.0, 1e-8) << tag;
    EXPECT_LT(json_error(stab.summary, "u", "max"), 1e-9) << tag;
    EXPECT_NEAR(none.pressure, 10.0, 1e-8) << tag;
    EXPECT_LT(json_error(none.summary, "u", "max"), 1e-9) << tag;
  }
  // From the other level the stabilized run moves towards its own (it is no fixed point).
  const PlugRun off = run(dir, "off", plug(true, "all", 10.0));
  std::printf("stabilized from p = 10: p %.6f, u error max %.3e\n", off.pressure,
              json_error(off.summary, "u", "max"));
  EXPECT_LT(off.pressure, 9.0);
}

TEST(Backflow, WithoutAnInitialPressureTheFirstStepStartsFromTheTractionFacesData) {
  // Without flow.p the first step's repeats start from the harmonic pressure of the traction faces'
  // data (here 10 everywhere), so the plug entering at p = 10 is steady from step 1. From p = 0 the two
  // repeats left a velocity error of 2.2e-3 (and 1.1e-2 in p).
  TempDir dir;
  for (const std::string& extra : {std::string(), kTwoLevels}) {
    const std::string tag = extra.empty() ? "one level" : "two levels";
    const std::string scene =
        with(plug(true, "none", 10.0, extra), "p = \"" + std::to_string(10.0) + "\"\n", "");
    ASSERT_EQ(scene.find("\np = "), std::string::npos);
    const fs::path file = dir.write("from0.toml", scene),
                   out = dir / ("from0" + std::to_string(extra.size()));
    ASSERT_EQ(run_quiet(valveflow_exe + " run " + file.string() +
                        " --set time.max_steps=1 --set output.progress_interval=0 --out " + out.string()),
              0);
    const std::string summary = slurp(out / "summary.json");
    std::printf("%s, no flow.p, one step: u error max %.3e, p error max %.3e\n", tag.c_str(),
                json_error(summary, "u", "max"), json_error(summary, "p", "max"));
    EXPECT_LT(json_error(summary, "u", "max"), 1e-9) << tag;
    EXPECT_LT(json_error(summary, "p", "max"), 1e-8) << tag;
  }
}

TEST(Backflow, OutflowThroughAStabilizedTractionFaceIsUnchangedBitForBit) {
  TempDir dir;
  for (const std::string& extra : {std::string(), kTwoLevels}) {
    const std::string sfx = extra.empty() ? "1" : "2";
    const PlugRun stab = run(dir, "stab" + sfx, plug(false, "all", 10.0, extra));
    const PlugRun none = run(dir, "none" + sfx, plug(false, "none", 10.0, extra));
    EXPECT_EQ(json_string(stab.summary, "state_digest"), json_string(none.summary, "state_digest"));
    EXPECT_NEAR(stab.pressure, 10.0, 1e-8);
  }
}

TEST(Backflow, AKeyThatCannotApplyIsAnInputErrorNamingIt) {
  TempDir dir;
  struct Case {
    std::string scene, needle;
  };
  const Case cases[] = {
      // outside = "pressure" is missing.
      {plug(true, "outside", 7.0), "needs boundary.x_lo.outside = \"pressure\""},
      // a slip face has no pressure.
      {with(plug(true, "none", 7.0), "[boundary.y_lo]\nkind = \"slip\"\n",
            "[boundary.y_lo]\nkind = \"slip\"\nbackflow = \"all\"\n"),
       "boundary.y_lo.backflow"},
      // a velocity region with a wall around it has no pressure part.
      {with(plug(true, "none", 7.0), "speed = -2.0\n", "speed = -2.0\nbackflow = \"all\"\n"),
       "this face has none"},
  };
  for (const Case& c : cases) {
    const fs::path file = dir.write("bad.toml", c.scene);
    std::string err;
    EXPECT_EQ(run_err(valveflow_exe + " check " + file.string(), dir / "err", err), 2) << c.needle;
    EXPECT_NE(err.find(c.needle), std::string::npos) << err;
    EXPECT_NE(err.find("bad.toml"), std::string::npos) << err;
  }
}

TEST(Backflow, ARunWithItRestartsBitForBit) {
  // Started off its level (p = 10 with the stabilized datum 7), the flow changes every step.
  TempDir dir;
  const fs::path file = dir.write("s.toml", plug(true, "all", 10.0, kTwoLevels));
  const std::string base = valveflow_exe + " run " + file.string() +
                           " --set output.progress_interval=0 --set output.checkpoint_interval=3 --out ";
  ASSERT_EQ(run_quiet(base + (dir / "a").string()), 0);
  ASSERT_EQ(run_quiet(base + (dir / "b").string() + " --restart " +
                      (dir / "a" / "checkpoints" / "chk_00000003.h5").string()),
            0);
  const std::string a = slurp(dir / "a" / "summary.json"), b = slurp(dir / "b" / "summary.json");
  EXPECT_EQ(json_string(b, "state_digest"), json_string(a, "state_digest"));
  EXPECT_GT(json_error(a, "u", "max"), 1e-6);  // it did change
}
