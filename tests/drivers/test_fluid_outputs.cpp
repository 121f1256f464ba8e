// The pictures and probes every fluid scene takes (drivers/FluidOutputs.h): viz/ files at step 0,
// every output.viz_interval steps and at the last step, each with its time, all levels, the ghost
// type on every level and the vorticity; viz/fluid.hdf.series listing them (continued, not
// duplicated, by a restart); probes of u, v, p and vorticity against the exact Taylor–Green vortex;
// and ParaView opening the series without a reader error, where it is installed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "amr/Hdf5.h"
#include "tests/drivers/RunOutputs.h"
#include "tests/drivers/StabilityRuns.h"
#include "tests/drivers/TempDir.h"

namespace valveflow::driver {
namespace {

using namespace testing;
namespace fs = std::filesystem;
namespace h5 = amr::h5;

const std::string kScenes = VALVEFLOW_SOURCE_DIR "/drivers/scenes/";

// taylor_green_2d on 32² with a level over [¼, ¾]² (16 steps of 1/128 to t = 1/8), pictures every 5.
std::string tg2(const std::string& out, const std::string& extra = "") {
  return valveflow_exe + " run " + kScenes +
         "taylor_green_2d.toml --set grid.n=32 --set time.end=0.125 --set amr.levels=2 "
         "--set \"amr.refine_boxes=[1, 0.25, 0.25, 0.75, 0.75]\" --set output.viz_interval=5 "
         "--set output.checkpoint_interval=10 --out " +
         out + " " + extra;
}

std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> v;
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

std::string fmt_step(int s) {
  char b[32];
  std::snprintf(b, sizeof b, "fluid_%08d.hdf", s);
  return b;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

TEST(FluidOutputs, PicturesAtStepZeroEveryIntervalAndTheLastStepWithTheirTimes) {
  TempDir dir;
  const auto out = dir.path() / "a";
  ASSERT_EQ(run_quiet(tg2(out.string())), 0);
  const auto viz = out / "viz";
  for (int s : {0, 5, 10, 15, 16}) EXPECT_TRUE(fs::exists(viz / fmt_step(s))) << s;
  const auto index = lines_of(viz / "index.csv");
  ASSERT_EQ(index.size(), 6u);  // header + 5 files
  EXPECT_EQ(index[5], "16,0.125,fluid_00000016.hdf");
  const std::string series = slurp(viz / "fluid.hdf.series");
  EXPECT_NE(series.find("{\"name\": \"fluid_00000016.hdf\", \"time\": 0.125}"), std::string::npos) << series;
  EXPECT_NE(series.find("{\"name\": \"fluid_00000005.hdf\", \"time\": 0.0390625}"), std::string::npos);

  // Step 0: both levels, every array, the ghost type on both, the time, ω = 4π cos 2πx cos 2πy.
  h5::File f = h5::open_file_serial((viz / fmt_step(0)).string());
  h5::Group root = h5::open_group(f, "VTKHDF");
  EXPECT_EQ(h5::read_vector<double>(h5::open_group(root, "Level0/FieldData"), "TimeValue"),
            std::vector<double>{0.0});
  for (const char* level : {"Level0", "Level1"}) {
    h5::Group cd = h5::open_group(root, std::string(level) + "/CellData");
    for (const char* a : {"u", "v", "p", "vorticity", "level", "vtkGhostType"})
      EXPECT_TRUE(h5::exists(cd, a)) << level << " " << a;
  }
  const auto lv1 = h5::read_vector<double>(h5::open_group(root, "Level1/CellData"), "level");
  ASSERT_EQ(lv1.size(), 32u * 32u);  // [¼, ¾]² at 64² cells
  EXPECT_EQ(lv1.front(), 1.0);
  const auto w1 = h5::read_vector<double>(h5::open_group(root, "Level1/CellData"), "vorticity");
  // Level 1 covers [¼, ¾]²: max|ω| at the centre, 4π cos²(π/64)-ish, within the differences' error.
  EXPECT_NEAR(max_abs(w1), 4 * M_PI, 0.02 * 4 * M_PI);
  const auto w0 = h5::read_vector<double>(h5::open_group(root, "Level0/CellData"), "vorticity");
  EXPECT_NEAR(max_abs(w0), 4 * M_PI, 0.03 * 4 * M_PI);
}

TEST(FluidOutputs, ARestartIntoTheSameDirectoryContinuesTheSeries) {
  TempDir dir;
  const auto out = dir.path() / "a";
  ASSERT_EQ(run_quiet(tg2(out.string())), 0);
  const std::string before = slurp(out / "viz" / "fluid.hdf.series");
  ASSERT_EQ(run_quiet(tg2(out.string(), "--restart " + (out / "checkpoints" / "chk_00000010.h5").string())),
            0);
  EXPECT_EQ(slurp(out / "viz" / "fluid.hdf.series"), before);  // 0, 5, 10 kept; 15, 16 written again
  EXPECT_EQ(lines_of(out / "viz" / "index.csv").size(), 6u);
}

TEST(FluidOutputs, ProbesFollowTheExactVortex) {
  TempDir dir;
  const auto out = dir.path() / "a";
  // u at (0.1, 0.3) and a line along y = 0.3, every 4 steps of 1/64 to t = 0.25 (5 records).
  ASSERT_EQ(run_quiet(valveflow_exe + " run " + kScenes +
                      "taylor_green_2d.toml --set grid.n=32 --set \"probes.points=[0.1, 0.3]\" "
                      "--set \"probes.lines=[0.0, 0.3, 1.0, 0.3, 11]\" --set probes.interval=4 --out " +
                      out.string()),
            0);
  const auto rows = lines_of(out / "probes" / "points.csv");
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[0], "t,probe,x,y,u,v,p,vorticity");
  const double nu = 0.01, a = 2 * M_PI;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    std::istringstream s(rows[r]);
    std::vector<double> v;
    for (std::string cell; std::getline(s, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 8u);
    const double t = v[0], F = std::exp(-2 * a * a * nu * t);
    EXPECT_NEAR(v[4], -std::cos(a * 0.1) * std::sin(a * 0.3) * F, 1e-2) << rows[r];
    EXPECT_NEAR(v[5], std::sin(a * 0.1) * std::cos(a * 0.3) * F, 1e-2) << rows[r];
    EXPECT_NEAR(v[7], 2 * a * std::cos(a * 0.1) * std::cos(a * 0.3) * F, 0.05 * 2 * a) << rows[r];
  }
  EXPECT_TRUE(fs::exists(out / "probes" / "line_0_t0.25.csv"));
}

TEST(FluidOutputs, ThreeDimensionalPicturesHaveTheVorticityComponents) {
  TempDir dir;
  const auto out = dir.path() / "a";
  ASSERT_EQ(
      run_quiet(valveflow_exe + " run " + kScenes +
                "taylor_green_3d.toml --set grid.n=16 --set time.max_steps=2 --set output.viz_interval=1 "
                "--out " +
                out.string()),
      0);
  h5::File f = h5::open_file_serial((out / "viz" / fmt_step(2)).string());
  h5::Group cd = h5::open_group(h5::open_group(f, "VTKHDF"), "Level0/CellData");
  for (const char* a :
       {"u", "v", "w", "p", "vorticity_x", "vorticity_y", "vorticity_z", "vorticity", "level"})
    EXPECT_TRUE(h5::exists(cd, a)) << a;
}

TEST(FluidOutputs, ParaViewOpensTheSeriesWithoutAReaderError) {
  if (std::system("command -v pvpython > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "pvpython not found; install ParaView with `VALVEFLOW_VIZ=1 scripts/setup.sh`";
  TempDir dir;
  const auto out = dir.path() / "a";
  ASSERT_EQ(run_quiet(tg2(out.string())), 0);
  const auto txt = dir.path() / "pv.out", err = dir.path() / "pv.err";
  ASSERT_EQ(std::system(("pvpython " VALVEFLOW_SOURCE_DIR "/tests/amr/read_viz.py " +
                         (out / "viz" / "fluid.hdf.series").string() + ":vorticity > " + txt.string() +
                         " 2> " + err.string())
                            .c_str()),
            0);
  const std::string got = slurp(txt);
  EXPECT_NE(got.find("levels=2 timesteps=5 times=0,0.0390625,0.078125,0.1171875,0.125"), std::string::npos)
      << got;
  EXPECT_NE(got.find("cells=2048"), std::string::npos) << got;  // 32² + 32² cells of the last step
  std::ifstream e(err);
  for (std::string line; std::getline(e, line);) EXPECT_EQ(line.find("ERR|"), std::string::npos) << line;
}

}  // namespace
}  // namespace valveflow::driver
