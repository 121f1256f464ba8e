// Records with their own intervals (docs/cli.md, "Records"): a structure's columns
// (structure.record_interval) and the valve's (valve.record_interval) also go to
// DIR/records/NAME.csv every so many steps, with the values of timeseries.csv at those steps; the
// valve's volumes integrate every step whatever the files' intervals; a restart into the run's
// directory cuts the records at its step and continues them as the uninterrupted run wrote them.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "RunOutputs.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;
namespace fs = std::filesystem;
const std::string kScene = VALVEFLOW_SOURCE_DIR "/drivers/scenes/aortic_valve_2d.toml";
const std::string kShort = " --set output.progress_interval=0 --set time.end=0.01";  // 97 steps

std::string run(const fs::path& out, const std::string& sets) {
  EXPECT_EQ(run_quiet(valveflow_exe + " run " + kScene + kShort + " " + sets + " --out " + out.string()), 0)
      << sets;
  return slurp(out / "summary.json");
}
}  // namespace

TEST(Records, AStructuresAndTheValvesColumnsGoToTheirOwnFilesAtTheirOwnIntervals) {
  TempDir dir;
  run(dir / "a",
      "--set valve.record_interval=10 --set structure[2].record_interval=25 "
      "--set output.timeseries_interval=5");
  const Table ts = read_csv(dir / "a" / "timeseries.csv");
  const Table valve = read_csv(dir / "a" / "records" / "valve.csv");
  const Table leaflet = read_csv(dir / "a" / "records" / "structure_leaflet_upper.csv");
  EXPECT_FALSE(fs::exists(dir / "a" / "records" / "structure_wall_upper.csv"));  // its interval is 0
  ASSERT_EQ(valve.names, (std::vector<std::string>{"step", "t", "dt", "valve_flow_rate", "valve_volume",
                                                   "valve_p_upstream", "valve_p_downstream"}));
  EXPECT_EQ(valve.column("step"), (std::vector<double>{10, 20, 30, 40, 50, 60, 70, 80, 90}));
  EXPECT_EQ(leaflet.column("step"), (std::vector<double>{25, 50, 75}));
  EXPECT_EQ(leaflet.names.size(), 3 + 7u);  // centroid (2), energy, two families' stretch min, max
  // The same values as the time series' rows of those steps (every 5th step there).
  const auto ts_step = ts.column("step");
  for (const auto* rec : {&valve, &leaflet})
    for (std::size_t r = 0; r < rec->rows.size(); ++r) {
      const double step = rec->rows[r][0];
      const auto at = std::find(ts_step.begin(), ts_step.end(), step);
      ASSERT_NE(at, ts_step.end()) << step;
      const std::size_t tr = static_cast<std::size_t>(at - ts_step.begin());
      for (std::size_t c = 1; c < rec->names.size(); ++c)
        EXPECT_EQ(rec->rows[r][c], ts.column(rec->names[c])[tr]) << rec->names[c] << " at step " << step;
    }
}

TEST(Records, TheValvesVolumesIntegrateEveryStepWhateverTheIntervals) {
  TempDir dir;
  const std::string every = run(dir / "every", "");
  const std::string sparse = run(dir / "sparse", "--set output.timeseries_interval=7");
  for (const char* k : {"valve.forward_volume", "valve.regurgitant_volume", "valve.peak_flow_rate",
                        "valve.closed_time", "valve.peak_upstream_pressure"})
    EXPECT_EQ(json_number(sparse, k), json_number(every, k)) << k;
  EXPECT_GT(json_number(every, "valve.regurgitant_volume"), 0.0);
}

TEST(Records, ARestartIntoTheRunsDirectoryContinuesItsRecordsAsTheUninterruptedRun) {
  TempDir dir;
  const std::string sets = "--set valve.record_interval=3 --set output.checkpoint_interval=40";
  run(dir / "whole", sets);
  run(dir / "cut", sets);
  // From step 40 of the same run, into its directory: the rows after step 40 are cut, then rewritten.
  ASSERT_EQ(
      run_quiet(valveflow_exe + " run " + kScene + kShort + " " + sets + " --out " + (dir / "cut").string() +
                " --restart " + (dir / "cut" / "checkpoints" / "chk_00000040.h5").string()),
      0);
  EXPECT_EQ(slurp(dir / "cut" / "records" / "valve.csv"), slurp(dir / "whole" / "records" / "valve.csv"));
  EXPECT_EQ(read_csv(dir / "cut" / "records" / "valve.csv").column("step").size(), 32u);  // 3, 6, …, 96
}
