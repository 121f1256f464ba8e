// Passive markers (drivers/Markers.h): carried exactly by a uniform flow across periodic sides; kept on
// the Taylor–Green vortex's streamlines with an error that falls at second order in h (Δt ∝ h);
// stopped where they leave an open side; restarted bit for bit; bad regions refused naming the key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "RunOutputs.h"
#include "StabilityRuns.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;
const std::string scenes = VALVEFLOW_SOURCE_DIR "/drivers/scenes/";

// DIR/markers.csv: per marker its coordinates and whether it is inside.
std::vector<std::vector<double>> read_markers(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::vector<double> r;
    for (std::string f; std::getline(ss, f, ',');) r.push_back(std::stod(f));
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

TEST(Markers, AUniformFlowCarriesThemExactlyAcrossPeriodicSides) {
  // u = (1, 0.5) in the periodic unit square stays uniform; by t = 0.5 each marker has moved by
  // (0.5, 0.25), those that crossed x = 1 back in at x = 0.
  TempDir dir;
  run_scene_summary(
      "taylor_green_2d",
      "--set grid.n=16 --set time.end=0.5 --set 'flow.u=[\"1\",\"0.5\"]' --set 'flow.exact_u=[]' "
      "--set flow.exact_p='' --set 'flow.diagnostics=[]' --set 'markers.region=[0.55,0.1,0.95,0.4]' "
      "--set markers.spacing=0.1 --set output.viz_interval=10",
      dir / "a");
  const auto m = read_markers(dir / "a" / "markers.csv");
  ASSERT_EQ(m.size(), 12u);  // 4 × 3 at x = 0.6 … 0.9, y = 0.15 … 0.35
  int k = 0;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 4; ++i, ++k) {
      const double x0 = 0.6 + 0.1 * i, y0 = 0.15 + 0.1 * j;
      EXPECT_NEAR(m[k][0], std::fmod(x0 + 0.5, 1.0), 1e-12) << k;
      EXPECT_NEAR(m[k][1], y0 + 0.25, 1e-12) << k;
      EXPECT_EQ(m[k][2], 1.0);
    }
  const auto ts = read_timeseries(dir / "a" / "timeseries.csv");
  EXPECT_EQ(ts.at("markers_inside").back(), 12.0);
  // Their pictures: each marker a vertex cell (drawn by viewers), listed in the series.
  const std::string xmf = slurp(dir / "a" / "viz" / "markers_00000010.xmf");
  EXPECT_NE(xmf.find("TopologyType=\"Polyvertex\" NodesPerElement=\"1\" NumberOfElements=\"12\""),
            std::string::npos)
      << xmf;
  EXPECT_NE(slurp(dir / "a" / "viz" / "markers.xmf").find("markers_00000010.xmf"), std::string::npos);
}

TEST(Markers, TheyStayOnTheTaylorGreenStreamlinesToSecondOrder) {
  // u = ∇⊥ψ with ψ = cos(kx) cos(ky)/k times a decay in t alone: a marker keeps cos(kX) cos(kY).
  // Its departure, the largest over 49 markers by t = 0.25, falls at second order in h (Δt ∝ h: the
  // fluid's error, the interpolant's and Heun's rule are all second order).
  TempDir dir;
  const double k = 2 * M_PI;
  std::vector<double> err;
  for (int n : {32, 64, 128}) {
    const auto out = dir / std::to_string(n);
    run_scene_summary("taylor_green_2d",
                      "--set grid.n=" + std::to_string(n) +
                          " --set 'markers.region=[0.05,0.05,0.4,0.4]' --set markers.spacing=0.05",
                      out);
    const auto m = read_markers(out / "markers.csv");
    ASSERT_EQ(m.size(), 49u);
    double e = 0;
    int q = 0;
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 7; ++i, ++q) {
        const double x0 = 0.075 + 0.05 * i, y0 = 0.075 + 0.05 * j;
        e = std::max(
            e, std::abs(std::cos(k * m[q][0]) * std::cos(k * m[q][1]) - std::cos(k * x0) * std::cos(k * y0)));
      }
    err.push_back(e);
  }
  const double order = std::log2(err[1] / err[2]);
  EXPECT_GT(order, 1.8) << err[0] << " " << err[1] << " " << err[2];
  EXPECT_GT(std::log2(err[0] / err[1]), 1.6) << err[0] << " " << err[1];
  EXPECT_LT(err[2], 1e-3);
}

TEST(Markers, TheyStopWhereTheyLeaveAnOpenSideAndRestartBitForBit) {
  // The Poiseuille channel, started at its steady profile u = y(1 − y)/2 (peak 0.125 at y = ½):
  // markers seeded next to the outlet x = 2 leave through it, stop there and are no longer counted;
  // those still inside have moved by u(y) t.
  TempDir dir;
  const std::string sets =
      "--set time.end=1.0 --set flow.steady_tol=0 --set 'flow.u=[\"y*(1 - y)/2\", \"0\"]' "
      "--set 'flow.diagnostics=[]' --set 'markers.region=[1.8,0.3,1.95,0.7]' --set markers.spacing=0.05 "
      "--set output.checkpoint_interval=50";
  const std::string a = run_scene_summary("poiseuille_channel_2d", sets, dir / "a");
  const auto m = read_markers(dir / "a" / "markers.csv");
  ASSERT_EQ(m.size(), 24u);  // 3 × 8 at x = 1.825, 1.875, 1.925
  int inside = 0;
  for (std::size_t q = 0; q < m.size(); ++q) {
    const double y = m[q][1], x0 = 1.825 + 0.05 * static_cast<double>(q % 3);
    const double x = x0 + y * (1 - y) / 2 * 1.0;
    if (x < 2) {
      EXPECT_EQ(m[q][2], 1.0) << q;
      EXPECT_NEAR(m[q][0], x, 2e-4) << q;
      ++inside;
    } else {
      EXPECT_EQ(m[q][2], 0.0) << q;
      EXPECT_EQ(m[q][0], 2.0) << q;
    }
  }
  EXPECT_GT(inside, 0);
  EXPECT_LT(inside, 24);
  const auto ts = read_timeseries(dir / "a" / "timeseries.csv");
  EXPECT_EQ(ts.at("markers_inside").front(), 24.0);
  EXPECT_EQ(ts.at("markers_inside").back(), static_cast<double>(inside));
  const std::string b = run_scene_summary(
      "poiseuille_channel_2d",
      sets + " --restart " + (dir / "a" / "checkpoints" / "chk_00000050.h5").string(), dir / "b");
  EXPECT_EQ(json_string(b, "state_digest"), json_string(a, "state_digest"));
  EXPECT_EQ(slurp(dir / "b" / "markers.csv"), slurp(dir / "a" / "markers.csv"));
}

TEST(Markers, BadRegionsAreInputErrorsNamingTheKey) {
  TempDir dir;
  struct Case {
    std::string set, expect;
  };
  for (const Case& c :
       {Case{"'markers.region=[0.1,0.1,0.5]'", "key 'markers.region' needs 4 numbers"},
        Case{"'markers.region=[0.5,0.1,0.2,0.4]'", "key 'markers.region' is empty along x"},
        Case{"'markers.region=[0.1,0.1,0.5,1.5]'", "key 'markers.region' reaches outside the domain along y"},
        Case{"'markers.region=[0,0,1,1]' --set markers.spacing=0.0005",
             "at most 1e+06: raise markers.spacing"},
        Case{"markers.spacing=0.1", "key 'markers.spacing' applies only with markers.region"}}) {
    std::string err;
    EXPECT_EQ(
        run_err(valveflow_exe + " check " + scenes + "taylor_green_2d.toml --set " + c.set, dir / "e", err),
        2)
        << c.set << ": " << err;
    EXPECT_NE(err.find(c.expect), std::string::npos) << c.set << ": " << err;
  }
}
