// The run framework: state digest, summary.json, timeseries.csv, progress line, and a whole run of
// the selftest scene kind through execute_run.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

#include "amr/Error.h"
#include "drivers/Progress.h"
#include "drivers/Run.h"
#include "drivers/Scene.h"
#include "drivers/StateDigest.h"
#include "drivers/Summary.h"
#include "drivers/TimeSeries.h"
#include "tests/drivers/TempDir.h"

namespace valveflow::driver {
namespace {

// FNV-1a written out over a byte string, as the reference for StateDigest.
std::uint64_t fnv1a(const unsigned char* p, std::size_t n) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

TEST(StateDigest, IsFnv1aOverLittleEndianBytesOfEachDouble) {
  EXPECT_EQ(StateDigest().hex(), "cbf29ce484222325");  // FNV-1a offset basis: nothing fed
  // 1.0 = 0x3ff0000000000000 and -2.5 = 0xc004000000000000, least significant byte first.
  const unsigned char bytes[] = {0, 0, 0, 0, 0, 0, 0xf0, 0x3f, 0, 0, 0, 0, 0, 0, 0x04, 0xc0};
  StateDigest d;
  d.add(1.0);
  d.add(-2.5);
  EXPECT_EQ(d.value(), fnv1a(bytes, sizeof bytes));
  EXPECT_EQ(d.hex().size(), 16u);
  // FNV-1a("a") = af63dc4c8601ec8c, the published test vector, checks the reference itself.
  const unsigned char a[] = {'a'};
  EXPECT_EQ(fnv1a(a, 1), 0xaf63dc4c8601ec8cull);
}

TEST(StateDigest, SeesOrderSignOfZeroAndTheLastBit) {
  const auto digest = [](std::initializer_list<double> v) {
    StateDigest d;
    d.add(std::span<const double>(v.begin(), v.size()));
    return d.value();
  };
  EXPECT_NE(digest({1.0, 2.0}), digest({2.0, 1.0}));
  EXPECT_NE(digest({0.0}), digest({-0.0}));
  EXPECT_NE(digest({1.0}), digest({std::nextafter(1.0, 2.0)}));
  EXPECT_EQ(digest({1.0, 2.0}), digest({1.0, 2.0}));
}

Summary full_summary() {
  Summary s;
  s.set_dim(2);
  s.set_levels(1);
  s.set_cells(4096);
  s.set_steps(120);
  s.set_t_end(0.5);
  s.set_wall_s(3.2);
  s.set_error("u", {1e-3, 2e-3, 5e-3});
  s.set_error("p", {0, 0, 0});
  s.set_max_div_u(1e-12);
  s.set_instrument("area", 0.19635);
  s.set_state_digest("9f2c000000000000");
  return s;
}

TEST(Summary, IsValidJsonWithTheRequiredFields) {
  testing::TempDir tmp;
  full_summary().write(tmp / "summary.json");
  EXPECT_FALSE(std::filesystem::exists(tmp / "summary.json.tmp"));
  const std::string check =
      "python3 -c 'import json,sys; s=json.load(open(sys.argv[1])); "
      "assert s[\"dim\"]==2 and s[\"levels\"]==1 and s[\"cells\"]==4096 and s[\"steps\"]==120; "
      "assert s[\"t_end\"]==0.5 and s[\"wall_s\"]==3.2 and s[\"errors\"][\"u\"][\"max\"]==5e-3; "
      "assert s[\"max_div_u\"]==1e-12 and s[\"instruments\"]=={\"area\": 0.19635}; "
      "assert s[\"state_digest\"]==\"9f2c000000000000\"' " +
      (tmp / "summary.json").string();
  EXPECT_EQ(std::system(check.c_str()), 0) << testing::read_file(tmp / "summary.json");
}

TEST(Summary, MissingRequiredFieldIsAnErrorAndNonFiniteIsNull) {
  Summary s;
  s.set_dim(2);
  EXPECT_THROW(s.json(), Error);
  Summary f = full_summary();
  f.set_max_div_u(std::numeric_limits<double>::quiet_NaN());
  f.set_string("note", "say \"hi\"\n");
  const std::string j = f.json();
  EXPECT_NE(j.find("\"max_div_u\": null"), std::string::npos);
  EXPECT_NE(j.find("\"note\": \"say \\\"hi\\\"\\u000a\""), std::string::npos);
}

TEST(TimeSeries, HeaderAndEveryRowAreOnDiskAtOnce) {
  testing::TempDir tmp;
  TimeSeries ts;
  ts.open(tmp / "ts.csv", {"step", "t"}, {"area"});
  ts.row({1, 0.1, 0.5});
  ts.row({2, 0.2, 1.0 / 3.0});
  // Read while the writer is still open: rows are flushed one by one.
  EXPECT_EQ(testing::read_file(tmp / "ts.csv"), "step,t,area\n1,0.1,0.5\n2,0.2,0.3333333333333333\n");
  EXPECT_EQ(ts.last_instruments(), (std::vector<std::pair<std::string, double>>{{"area", 1.0 / 3.0}}));
  EXPECT_THROW(ts.row({1, 2}), Error);
}

TEST(Progress, LineShowsTimeStepsDtAndTimeLeft) {
  const Progress p(1.0, 0.0, 2.0, 0, false);
  EXPECT_EQ(p.line(0.5, 10, 1e-3, 3.0), "t = 0.5 / 2  step 10  dt = 1.000e-03  wall 3.0s  left ~9.0s");
  // max_steps nearer than t_end decides the estimate.
  const Progress q(1.0, 0.0, 2.0, 20, false);
  EXPECT_EQ(q.line(0.5, 10, 1e-3, 3.0), "t = 0.5 / 2  step 10  dt = 1.000e-03  wall 3.0s  left ~3.0s");
  // The pace of the last lines: half done in 10 s, then 1/16 more in the next 10 s (the steps grew
  // dearer): 70 s left at that pace, not the 15.6 s of the mean.
  Progress r(1.0, 0.0, 1.0, 0, false);
  r.note(0.5, 100, 10.0);
  EXPECT_EQ(r.line(0.5625, 110, 1e-3, 20.0),
            "t = 0.5625 / 1  step 110  dt = 1.000e-03  wall 20.0s  left ~1m10s");
  // Only the last four notes count: from (21 s, 0.625) to (25 s, 0.875), 2 s left (5 s from the first).
  for (int k = 1; k <= 4; ++k) r.note(0.5625 + 0.0625 * k, 110 + k, 20.0 + k);
  EXPECT_EQ(r.line(0.875, 115, 1e-3, 25.0),
            "t = 0.875 / 1  step 115  dt = 1.000e-03  wall 25.0s  left ~2.0s");
  EXPECT_EQ(format_duration(125), "2m05s");
  EXPECT_EQ(format_duration(3725), "1h02m");
}

TEST(Run, SelftestWritesSceneLogTimeSeriesAndSummary) {
  testing::TempDir tmp;
  const Scene scene = Scene::parse("scene = \"selftest\"\n[selftest]\nsteps = 4\n", "self.toml");
  RunOptions opt;
  opt.out_dir = tmp / "out";
  execute_run(scene, opt);
  for (const char* f : {"scene.toml", "log.txt", "timeseries.csv", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(opt.out_dir / f)) << f;
  const std::string ts = testing::read_file(opt.out_dir / "timeseries.csv");
  EXPECT_EQ(std::count(ts.begin(), ts.end(), '\n'), 5);
  const std::string summary = testing::read_file(opt.out_dir / "summary.json");
  EXPECT_NE(summary.find("\"steps\": 4,"), std::string::npos);
  EXPECT_NE(summary.find("\"instruments\": {\"area\": "), std::string::npos);  // taken from the time series
  // The written scene reads back.
  EXPECT_EQ(Scene::load(opt.out_dir / "scene.toml").get_int("selftest.steps"), 4);
}

TEST(Run, MissingRestartIsInputErrorAndWritesNothing) {
  testing::TempDir tmp;
  const Scene scene = Scene::parse("scene = \"selftest\"\n", "self.toml");
  RunOptions opt;
  opt.out_dir = tmp / "out";
  opt.restart = tmp / "checkpoints" / "step_000100";
  EXPECT_THROW(execute_run(scene, opt), InputError);
  EXPECT_FALSE(std::filesystem::exists(opt.out_dir));
}

TEST(Run, OutputDirDefaultsToOutAndTheSceneName) {
  EXPECT_EQ(output_dir(Scene::parse("scene = \"selftest\"\n", "drivers/scenes/blob_2d.toml")),
            std::filesystem::path("out/blob_2d"));
  EXPECT_EQ(output_dir(Scene::parse("scene = \"selftest\"\n", "x.toml", {"output.dir=/tmp/y"})),
            std::filesystem::path("/tmp/y"));
}

}  // namespace
}  // namespace valveflow::driver
