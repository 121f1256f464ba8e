// `valveflow study`: splitting --vary lists, the plan (cartesian product, keys varied together, finest
// spacing, validation before anything is written), the orders, reading summary.json back, and whole studies
// through the executable — the demo_blob refinement table against a direct computation from its summaries,
// failed runs, bad input and runs under mpiexec.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

#include "amr/Error.h"
#include "drivers/Json.h"
#include "drivers/Study.h"
#include "drivers/StudyTable.h"
#include "drivers/Summary.h"
#include "tests/drivers/TempDir.h"

namespace valveflow::driver {
namespace {

const std::string demo_scene = VALVEFLOW_SOURCE_DIR "/drivers/scenes/demo_blob_2d.toml";

// Runs `valveflow args` with stdout and stderr into files of tmp; returns the exit code.
int valveflow(const testing::TempDir& tmp, const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " " VALVEFLOW_BINARY_DIR "/valveflow " + args + " > " +
                          (tmp / "stdout").string() + " 2> " + (tmp / "stderr").string();
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// A CSV file without quoted fields (what a study of numeric keys writes): rows of fields.
std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(testing::read_file(file));
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::size_t start = 0;
    for (std::size_t c = line.find(','); c != std::string::npos; c = line.find(',', start = c + 1))
      f.push_back(line.substr(start, c - start));
    f.push_back(line.substr(start));
    rows.push_back(std::move(f));
  }
  return rows;
}

std::size_t column(const std::vector<std::string>& head, const std::string& name) {
  const auto it = std::find(head.begin(), head.end(), name);
  EXPECT_NE(it, head.end()) << name;
  return static_cast<std::size_t>(it - head.begin());
}

TEST(StudyOrders, ObservedAndFittedOrdersRecoverAPowerLaw) {
  const std::vector<double> h = {1.0 / 16, 1.0 / 32, 1.0 / 64, 1.0 / 128};
  std::vector<double> e;
  for (double x : h) e.push_back(3.0 * std::pow(x, 1.7));
  for (std::size_t i = 0; i + 1 < h.size(); ++i)
    EXPECT_NEAR(observed_order(e[i], e[i + 1], h[i], h[i + 1]), 1.7, 1e-12);
  EXPECT_NEAR(fitted_order(h, e), 1.7, 1e-12);
  // Noise of ±10 % about the power law moves the fit by less than log(1.1^2)/log(8) = 0.09.
  std::vector<double> noisy = e;
  noisy[0] *= 1.1, noisy[1] /= 1.1, noisy[2] *= 1.1, noisy[3] /= 1.1;
  EXPECT_NEAR(fitted_order(h, noisy), 1.7, 0.1);
  EXPECT_TRUE(std::isnan(observed_order(1e-3, 1e-4, 0.1, 0.1)));  // same spacing
  EXPECT_TRUE(std::isnan(observed_order(0.0, 1e-4, 0.1, 0.05)));  // exact run: no order
  EXPECT_TRUE(std::isnan(fitted_order({0.1}, {1e-3})));
  EXPECT_TRUE(std::isnan(fitted_order({0.1, 0.1}, {1e-3, 2e-3})));
}

TEST(StudyVary, SplitsValuesAtCommasOutsideBracketsAndQuotes) {
  EXPECT_EQ(split_values("32, 64,128", "t"), (std::vector<std::string>{"32", "64", "128"}));
  EXPECT_EQ(split_values("[1,1],[2, 1]", "t"), (std::vector<std::string>{"[1,1]", "[2, 1]"}));
  EXPECT_EQ(split_values("\"a,b\",c", "t"), (std::vector<std::string>{"\"a,b\"", "c"}));
  EXPECT_THROW(split_values("32,,64", "t"), InputError);
  EXPECT_THROW(split_values("", "t"), InputError);
  EXPECT_EQ(parse_vary("amr.levels=1,2").values.size(), 2u);
  EXPECT_THROW(parse_vary("grid.nn=1,2"), InputError);
  EXPECT_THROW(parse_vary("output.dir=a,b"), InputError);
  EXPECT_THROW(parse_vary("grid.n"), InputError);
}

TEST(StudyPlan, RunFoldersOfATableInstanceKeyDropTheBrackets) {
  testing::TempDir tmp;
  StudyOptions o;
  o.scene_file = std::filesystem::path(VALVEFLOW_SOURCE_DIR) / "drivers/scenes/aortic_valve_2d.toml";
  o.vary = {"structure[2].stretch_stiffness=1e6,2e6"};
  o.out_dir = tmp / "study";
  const StudyPlan plan = plan_study(o);
  ASSERT_EQ(plan.points.size(), 2u);
  EXPECT_EQ(plan.points[0].name, "structure2.stretch_stiffness=1e6");
  EXPECT_EQ(plan.points[1].overrides, (std::vector<std::string>{"structure[2].stretch_stiffness=2e6"}));
}

TEST(StudyPlan, ProductRunsLastKeyFastestWithTheFinestSpacingAndWritesNothing) {
  testing::TempDir tmp;
  StudyOptions o;
  o.scene_file = demo_scene;
  o.vary = {"amr.levels=1,2", "grid.n=16,32"};
  o.sets = {"amr.ratio=4"};
  o.out_dir = tmp / "study";
  o.ranks = 2;
  o.jobs = 3;
  const StudyPlan plan = plan_study(o);
  ASSERT_EQ(plan.points.size(), 4u);
  EXPECT_EQ(plan.points[1].name, "amr.levels=1,grid.n=32");
  EXPECT_EQ(plan.points[2].values, (std::vector<std::string>{"2", "16"}));
  EXPECT_EQ(plan.points[2].overrides, (std::vector<std::string>{"amr.ratio=4", "amr.levels=2", "grid.n=16"}));
  // h = extent / (grid.n · ratio^(levels − 1)) on the unit square.
  const double h[] = {1.0 / 16, 1.0 / 32, 1.0 / 64, 1.0 / 128};
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(plan.points[i].h, h[i]);
  EXPECT_EQ(plan.jobs, 3);
  EXPECT_FALSE(std::filesystem::exists(o.out_dir));
  o.vary = {"grid.n=16", "grid.n=32"};
  EXPECT_THROW(plan_study(o), InputError);  // the same key twice
  o.vary = {"grid.n=16,1.5"};
  EXPECT_THROW(plan_study(o), InputError);  // not an integer
  o.vary = {"grid.n=16,17"};
  o.sets = {"domain.hi=[2,1]"};
  EXPECT_THROW(plan_study(o), InputError);  // 8.5 cells along y: valid alone, not with this domain
  EXPECT_FALSE(std::filesystem::exists(o.out_dir));
}

TEST(StudyPlan, KeysVariedTogetherMakeOneAxisOfTiedValues) {
  testing::TempDir tmp;
  StudyOptions o;
  o.scene_file = demo_scene;
  // A series of two scenes (uniform, then 2 levels of ratio 4) times two base grids: 4 runs, not 8.
  o.vary = {"amr.levels=1,2;amr.ratio=2,4", "grid.n=16,32"};
  o.out_dir = tmp / "study";
  const StudyPlan plan = plan_study(o);
  ASSERT_EQ(plan.points.size(), 4u);
  EXPECT_EQ(plan.points[3].name, "amr.levels=2,amr.ratio=4,grid.n=32");
  EXPECT_EQ(plan.points[2].values, (std::vector<std::string>{"2", "4", "16"}));
  EXPECT_EQ(plan.points[1].overrides, (std::vector<std::string>{"amr.levels=1", "amr.ratio=2", "grid.n=32"}));
  const double h[] = {1.0 / 16, 1.0 / 32, 1.0 / 64, 1.0 / 128};
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(plan.points[i].h, h[i]);
  // Brackets keep their ';' and ',' (the split is outside them).
  const StudyAxis a = parse_vary("amr.levels=1,2;amr.refine_boxes=[],[1,0.25,0.25,0.75,0.75]");
  ASSERT_EQ(a.with.size(), 1u);
  EXPECT_EQ(a.with[0].values, (std::vector<std::string>{"[]", "[1,0.25,0.25,0.75,0.75]"}));
  EXPECT_THROW(parse_vary("amr.levels=1,2;amr.ratio=2"), InputError);     // 2 values against 1
  EXPECT_THROW(parse_vary("amr.levels=1,2;amr.ratioo=2,4"), InputError);  // unknown tied key
  o.vary = {"grid.n=16,32", "amr.levels=1,2;amr.ratio=2,4"};
  EXPECT_THROW(plan_study(o), InputError);  // tied keys on the last axis would split the order groups
  o.vary = {"amr.levels=1,2;grid.n=16,32", "grid.n=8"};
  EXPECT_THROW(plan_study(o), InputError);  // grid.n varied twice
  EXPECT_FALSE(std::filesystem::exists(o.out_dir));
}

TEST(StudyJson, ReadsBackWhatSummaryWrites) {
  Summary s;
  s.set_dim(2);
  s.set_levels(2);
  s.set_cells(6400);
  s.set_steps(57);
  s.set_t_end(0.05);
  s.set_wall_s(0.25);
  s.set_error("phi", {1.25e-4, 2.5e-4, 1.0 / 3.0});
  s.set_string("note", "tab\there \"quoted\"");
  s.set_state_digest("c8f5be1fe768ecc6");
  const Json j = Json::parse(s.json());
  EXPECT_EQ(j.find("cells")->number(), 6400);
  EXPECT_EQ(j.find("errors")->find("phi")->find("max")->number(), 1.0 / 3.0);  // round trip, bit for bit
  EXPECT_EQ(j.find("note")->string(), "tab\there \"quoted\"");
  EXPECT_EQ(j.find("max_div_u"), nullptr);
  EXPECT_THROW(Json::parse("{\"a\": 1,}"), Error);
  EXPECT_THROW(Json::parse("{\"a\": nan}"), Error);
  EXPECT_THROW(Json::parse("[1, 2] x"), Error);
  EXPECT_TRUE(Json::parse(" [null, true, -1.5e3, {}] ").array()[0].is_null());
}

TEST(StudyCommand, DemoBlobTableHasOneRowPerValueAndTheOrdersOfItsSummaries) {
  testing::TempDir tmp;
  const auto dir = tmp / "study";
  ASSERT_EQ(valveflow(tmp, "study " + demo_scene +
                               " --vary grid.n=16,32,64 --set time.end=0.05 --set output.viz_interval=0 "
                               "--set output.progress_interval=0 --out " +
                               dir.string()),
            0)
      << testing::read_file(tmp / "stderr");
  const auto rows = read_csv(dir / "study.csv");
  ASSERT_EQ(rows.size(), 5u);  // header, three runs, the fit
  const auto& head = rows[0];
  for (const auto& r : rows) EXPECT_EQ(r.size(), head.size());
  EXPECT_EQ(head[0], "grid.n");
  const std::size_t st = column(head, "status"), hc = column(head, "h"), cells = column(head, "cells");
  const char* norms[] = {"L1", "L2", "max"};
  const int n[] = {16, 32, 64};
  std::vector<Json> summaries;
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(rows[1 + i][0], std::to_string(n[i]));
    EXPECT_EQ(rows[1 + i][st], "ok");
    summaries.push_back(Json::load(dir / ("grid.n=" + std::to_string(n[i])) / "summary.json"));
    EXPECT_EQ(std::stod(rows[1 + i][cells]), summaries.back().find("cells")->number());
    EXPECT_DOUBLE_EQ(std::stod(rows[1 + i][hc]), 1.0 / (2 * n[i]));  // two levels, ratio 2
  }
  EXPECT_EQ(rows[4][st], "fit");
  for (const char* norm : norms) {
    const std::size_t ec = column(head, std::string("errors.phi.") + norm);
    const std::size_t oc = column(head, std::string("order.phi.") + norm);
    std::vector<double> e, h;
    for (int i = 0; i < 3; ++i) {
      e.push_back(summaries[i].find("errors")->find("phi")->find(norm)->number());
      h.push_back(1.0 / (2 * n[i]));
      EXPECT_EQ(std::stod(rows[1 + i][ec]), e.back());
    }
    EXPECT_TRUE(rows[1][oc].empty());
    for (int i = 1; i < 3; ++i) {
      const double direct = std::log(e[i - 1] / e[i]) / std::log(2.0);
      EXPECT_NEAR(std::stod(rows[1 + i][oc]), direct, 1e-12) << norm;
    }
    // The least-squares slope over three equally spaced log h is (log e_0 − log e_2) / (2 log 2).
    EXPECT_NEAR(std::stod(rows[4][oc]), std::log(e[0] / e[2]) / (2 * std::log(2.0)), 1e-12) << norm;
    // Between first and second order: a C¹ blob and a minmod-limited scheme (docs/verification.md).
    EXPECT_GT(std::stod(rows[4][oc]), 1.0) << norm;
    EXPECT_LT(std::stod(rows[4][oc]), 2.0) << norm;
  }
  // Python's csv module reads the same table.
  const std::string check =
      "python3 -c 'import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); "
      "assert [x[\"grid.n\"] for x in r] == [\"16\",\"32\",\"64\",\"\"]; "
      "assert float(r[3][\"order.phi.L2\"]) > 1' " +
      (dir / "study.csv").string();
  EXPECT_EQ(std::system(check.c_str()), 0);
  const std::string md = testing::read_file(dir / "study.md");
  EXPECT_NE(md.find("| 16 → 32 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 32 | ok | 1/64 |"), std::string::npos) << md;
  if (std::system("python3 -c 'import matplotlib' 2> /dev/null") == 0) {
    EXPECT_TRUE(std::filesystem::exists(dir / "work_precision.png")) << testing::read_file(dir / "plot.log");
  }
}

TEST(StudyCommand, BadKeyOrValueExitsTwoAndWritesNothing) {
  testing::TempDir tmp;
  const std::string out = " --out " + (tmp / "study").string();
  EXPECT_EQ(valveflow(tmp, "study " + demo_scene + " --vary grid.nn=16,32" + out), 2);
  EXPECT_NE(testing::read_file(tmp / "stderr")
                .find("--vary grid.nn=16,32: unknown key 'grid.nn' (did you mean 'grid.n'?)"),
            std::string::npos)
      << testing::read_file(tmp / "stderr");
  EXPECT_EQ(valveflow(tmp, "study " + demo_scene + " --vary grid.n=16,abc" + out), 2);
  EXPECT_NE(testing::read_file(tmp / "stderr").find("value abc is not valid"), std::string::npos);
  EXPECT_NE(testing::read_file(tmp / "stderr").find("must be an integer"), std::string::npos);
  EXPECT_EQ(valveflow(tmp, "study " + demo_scene + " --vary amr.levels=1,11" + out), 2);  // out of range
  EXPECT_EQ(valveflow(tmp, "study " + demo_scene + " --vary grid.n=16 --set time.cfl=2" + out), 2);
  EXPECT_EQ(valveflow(tmp, "study " + demo_scene + out), 2);  // no --vary
  EXPECT_EQ(valveflow(tmp, "study " + (tmp / "missing.toml").string() + " --vary grid.n=16" + out), 2);
  EXPECT_FALSE(std::filesystem::exists(tmp / "study"));
}

TEST(StudyCommand, FailedRunIsInTheTableAndExitsOneWhileTheOthersRun) {
  testing::TempDir tmp;
  const auto scene = tmp.write("self.toml", "scene = \"selftest\"\n");
  const auto dir = tmp / "study";
  // No python: the tables are still written, and one line says how to get the plot.
  EXPECT_EQ(valveflow(tmp,
                      "study " + scene.string() + " --vary selftest.fail=internal,none --jobs 1 --out " +
                          dir.string(),
                      "VALVEFLOW_PYTHON=/nonexistent/python3"),
            1);
  const auto rows = read_csv(dir / "study.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& r : rows) EXPECT_EQ(r.size(), rows[0].size());
  EXPECT_EQ(rows[1][1], "failed (exit 1)");
  EXPECT_EQ(rows[2][1], "ok");
  EXPECT_TRUE(std::filesystem::exists(dir / "selftest.fail=none" / "summary.json"));
  EXPECT_NE(testing::read_file(dir / "study.md").find("| internal | failed (exit 1) |"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "work_precision.png"));
  EXPECT_NE(testing::read_file(tmp / "stderr").find("`apt-get install python3-matplotlib`"),
            std::string::npos)
      << testing::read_file(tmp / "stderr");
}

// This test is an MPI singleton, whose environment would confuse the nested mpiexec: the study is
// started as from a shell, in a clean environment (as tests/drivers/test_demo_blob.cpp does).
TEST(StudyCommand, RanksRunEachRunUnderMpiexec) {
  testing::TempDir tmp;
  const auto scene = tmp.write("self.toml", "scene = \"selftest\"\n");
  const auto dir = tmp / "study";
  const std::string clean_env =
      "env -i PATH=/usr/local/bin:/usr/bin:/bin HOME=/tmp OMPI_ALLOW_RUN_AS_ROOT=1 "
      "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 VALVEFLOW_PYTHON=/nonexistent";
  EXPECT_EQ(
      valveflow(tmp, "study " + scene.string() + " --vary selftest.steps=2,3 --ranks 2 --out " + dir.string(),
                clean_env),
      0)
      << testing::read_file(tmp / "stderr") << testing::read_file(dir / "selftest.steps=2" / "run.log");
  for (const char* run : {"selftest.steps=2", "selftest.steps=3"})
    EXPECT_NE(testing::read_file(dir / run / "log.txt").find("dim 2, 2 ranks"), std::string::npos) << run;
}

}  // namespace
}  // namespace valveflow::driver
