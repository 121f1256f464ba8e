// The run framework: a SceneRunner per scene kind, registered by name in the table of Runners.cpp,
// and the RunContext a runner writes its outputs through. execute_run() checks the options, runs the
// runner and writes DIR/summary.json.
//
// Outputs in DIR: scene.toml (the resolved scene), log.txt, timeseries.csv, summary.json,
// checkpoints/, viz/, probes/ (docs/cli.md). Nothing is written until the runner has accepted its
// input: RunContext::open_outputs() creates DIR and writes scene.toml and the log held so far, and the
// first output (time series, checkpoint, probes, viz) calls it. A run refused before that (bad input,
// a checkpoint that does not fit) leaves DIR as it was.
//
// The directory of an earlier run: a new run into it is refused unless RunOptions::force, which
// removes the earlier run's outputs first. A restart into it continues that run's history: the rows of
// timeseries.csv after the checkpoint's step, the probe rows after its time, and the checkpoints and
// viz files of later steps are removed (they belong to the run that is being replaced).
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "amr/Comm.h"
#include "drivers/Log.h"
#include "drivers/Progress.h"
#include "drivers/SceneKeys.h"
#include "drivers/Summary.h"
#include "drivers/TimeSeries.h"

namespace valveflow::driver {

class Scene;
class RunContext;

class SceneRunner {
 public:
  virtual ~SceneRunner() = default;
  // Sets up the scene (or reads ctx.restart()), advances it to time.end or time.max_steps, records
  // the time series and fills ctx.summary(): dim, levels, cells, steps, t_end, state_digest at least.
  // Throws InputError for input that turns out wrong, Error for a failed run.
  virtual void run(const Scene& scene, RunContext& ctx) = 0;
};

// One entry of the table of scene kinds.
struct RunnerInfo {
  std::string name;                          // the value of the `scene` key
  std::string doc;                           // a paragraph for docs/scenes.md
  std::vector<KeyDecl> keys;                 // the kind's own keys, e.g. blob.radius
  void (*validate)(const Scene&) = nullptr;  // checks across keys; throws InputError
  std::vector<std::string> probe_fields;     // names probes.fields may take (drivers/Probes.h)
  bool boundary_keys = false;                // takes its boundaries from the boundary.* keys
  std::unique_ptr<SceneRunner> (*make)() = nullptr;
};

const std::vector<RunnerInfo>& runners();
const RunnerInfo* find_runner(std::string_view name);

struct RunOptions {
  std::filesystem::path out_dir;
  std::optional<std::filesystem::path> restart;  // a checkpoint to continue from
  bool force = false;                            // replace the outputs of an earlier run in out_dir
};

// The newest checkpoint of out_dir/checkpoints/chk_<step>.h5 that is complete and readable (rank 0
// looks, every rank gets its answer), or none; `skipped` gets the newer ones passed over, with why.
std::optional<std::filesystem::path> newest_good_checkpoint(const std::filesystem::path& out_dir, Comm comm,
                                                            std::vector<std::string>* skipped = nullptr);

// The outputs of an earlier run that `dir` holds (names of the entries, empty when none).
std::vector<std::string> run_outputs_in(const std::filesystem::path& dir);

// The output directory of a scene: output.dir, or out/<scene file name without extension>.
std::filesystem::path output_dir(const Scene& scene);

class RunContext {
 public:
  RunContext(const Scene& scene, RunOptions options, Comm comm);

  const std::filesystem::path& out_dir() const { return options_.out_dir; }
  std::filesystem::path checkpoint_dir() const { return options_.out_dir / "checkpoints"; }
  const std::optional<std::filesystem::path>& restart() const { return options_.restart; }
  Comm comm() const { return comm_; }
  bool is_root() const { return comm_.rank() == 0; }

  // Creates DIR (replacing an earlier run's outputs with --force, or cutting its history after the
  // restart point), writes DIR/scene.toml and opens DIR/log.txt with the lines logged so far.
  // Collective; the second and later calls do nothing.
  void open_outputs();
  bool outputs_open() const { return outputs_open_; }
  // The step and time a restart continues from (set by the runner once it has read the checkpoint,
  // before open_outputs()).
  void set_restart_point(std::int64_t step, double t);
  // The last checkpoint this run wrote (empty before the first).
  void set_last_checkpoint(std::filesystem::path p) { last_checkpoint_ = std::move(p); }
  const std::filesystem::path& last_checkpoint() const { return last_checkpoint_; }

  // Opens DIR/timeseries.csv with these columns (appending to it when restarting).
  TimeSeries& open_timeseries(std::vector<std::string> bookkeeping, std::vector<std::string> instruments);
  TimeSeries& timeseries() { return timeseries_; }
  Summary& summary() { return summary_; }
  Progress& progress() { return progress_; }
  Log& log() { return log_; }
  double wall_s() const;
  // True once SIGINT, SIGTERM or SIGUSR1 reached any rank (collective: every rank calls it at the same point of
  // its loop). A runner that sees it writes a checkpoint and returns; the run then ends with exit
  // code 3 and summary.json says "status": "interrupted".
  bool stop_requested();
  bool interrupted() const { return interrupted_; }

 private:
  RunOptions options_;
  Comm comm_;
  TimeSeries timeseries_;
  Summary summary_;
  Progress progress_;
  Log log_;
  std::chrono::steady_clock::time_point start_;
  bool interrupted_ = false;
  bool outputs_open_ = false;
  std::string scene_toml_;
  std::optional<std::pair<std::int64_t, double>> restart_point_;
  std::filesystem::path last_checkpoint_;
};

// Checks the options: the restart exists, DIR is not a file, and DIR holds no earlier run unless this
// is a restart or options.force. InputError otherwise (nothing written). Collective: rank 0 decides.
void check_run_options(const RunOptions& options, Comm comm = Comm());
// Runs the scene. Returns false when the run was interrupted (SIGINT/SIGTERM/SIGUSR1) and stopped early after a
// checkpoint. A run that fails (an Error) writes summary.json with "status": "failed", the error and
// its last checkpoint, then rethrows; an InputError before the outputs were opened writes nothing.
bool execute_run(const Scene& scene, const RunOptions& options, Comm comm = Comm());

}  // namespace valveflow::driver
