// The valve records (drivers/ValveRecords.h) end to end, on a valve-free channel whose flow rate is
// known: Stokes flow driven by a prescribed inflow Q(t) = sin(2πt) through x = 0 and out through zero
// pressure at x = 2. Over one period the plane at x = 1 carries forward and regurgitant volumes of 1/π
// each, a net volume of 0 and a peak flow rate of 1; the summary's closed-valve and peak-pressure
// entries agree with what the time series' columns give; a run restarted mid-period reports the same
// summary bit for bit; bad valve.* keys are refused with exit 2 naming the key; the plot is written.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "drivers/Subprocess.h"

#include "RunOutputs.h"
#include "TempDir.h"

namespace fs = std::filesystem;
using namespace valveflow::driver::testing;

namespace {

const std::string kChannel = R"toml(scene = "fluid"
dim = 2
[domain]
lo = [0.0, 0.0]
hi = [2.0, 1.0]
periodic = [false, false]
[grid]
n = 16
[time]
end = 1.0
dt = 0.01
[fluid]
rho = 1.0
mu = 1.0
advection = "none"
[flow]
speed = 1.5
[boundary.x_lo]
kind = "velocity"
profile = "parabolic"
flow_rate = 1.0
waveform = "sin(2*pi*t)"
[boundary.x_hi]
kind = "pressure"
pressure = 0.0
)toml";

const std::string kValve = R"toml([valve]
flow_plane = [0, 1.0, 0.0, 1.0]
upstream = [0.5, 0.5]
downstream = [1.5, 0.5]
closed_pressure = 0.0
)toml";

std::string run_cmd(const fs::path& scene, const fs::path& out, const std::string& sets = "") {
  return valveflow_exe + " run " + scene.string() + " --set output.progress_interval=0 " + sets + " --out " +
         out.string();
}

bool has_matplotlib() {
  return std::system(
             (valveflow::driver::plot_python() + " -c 'import matplotlib' > /dev/null 2>&1").c_str()) == 0;
}

}  // namespace

TEST(ValveRecords, OnePeriodOfASineFlowRateGivesItsVolumesAndTheSummaryMatchesTheColumns) {
  TempDir dir;
  const fs::path scene = dir.write("channel.toml", kChannel + kValve);
  ASSERT_EQ(run_quiet(run_cmd(scene, dir / "a")), 0);
  const std::string js = slurp(dir / "a" / "summary.json");
  const double third = 1.0 / M_PI;
  // The plane's flux is that of the cell-centred velocity, which the approximate projection keeps
  // divergence-free only to O(h²): measured max |Q − sin 2πt| = 0.0171, 0.0051, 0.0014 at n = 16, 32, 64
  // (order 1.8), Q/sin 2πt ≈ 0.983 at n = 16. The volumes and the peak carry the same 1.7 % (the
  // rectangle rule at the rows adds only 1e-4).
  EXPECT_NEAR(json_number(js, "valve.forward_volume"), third, 2.5e-2 * third);
  EXPECT_NEAR(json_number(js, "valve.regurgitant_volume"), third, 2.5e-2 * third);
  EXPECT_NEAR(json_number(js, "valve.peak_flow_rate"), 1.0, 2.5e-2);

  const Table t = read_csv(dir / "a" / "timeseries.csv");
  const auto T = t.column("t"), Q = t.column("valve_flow_rate"), V = t.column("valve_volume");
  const auto pu = t.column("valve_p_upstream"), pd = t.column("valve_p_downstream");
  ASSERT_EQ(T.size(), 100u);
  ASSERT_EQ(Q.size(), T.size());
  ASSERT_EQ(pu.size(), T.size());
  // Incompressible: the plane carries the inflow of the same step (to the projection's O(h²), above).
  for (std::size_t i = 0; i < T.size(); i += 10) EXPECT_NEAR(Q[i], std::sin(2 * M_PI * T[i]), 2e-2) << T[i];
  EXPECT_NEAR(V.back(), json_number(js, "valve.forward_volume") - json_number(js, "valve.regurgitant_volume"),
              1e-12);
  EXPECT_NEAR(V.back(), 0.0, 1e-3);  // measured −6.2e-4: the two half periods' O(h²) errors nearly cancel
  // The same accumulations from the columns: closed while p_down − p_up > 0 (valve.closed_pressure).
  double closed = 0, dp = 0, leak = 0, peak = -INFINITY, peak_t = 0, last = NAN;
  for (std::size_t i = 0; i < T.size(); ++i) {
    const double dt = std::isnan(last) ? 0.0 : T[i] - last;
    last = T[i];
    if (pd[i] - pu[i] > 0) {
      closed += dt;
      dp += (pd[i] - pu[i]) * dt;
      leak += -Q[i] * dt;
    }
    if (pu[i] > peak) {
      peak = pu[i];
      peak_t = T[i];
    }
  }
  // Stokes flow decelerating from the peak: the pressure rises downstream for half the period.
  EXPECT_GT(closed, 0.3);
  EXPECT_LT(closed, 0.7);
  const double rel = 1e-12;
  EXPECT_NEAR(json_number(js, "valve.closed_time"), closed, rel);
  EXPECT_NEAR(json_number(js, "valve.closed_pressure_difference"), dp / closed, rel * std::abs(dp / closed));
  EXPECT_NEAR(json_number(js, "valve.closed_leak_rate"), leak / closed, 1e-12);
  EXPECT_NEAR(json_number(js, "valve.peak_upstream_pressure"), peak, rel * std::abs(peak));
  EXPECT_DOUBLE_EQ(json_number(js, "valve.peak_upstream_pressure_time"), peak_t);
  if (has_matplotlib()) {
    EXPECT_TRUE(fs::exists(dir / "a" / "valve.png"));
  }
}

TEST(ValveRecords, ARunRestartedMidPeriodReportsTheWholePeriod) {
  TempDir dir;
  const fs::path scene = dir.write("channel.toml", kChannel + kValve);
  ASSERT_EQ(run_quiet(run_cmd(scene, dir / "a", "--set output.checkpoint_interval=37")), 0);
  const fs::path chk = dir / "a" / "checkpoints" / "chk_00000037.h5";
  ASSERT_TRUE(fs::exists(chk));
  ASSERT_EQ(run_quiet(run_cmd(scene, dir / "b") + " --restart " + chk.string()), 0);
  const std::string a = slurp(dir / "a" / "summary.json"), b = slurp(dir / "b" / "summary.json");
  for (const char* k : {"valve.forward_volume", "valve.regurgitant_volume", "valve.peak_flow_rate",
                        "valve.closed_time", "valve.closed_pressure_difference", "valve.closed_leak_rate",
                        "valve.peak_upstream_pressure", "valve.peak_upstream_pressure_time"}) {
    EXPECT_FALSE(std::isnan(json_number(a, k))) << k;
    EXPECT_EQ(json_number(b, k), json_number(a, k)) << k;
  }
  EXPECT_EQ(json_string(b, "state_digest"), json_string(a, "state_digest"));
}

TEST(ValveRecords, BadValveKeysAreRefusedNamingTheKey) {
  TempDir dir;
  const auto refused = [&](const std::string& text, const std::string& part) {
    const fs::path scene = dir.write("bad.toml", text);
    std::string err;
    EXPECT_EQ(run_err(valveflow_exe + " check " + scene.string(), dir / "err", err), 2) << err;
    EXPECT_NE(err.find(part), std::string::npos) << err;
  };
  refused(kChannel + "[valve]\nupstream = [0.5, 0.5]\n",
          "key 'valve.upstream' is given but valve.flow_plane names no cross-section");
  refused(
      kChannel + "[valve]\nflow_plane = [0, 1.0, 0.0, 1.0]\nupstream = [0.5, 3.0]\ndownstream = [1.5, 0.5]\n",
      "key 'valve.upstream': y = 3 is outside the domain");
  refused(kChannel + "[valve]\nflow_plane = [0, 1.0, 0.0, 1.0]\nupstream = [0.5]\ndownstream = [1.5, 0.5]\n",
          "key 'valve.upstream' must be a point of 2 coordinates");
  refused(kChannel +
              "[valve]\nflow_plane = [0, 1.0, 0.0, 1.0, 0, 1.5, 0.0, 1.0]\nupstream = [0.5, 0.5]\n"
              "downstream = [1.5, 0.5]\n",
          "key 'valve.flow_plane' must give exactly one region");
  refused(kChannel +
              "[valve]\nflow_plane = [0, 1.0, 0.0, 1.0]\nupstream = [0.5, 0.5]\ndownstream = [1.5, 0.5]\n"
              "closed_pressure = -1.0\n",
          "valve.closed_pressure");
  refused(kChannel + kValve + "flow_radius = 0.2\n", "key 'valve.flow_radius' applies in 3D only");
  refused(kChannel + "[valve]\nflow_radius = 0.2\n",
          "key 'valve.flow_radius' is given but valve.flow_plane names no cross-section");
}

TEST(ValveRecords, TheFlowRateThroughADiscIsItsAreaTimesAUniformSpeed) {
  // A uniform flow u = (1, 0, 0) in a periodic cube stays uniform: through the disc of radius 0.3 at
  // x = 0.5 it carries π 0.3² = 0.28274; through its square 0.36. Measured on 16³ (samples h/2
  // apart, 4 × 4 sub-points each): 0.28267 (−2.5e-4).
  TempDir dir;
  const fs::path scene = dir.write("uniform.toml", R"toml(scene = "fluid"
dim = 3
[domain]
lo = [0.0, 0.0, 0.0]
hi = [1.0, 1.0, 1.0]
periodic = [true, true, true]
[grid]
n = 16
[time]
end = 0.01
dt = 0.005
[fluid]
rho = 1.0
mu = 0.01
[flow]
u = ["1", "0", "0"]
[valve]
flow_plane = [0, 0.5, 0.2, 0.2, 0.8, 0.8]
flow_radius = 0.3
upstream = [0.25, 0.5, 0.5]
downstream = [0.75, 0.5, 0.5]
)toml");
  ASSERT_EQ(run_quiet(run_cmd(scene, dir / "disc")), 0);
  const std::string s = slurp(dir / "disc" / "summary.json");
  EXPECT_NEAR(json_number(s, "valve.peak_flow_rate"), M_PI * 0.09, 1e-3 * M_PI * 0.09);
  ASSERT_EQ(run_quiet(run_cmd(scene, dir / "square", "--set valve.flow_radius=0")), 0);
  EXPECT_NEAR(json_number(slurp(dir / "square" / "summary.json"), "valve.peak_flow_rate"), 0.36, 1e-9);
}

TEST(ValveRecords, MeanPressuresOverCrossSectionsConvergeAtSecondOrder) {
  // At rest in the periodic unit square under the body force f = ∇(sin 2πx + cos 2πy), the pressure
  // is p = sin 2πx + cos 2πy (its mean over the box zero). Its means: over x = 0.25, 0 ≤ y ≤ 0.25
  // (flow.pressure_planes) 1 + 2/π; over the valve's cross-sections of half-width 0.25 about (0.25,
  // 0.5) and (0.75, 0.5) (valve.pressure_radius) 1 − 2/π and −1 − 2/π, where the points alone have
  // 0 and −2. The errors fall at second order from 32² to 64².
  TempDir dir;
  const fs::path scene = dir.write("rest.toml", R"toml(scene = "fluid"
dim = 2
[domain]
lo = [0.0, 0.0]
hi = [1.0, 1.0]
periodic = [true, true]
[time]
end = 0.02
dt = 0.01
[fluid]
rho = 1.0
mu = 0.1
[flow]
u = ["0", "0"]
force = ["2*pi*cos(2*pi*x)", "-2*pi*sin(2*pi*y)"]
pressure_planes = [0, 0.25, 0.0, 0.25]
[valve]
flow_plane = [0, 0.5, 0.0, 1.0]
upstream = [0.25, 0.5]
downstream = [0.75, 0.5]
pressure_radius = 0.25
closed_pressure = 0.0
)toml");
  std::vector<double> e_plane, e_up, e_down;
  for (int n : {32, 64}) {
    const fs::path out = dir / std::to_string(n);
    ASSERT_EQ(run_quiet(run_cmd(scene, out, "--set grid.n=" + std::to_string(n))), 0);
    std::ifstream in(out / "timeseries.csv");
    std::string header, row, last;
    std::getline(in, header);
    while (std::getline(in, row)) last = row;
    const auto col = [&](const std::string& name) {
      std::stringstream h(header), r(last);
      std::string a, b;
      while (std::getline(h, a, ',') && std::getline(r, b, ','))
        if (a == name) return std::stod(b);
      return static_cast<double>(NAN);
    };
    e_plane.push_back(std::abs(col("pressure_plane_0") - (1 + 2 / M_PI)));
    e_up.push_back(std::abs(col("valve_p_upstream") - (1 - 2 / M_PI)));
    e_down.push_back(std::abs(col("valve_p_downstream") - (-1 - 2 / M_PI)));
  }
  for (const auto* e : {&e_plane, &e_up, &e_down}) {
    EXPECT_LT((*e)[0], 0.02) << (*e)[0];
    EXPECT_GT(std::log2((*e)[0] / (*e)[1]), 1.8) << (*e)[0] << " " << (*e)[1];
  }
  // Bad cross-sections: reaching outside the domain; a radius without a valve.
  std::string err;
  EXPECT_EQ(run_err(valveflow_exe + " check " + scene.string() + " --set valve.pressure_radius=0.6",
                    dir / "e", err),
            2);
  EXPECT_NE(
      err.find("key 'valve.pressure_radius' = 0.6: the cross-section about valve.upstream reaches outside"),
      std::string::npos)
      << err;
  EXPECT_EQ(
      run_err(valveflow_exe + " check " + scene.string() + " --set 'flow.pressure_planes=[0, 0.25, 0.0]'",
              dir / "e", err),
      2);
  EXPECT_NE(err.find("flow.pressure_planes holds 4 numbers per region"), std::string::npos) << err;
}
