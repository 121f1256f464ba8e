// Probes: the point sampler reproduces linear functions to round-off anywhere on a two-level
// hierarchy (next to box edges and corners, across the coarse–fine interface, at domain sides) and
// converges at second order for smooth ones; the probe keys are checked before anything is written;
// demo_blob writes the probe files, follows the exact rotated blob at fixed points, gives the same
// CSV text on 1 and 2 ranks and continues points.csv across a restart.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "TempDir.h"
#include "amr/PointSampler.h"
#include "drivers/Scene.h"
#include "tests/amr/test_fields.h"
#include "tests/amr/two_levels.h"
#include "tests/support/input_error.h"

namespace fs = std::filesystem;
using namespace valveflow;
using namespace valveflow::amr;
using valveflow::driver::testing::TempDir;
namespace tl = valveflow::amr::testing;

namespace {

// Deterministic points spread over [0,1]^D, plus points next to the fine-box edges and corners of
// l_shape() (coarse cells 4..12 of 16) and on the domain sides and corners.
template <int D>
std::vector<std::array<double, D>> test_points(int n_random) {
  std::vector<std::array<double, D>> pts;
  unsigned s = 12345;
  auto next = [&] {
    s = s * 1103515245u + 12345u;
    return ((s >> 8) & 0xffff) / 65535.0;
  };
  for (int i = 0; i < n_random; ++i) {
    std::array<double, D> x;
    for (int d = 0; d < D; ++d) x[d] = next();
    pts.push_back(x);
  }
  const double h = 1.0 / 16, e = 1e-9;
  for (double a : {4 * h - e, 4 * h, 4 * h + e, 8 * h - 0.3 * h, 8 * h + 0.2 * h, 12 * h - e, 12 * h})
    for (double b : {4 * h + e, 8 * h - e, 8 * h, 12 * h - 0.1 * h, 0.5}) {
      std::array<double, D> x;
      x.fill(0.4);
      x[0] = a;
      x[1] = b;
      pts.push_back(x);
      std::swap(x[0], x[1]);
      pts.push_back(x);
    }
  for (double a : {0.0, 1.0, 0.01, 0.99})
    for (double b : {0.0, 1.0, 0.5}) {
      std::array<double, D> x;
      x.fill(b);
      x[0] = a;
      pts.push_back(x);
    }
  return pts;
}

template <int D>
struct Fields {
  LevelData<D> coarse, fine;
};

template <int D>
Fields<D> set_fields(const tl::TwoLevels<D>& h, const tl::TestField<D>& f, int ghost) {
  Fields<D> u;
  u.coarse.define(h.coarse.layout, h.coarse.owners, 2, ghost, h.coarse.comm);
  u.fine.define(h.fine.layout, h.fine.owners, 2, ghost, h.fine.comm);
  u.coarse.set(h.coarse.geom, f);
  u.fine.set(h.fine.geom, f);
  return u;
}

template <int D>
double linear(const std::array<double, D>& x, int c) {
  double v = 1.0 + c + 0.3 * x[0] - 0.7 * x[1];
  if constexpr (D == 3) v += 0.4 * x[2];
  return v;
}

template <int D>
void check_linear_exact(const std::array<bool, D>& periodic, int R) {
  const auto h = tl::make_two_levels<D>(16, R, tl::l_shape<D>(), periodic);
  // A linear function along the non-periodic axes (a periodic linear function is a constant).
  const tl::TestField<D> f = [&](const std::array<double, D>& x, int c) {
    std::array<double, D> y = x;
    for (int d = 0; d < D; ++d)
      if (periodic[d]) y[d] = 0;
    return linear<D>(y, c);
  };
  const auto u = set_fields<D>(h, f, 0);
  const auto pts = test_points<D>(D == 2 ? 400 : 150);
  const PointSampler<D> s({&h.coarse, &h.fine}, pts);
  const auto v = s.sample({&u.coarse, &u.fine}, 0, 2);
  int on_fine = 0;
  double err = 0;
  for (int p = 0; p < s.num_points(); ++p) {
    on_fine += s.level_of(p);
    for (int c = 0; c < 2; ++c) err = std::max(err, std::abs(v[p * 2 + c] - f(pts[p], c)));
  }
  EXPECT_LT(err, 1e-13);
  EXPECT_GT(on_fine, 40);  // the interface points are really sampled on the fine level
}

// Max error at fixed points of the finest level of the smooth field on the two-level hierarchy of n =
// 16·scale coarse cells.
template <int D>
double smooth_error(int scale, int nlevels) {
  const std::array<bool, D> periodic{};
  const auto h = tl::make_two_levels<D>(16, 2, tl::l_shape<D>(), periodic, scale);
  const auto u = set_fields<D>(h, tl::smooth<D>, 0);
  const auto pts = test_points<D>(D == 2 ? 300 : 100);
  std::vector<const Level<D>*> lv = {&h.coarse};
  std::vector<const LevelData<D>*> dv = {&u.coarse};
  if (nlevels == 2) lv.push_back(&h.fine), dv.push_back(&u.fine);
  const PointSampler<D> s(lv, pts);
  const auto v = s.sample(dv, 1, 1);
  double err = 0;
  // Only the points of the finest level, so that the two-level errors measure the fine level and
  // its coarse–fine ghosts.
  for (int p = 0; p < s.num_points(); ++p)
    if (s.level_of(p) == nlevels - 1) err = std::max(err, std::abs(v[p] - tl::smooth<D>(pts[p], 1)));
  return err;
}

}  // namespace

TEST(PointSampler, ReproducesLinearFunctionsAcrossCoarseFineInterfaceIn2D) {
  check_linear_exact<2>({false, false}, 2);
  check_linear_exact<2>({false, false}, 4);
  check_linear_exact<2>({true, false}, 2);
}

TEST(PointSampler, ReproducesLinearFunctionsAcrossCoarseFineInterfaceIn3D) {
  check_linear_exact<3>({false, false, false}, 2);
  check_linear_exact<3>({false, true, false}, 4);
}

TEST(PointSampler, ReproducesLinearFunctionsOnOneLevelAtDomainCorners) {
  const auto h = tl::make_two_levels<2>(16, 2, tl::l_shape<2>(), {false, false});
  const auto u = set_fields<2>(h, linear<2>, 1);  // ghosts present but never filled: not read
  const std::vector<std::array<double, 2>> pts = {{0, 0}, {1, 1}, {0, 1}, {1, 0}, {0.5, 0.5}, {0.03, 0.97}};
  const PointSampler<2> s({&h.coarse}, pts);
  const auto v = s.sample({&u.coarse}, 1, 1);
  for (int p = 0; p < s.num_points(); ++p) EXPECT_NEAR(v[p], linear<2>(pts[p], 1), 1e-14) << p;
}

TEST(PointSampler, ConvergesAtSecondOrderForSmoothFields) {
  for (int nlevels : {1, 2}) {
    std::vector<double> hs, e2, e3;
    for (int scale : {1, 2, 4}) {
      hs.push_back(1.0 / scale);
      e2.push_back(smooth_error<2>(scale, nlevels));
    }
    for (int scale : {1, 2}) e3.push_back(smooth_error<3>(scale, nlevels));
    const double p2 = tl::fitted_order(hs, e2);
    const double p3 = std::log2(e3[0] / e3[1]);
    EXPECT_NEAR(p2, 2.0, 0.2) << "levels " << nlevels << " errors " << e2[0] << " " << e2[1] << " " << e2[2];
    EXPECT_NEAR(p3, 2.0, 0.3) << "levels " << nlevels << " errors " << e3[0] << " " << e3[1];
  }
}

TEST(PointSampler, PointOutsideTheDomainIsAnInputError) {
  const auto h = tl::make_two_levels<2>(16, 2, tl::l_shape<2>(), {false, false});
  EXPECT_THROW(PointSampler<2>({&h.coarse}, {{0.5, 1.01}}), InputError);
}

// ---- keys --------------------------------------------------------------------------------------

namespace {
const std::string exe = VALVEFLOW_BINARY_DIR "/valveflow";
const std::string blob_scene = VALVEFLOW_SOURCE_DIR "/drivers/scenes/demo_blob_2d.toml";
const std::string mpi =
    "env -i PATH=/usr/local/bin:/usr/bin:/bin HOME=/tmp OMPI_ALLOW_RUN_AS_ROOT=1 "
    "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpiexec --oversubscribe -n 2 ";
int run(const std::string& cmd) { return std::system((cmd + " > /dev/null 2>&1").c_str()); }

std::string parse_error(const std::vector<std::string>& overrides) {
  return valveflow::testing::input_error(
      [&] { driver::Scene::parse("scene = \"demo_blob\"\n", "scene.toml", overrides); });
}

// CSV rows of numbers (the header skipped).
std::vector<std::vector<double>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> r;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) r.push_back(std::stod(cell));
    rows.push_back(r);
  }
  return rows;
}

// The exact demo_blob solution of drivers/scenes/demo_blob_2d.toml: the blob of radius 0.15 at
// (0.5, 0.75) rotated by 2πt about (0.5, 0.5).
double blob_exact(double x, double y, double t) {
  const double a = -2 * M_PI * t, dx = x - 0.5, dy = y - 0.5;
  const double yx = 0.5 + std::cos(a) * dx - std::sin(a) * dy, yy = 0.5 + std::sin(a) * dx + std::cos(a) * dy;
  const double r = std::hypot(yx - 0.5, yy - 0.75);
  return r < 0.15 ? 0.5 * (1 + std::cos(M_PI * r / 0.15)) : 0.0;
}

const std::string probe_args =
    " --set probes.points=[0.5,0.75,0.25,0.5,0.3,0.3,0.6,0.7] --set probes.times=[0,0.125,0.25]"
    " --set probes.lines=[0.05,0.5,0.95,0.5,37] ";
}  // namespace

TEST(ProbeKeys, BadProbesAreInputErrorsNamingTheKey) {
  EXPECT_NE(parse_error({"probes.points=[0.5,1.5]", "probes.interval=1"}).find("outside the domain"),
            std::string::npos);
  EXPECT_NE(parse_error({"probes.points=[0.5,0.5,0.1]", "probes.interval=1"}).find("2 coordinates per point"),
            std::string::npos);
  EXPECT_NE(parse_error({"probes.lines=[0.1,0.1,0.9,0.9,1]", "probes.interval=1"}).find("1 samples"),
            std::string::npos);
  EXPECT_NE(parse_error({"probes.lines=[0.1,0.1,0.9,1.9,5]", "probes.interval=1"}).find("end of line 0"),
            std::string::npos);
  EXPECT_NE(parse_error({"probes.points=[0.5,0.5]", "probes.interval=1", "probes.fields=[\"ph\"]"})
                .find("did you mean 'phi'"),
            std::string::npos);
  EXPECT_NE(parse_error({"probes.points=[0.5,0.5]"}).find("never sampled"), std::string::npos);
  EXPECT_NE(parse_error({"probes.points=[0.5,0.5]", "probes.times=[0.1,-1]"}).find("non-negative"),
            std::string::npos);
  EXPECT_EQ(parse_error({"probes.points=[0.5,0.5]", "probes.interval=1"}), "");
}

TEST(ProbeKeys, BadProbesExitWithCode2AndWriteNothing) {
  TempDir dir;
  for (const std::string bad :
       {"--set probes.points=[0.5,1.5] --set probes.interval=1",
        "--set probes.lines=[0.1,0.1,0.9,0.9,1] --set probes.interval=1",
        "--set probes.points=[0.5,0.5] --set probes.interval=1 --set 'probes.fields=[\"psi\"]'"}) {
    const auto out = dir.path() / "a";
    const int rc = run(exe + " run " + blob_scene + " " + bad + " --out " + out.string());
    EXPECT_EQ(WEXITSTATUS(rc), 2) << bad;
    EXPECT_FALSE(fs::exists(out)) << bad;
  }
}

// ---- demo_blob ------------------------------------------------------------------------------------

TEST(DemoBlobProbes, WritesTheFilesAndFollowsTheExactBlob) {
  TempDir dir;
  const auto a = dir.path() / "a";
  ASSERT_EQ(run(exe + " run " + blob_scene + probe_args + " --out " + a.string()), 0);
  const auto rows = read_csv(a / "probes" / "points.csv");
  ASSERT_EQ(rows.size(), 12u);  // 4 points at 3 times
  double err = 0;
  for (const auto& r : rows) {
    ASSERT_EQ(r.size(), 5u);
    err = std::max(err, std::abs(r[4] - blob_exact(r[2], r[3], r[0])));
  }
  // Times are met exactly; the probe at the initial centre sees the peak leave.
  EXPECT_EQ(rows[0][0], 0.0);
  EXPECT_NEAR(rows[11][0], 0.25, 1e-12);
  EXPECT_GT(rows[0][4], 0.95);
  EXPECT_LT(rows[8][4], 1e-3);
  // ... and the one at the quarter-turn centre sees it arrive.
  EXPECT_GT(rows[9][4], 0.85);
  // Measured 0.093 (the peak at the quarter-turn centre); the minmod limiter clips the peak
  // (test_demo_blob.cpp).
  EXPECT_LT(err, 0.12);
  for (const char* t : {"0", "0.125", "0.25"}) {
    const auto line = read_csv(a / "probes" / (std::string("line_0_t") + t + ".csv"));
    ASSERT_EQ(line.size(), 37u) << t;
    EXPECT_DOUBLE_EQ(line[36][0], 0.9);
    EXPECT_DOUBLE_EQ(line[18][1], 0.5);
  }
  const auto line = read_csv(a / "probes" / "line_0_t0.25.csv");
  double peak_err = 0, l_err = 0;
  for (const auto& r : line) {
    l_err = std::max(l_err, std::abs(r[3] - blob_exact(r[1], r[2], 0.25)));
    peak_err = std::max(peak_err, r[3]);
  }
  EXPECT_LT(l_err, 0.12);
  EXPECT_GT(peak_err, 0.85);
}

TEST(DemoBlobProbes, OneAndTwoRanksWriteIdenticalCsv) {
  TempDir dir;
  const auto a = dir.path() / "a", b = dir.path() / "b";
  const std::string args = probe_args + " --set time.end=0.125 ";
  ASSERT_EQ(run(exe + " run " + blob_scene + args + " --out " + a.string()), 0);
  ASSERT_EQ(run(mpi + exe + " run " + blob_scene + args + " --out " + b.string()), 0);
  for (const char* f : {"points.csv", "line_0_t0.csv", "line_0_t0.125.csv"}) {
    const std::string one = driver::testing::read_file(a / "probes" / f);
    EXPECT_FALSE(one.empty()) << f;
    EXPECT_EQ(driver::testing::read_file(b / "probes" / f), one) << f;
  }
}

TEST(DemoBlobProbes, RestartAppendsToPointsCsv) {
  TempDir dir;
  const auto a = dir.path() / "a", b = dir.path() / "b";
  const std::string args = " --set probes.points=[0.5,0.75,0.25,0.5] --set probes.interval=50 ";
  ASSERT_EQ(run(exe + " run " + blob_scene + args + " --out " + a.string()), 0);
  ASSERT_EQ(run(exe + " run " + blob_scene + args + " --set time.max_steps=100 --out " + b.string()), 0);
  ASSERT_EQ(run(exe + " run " + blob_scene + args + " --out " + b.string() + " --restart " +
                (b / "checkpoints" / "chk_00000100.h5").string()),
            0);
  const std::string full = driver::testing::read_file(a / "probes" / "points.csv");
  EXPECT_EQ(read_csv(a / "probes" / "points.csv").size(), 12u);  // steps 0, 50, ..., 250
  EXPECT_EQ(driver::testing::read_file(b / "probes" / "points.csv"), full);
}
