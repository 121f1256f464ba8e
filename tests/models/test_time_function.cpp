// TimeFunction (models/TimeFunction.h): each kind gives its values, ramps hold their end values, a
// table reads like ramps and refuses bad rows naming the line, shifted and periodic act on the
// argument, and the cache does not return a stale value after a change of time.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "amr/Error.h"
#include "models/TimeFunction.h"

using namespace valveflow;
using namespace valveflow::models;

TEST(TimeFunction, EachKindGivesItsValues) {
  EXPECT_EQ(TimeFunction::constant(3.5)(17.0), 3.5);
  EXPECT_EQ(TimeFunction()(1.0), 0.0);
  const TimeFunction r = TimeFunction::ramps({0.0, 0.1, 0.3}, {0.0, 2.0, 1.0});
  EXPECT_DOUBLE_EQ(r(-1.0), 0.0);
  EXPECT_DOUBLE_EQ(r(0.05), 1.0);
  EXPECT_DOUBLE_EQ(r(0.2), 1.5);
  EXPECT_DOUBLE_EQ(r(0.3), 1.0);
  EXPECT_DOUBLE_EQ(r(5.0), 1.0);
  const TimeFunction s = TimeFunction::sine(1.0, 2.0, 0.5, 0.25);
  EXPECT_DOUBLE_EQ(s(0.1), 1.0 + 2.0 * std::sin(2 * M_PI * 0.1 / 0.5 + 0.25));
  const TimeFunction f = TimeFunction::formula([](double t) { return t * t; }, "t^2");
  EXPECT_DOUBLE_EQ(f(3.0), 9.0);
  EXPECT_DOUBLE_EQ(f(4.0), 16.0);  // not the cached 9
  EXPECT_EQ(f.describe(), "t^2");
}

TEST(TimeFunction, ShiftedAndPeriodicActOnTheArgument) {
  const TimeFunction r = TimeFunction::ramps({0.0, 1.0}, {0.0, 1.0});
  EXPECT_DOUBLE_EQ(r.shifted(0.5)(0.75), 0.25);
  const TimeFunction p = r.periodic(2.0).shifted(0.5);
  EXPECT_DOUBLE_EQ(p(0.75), 0.25);
  EXPECT_NEAR(p(2.75), 0.25, 1e-14);
  EXPECT_NEAR(p(4.5 + 0.1), 0.1, 1e-14);
  EXPECT_DOUBLE_EQ(p(0.5 - 0.25), 1.0);  // t − t0 = −0.25 wraps to 1.75: past the ramp's end
  EXPECT_EQ(p.describe(), "ramps of 2 points, shifted by 0.5 s, every 2 s");
  EXPECT_THROW(r.periodic(0.0), InputError);
  EXPECT_EQ(wrap(-0.25, 2.0), 1.75);
  EXPECT_EQ(wrap(4.0, 2.0), 0.0);
}

TEST(TimeFunction, RampsRefuseWhatIsNotAFunction) {
  EXPECT_THROW(TimeFunction::ramps({0.0, 1.0}, {1.0}), InputError);
  EXPECT_THROW(TimeFunction::ramps({}, {}), InputError);
  EXPECT_THROW(TimeFunction::ramps({0.0, 0.0}, {1.0, 2.0}), InputError);
  EXPECT_THROW(TimeFunction::ramps({0.0, NAN}, {1.0, 2.0}), InputError);
  EXPECT_THROW(TimeFunction::sine(0, 1, -1), InputError);
  try {
    TimeFunction::ramps({0.0, 0.2, 0.1}, {0, 0, 0}, "boundary.x_lo.flow_rate");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("boundary.x_lo.flow_rate"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("point 2"), std::string::npos) << e.what();
  }
}

TEST(TimeFunction, ATableReadsLikeRampsAndNamesTheLineOfABadRow) {
  const auto dir = std::filesystem::temp_directory_path() / "valveflow_test_time_function";
  std::filesystem::create_directories(dir);
  const auto good = dir / "good.csv", bad = dir / "bad.csv", back = dir / "back.csv";
  std::ofstream(good) << "t,Q\n# a comment\n0,0\n\n0.1, 2\n0.3 1\n";
  std::ofstream(bad) << "t,Q\n0,0\n0.1,two\n";
  std::ofstream(back) << "0,0\n0.2,1\n0.1,2\n";
  const TimeFunction t = TimeFunction::table(good, "boundary.x_lo.table");
  EXPECT_DOUBLE_EQ(t(0.2), 1.5);
  EXPECT_EQ(t.ramp_times().size(), 3u);
  EXPECT_EQ(t.describe(), "table good.csv");
  const auto message = [&](const std::filesystem::path& f) {
    try {
      TimeFunction::table(f, "key.k");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(bad).find("line 3"), std::string::npos) << message(bad);
  EXPECT_NE(message(back).find("line 3"), std::string::npos) << message(back);
  EXPECT_NE(message(dir / "none.csv").find("key.k"), std::string::npos);
  std::filesystem::remove_all(dir);
}
