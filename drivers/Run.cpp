#include "drivers/Run.h"

#include <algorithm>
#include <csignal>
#include <fstream>
#include <regex>
#include <sstream>

#include <fmt/format.h>

#include "amr/Checkpoint.h"
#include "amr/Error.h"
#include "drivers/Scene.h"

namespace valveflow::driver {

const RunnerInfo* find_runner(std::string_view name) {
  for (const auto& r : runners())
    if (r.name == name) return &r;
  return nullptr;
}

std::filesystem::path output_dir(const Scene& scene) {
  const std::string& dir = scene.get_string("output.dir");
  if (!dir.empty()) return dir;
  return std::filesystem::path("out") / std::filesystem::path(scene.source()).stem();
}

namespace fs = std::filesystem;

namespace {
// What a run writes into its directory (Run.h); only these are removed or cut.
const std::vector<std::string> kRunOutputs = {"scene.toml",
                                              "summary.json",
                                              "log.txt",
                                              "timeseries.csv",
                                              "checkpoints",
                                              "viz",
                                              "probes",
                                              "probe_u_vertical.csv",
                                              "probe_v_horizontal.csv",
                                              "structures",
                                              "records"};

// Keeps the header and the rows of a CSV file whose first number is at most `last`.
void cut_rows(const fs::path& file, double last) {
  if (!fs::exists(file)) return;
  std::ifstream in(file);
  std::string line, kept;
  bool header = true;
  while (std::getline(in, line)) {
    if (!header) {
      const double first = std::strtod(line.c_str(), nullptr);
      if (first > last) continue;
    }
    header = false;
    kept += line + "\n";
  }
  in.close();
  write_file_atomically(file, kept);
}

// Removes the files in `dir` whose name matches `pattern` with a first group (a number) above `last`.
void remove_after(const fs::path& dir, const std::regex& pattern, double last) {
  if (!fs::is_directory(dir)) return;
  std::vector<fs::path> doomed;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, m, pattern) && std::strtod(m[1].str().c_str(), nullptr) > last)
      doomed.push_back(e.path());
  }
  for (const auto& p : doomed) fs::remove(p);
}
}  // namespace

std::optional<fs::path> newest_good_checkpoint(const fs::path& out_dir, Comm comm,
                                               std::vector<std::string>* skipped) {
  std::string found, passed;
  if (comm.rank() == 0) {
    std::vector<fs::path> chk;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out_dir / "checkpoints", ec)) {
      const std::string n = e.path().filename().string();
      if (n.rfind("chk_", 0) == 0 && e.path().extension() == ".h5") chk.push_back(e.path());
    }
    std::sort(chk.begin(), chk.end());  // chk_<step, zero-padded>.h5: by step
    for (auto it = chk.rbegin(); it != chk.rend() && found.empty(); ++it) {
      try {
        amr::CheckpointReader<2>::dimension_of(it->string());  // format, version, complete
        found = it->string();
      } catch (const std::exception& e) {
        passed += std::string(passed.empty() ? "" : "\n") + e.what();
      }
    }
  }
  // Rank 0's answer to every rank: its length, then its characters.
  for (std::string* s : {&found, &passed}) {
    int n = static_cast<int>(s->size());
    MPI_Bcast(&n, 1, MPI_INT, 0, comm.get());
    s->resize(static_cast<std::size_t>(n));
    MPI_Bcast(s->data(), n, MPI_CHAR, 0, comm.get());
  }
  if (skipped && !passed.empty()) {
    std::istringstream in(passed);
    for (std::string line; std::getline(in, line);) skipped->push_back(line);
  }
  if (found.empty()) return std::nullopt;
  return fs::path(found);
}

std::vector<std::string> run_outputs_in(const fs::path& dir) {
  std::vector<std::string> found;
  if (!fs::is_directory(dir)) return found;
  for (const auto& name : kRunOutputs)
    if (fs::exists(dir / name)) found.push_back(name);
  return found;
}

RunContext::RunContext(const Scene& scene, RunOptions options, Comm comm)
    : options_(std::move(options)),
      comm_(comm),
      progress_(scene.get_double("output.progress_interval"), scene.get_double("time.start"),
                scene.get_double("time.end"), scene.get_int("time.max_steps"), comm.rank() == 0),
      start_(std::chrono::steady_clock::now()),
      scene_toml_(scene.to_toml()) {}

void RunContext::set_restart_point(std::int64_t step, double t) { restart_point_ = {step, t}; }

void RunContext::open_outputs() {
  if (outputs_open_) return;
  outputs_open_ = true;
  std::string failure;
  if (is_root()) {
    try {
      const fs::path& dir = options_.out_dir;
      std::error_code ec;
      fs::create_directories(dir, ec);
      if (ec) throw Error(fmt::format("cannot create output directory {}: {}", dir.string(), ec.message()));
      if (!options_.restart && options_.force)
        for (const auto& name : run_outputs_in(dir)) fs::remove_all(dir / name);
      if (options_.restart && restart_point_) {
        // Continue the history of the run in DIR from the restart point: what came after it goes.
        const auto [step, t] = *restart_point_;
        const double s = static_cast<double>(step);
        cut_rows(dir / "timeseries.csv", s);
        cut_rows(dir / "probes" / "points.csv", t);
        remove_after(dir / "probes", std::regex(R"(line_\d+_t(.*)\.csv)"), t);
        remove_after(checkpoint_dir(), std::regex(R"(chk_(\d+)\.h5)"), s);
        remove_after(dir / "viz", std::regex(R"(.*_(\d{8})\.(hdf|xmf|h5))"), s);
        cut_rows(dir / "viz" / "index.csv", s);
        if (fs::is_directory(dir / "records"))
          for (const auto& f : fs::directory_iterator(dir / "records"))
            if (f.path().extension() == ".csv") cut_rows(f.path(), s);
        fs::remove(dir / "summary.json");
      }
      write_file_atomically(dir / "scene.toml", scene_toml_);
      log_.open(dir / "log.txt", true);
    } catch (const std::exception& e) {
      failure = e.what();
    }
  } else {
    log_.open(options_.out_dir / "log.txt", false);
  }
  if (comm_.any(!failure.empty()))
    throw Error(failure.empty() ? std::string("rank 0 could not open the output directory") : failure);
}

TimeSeries& RunContext::open_timeseries(std::vector<std::string> bookkeeping,
                                        std::vector<std::string> instruments) {
  open_outputs();
  timeseries_.open(options_.out_dir / "timeseries.csv", std::move(bookkeeping), std::move(instruments),
                   is_root(), options_.restart.has_value());
  return timeseries_;
}

namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void request_stop(int) { g_stop = 1; }

// SIGINT, SIGTERM and SIGUSR1 set a flag for the duration of a run instead of killing the process.
// SIGUSR1 is the one Open MPI's mpiexec forwards to every rank (it answers SIGINT and SIGTERM by
// terminating the ranks itself and exiting 1): `kill -USR1 <mpiexec>` stops a parallel run with
// exit code 3 (docs/cluster.md).
class StopSignals {
 public:
  StopSignals() {
    g_stop = 0;
    old_int_ = std::signal(SIGINT, request_stop);
    old_term_ = std::signal(SIGTERM, request_stop);
    old_usr1_ = std::signal(SIGUSR1, request_stop);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
    std::signal(SIGUSR1, old_usr1_);
  }

 private:
  void (*old_int_)(int) = SIG_DFL;
  void (*old_term_)(int) = SIG_DFL;
  void (*old_usr1_)(int) = SIG_DFL;
};
}  // namespace

bool RunContext::stop_requested() {
  if (comm_.any(g_stop != 0)) interrupted_ = true;
  return interrupted_;
}

double RunContext::wall_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void check_run_options(const RunOptions& options, Comm comm) {
  // Rank 0 looks at the file system and decides for every rank: another rank looking for itself
  // might see the outputs rank 0 has begun to write.
  std::string refusal;
  if (comm.rank() == 0) {
    if (options.restart && !std::filesystem::exists(*options.restart)) {
      refusal = fmt::format("--restart {}: no such checkpoint (checkpoints are under DIR/checkpoints/)",
                            options.restart->string());
    } else if (std::filesystem::exists(options.out_dir) && !std::filesystem::is_directory(options.out_dir)) {
      refusal = fmt::format("output directory {} exists and is not a directory; choose another with --out",
                            options.out_dir.string());
    } else if (const auto earlier = run_outputs_in(options.out_dir);
               !options.restart && !options.force && !earlier.empty()) {
      std::string names;
      for (const auto& n : earlier) names += (names.empty() ? "" : ", ") + n;
      refusal = fmt::format(
          "output directory {} holds an earlier run ({}): choose another with --out, or add --force to "
          "replace it",
          options.out_dir.string(), names);
    }
  }
  if (comm.any(!refusal.empty()))
    throw InputError(refusal.empty() ? std::string("the run options were refused on rank 0") : refusal);
}

bool execute_run(const Scene& scene, const RunOptions& options, Comm comm) {
  check_run_options(options, comm);
  const RunnerInfo* info = find_runner(scene.kind());
  if (!info || !info->make)
    throw Error(fmt::format("no runner registered for scene kind '{}'", scene.kind()));

  RunContext ctx(scene, options, comm);
  const StopSignals signals;
  ctx.log()("valveflow run: scene {} (kind {}), dim {}, {} ranks", scene.source(), scene.kind(), scene.dim(),
            comm.size());
  if (options.restart) ctx.log()("restarting from {}", options.restart->string());
  Summary& s = ctx.summary();
  s.set_string("scene", scene.kind());
  // A run that ends early says why in its summary, with the last checkpoint it wrote.
  const auto ended = [&](const char* status, const std::exception& e) {
    s.set_wall_s(comm.max(ctx.wall_s()));
    s.set_string("status", status);
    s.set_string("error", e.what());
    if (!ctx.last_checkpoint().empty()) s.set_string("last_checkpoint", ctx.last_checkpoint().string());
    if (comm.rank() == 0) write_file_atomically(options.out_dir / "summary.json", s.json(false));
  };
  try {
    info->make()->run(scene, ctx);
  } catch (const InputError& e) {
    // Before the outputs were opened nothing was written, and nothing is.
    if (ctx.outputs_open()) {
      ctx.log()("run refused: {}", e.what());
      ended("refused", e);
    }
    throw;
  } catch (const std::exception& e) {
    ctx.open_outputs();
    ctx.log()("run failed: {}", e.what());
    ended("failed", e);
    throw;
  }
  ctx.open_outputs();
  s.set_wall_s(comm.max(ctx.wall_s()));
  // The last time-series values of every instrument the runner did not set itself.
  for (const auto& [name, v] : ctx.timeseries().last_instruments())
    if (!s.has_instrument(name)) s.set_instrument(name, v);
  s.set_string("status", ctx.interrupted() ? "interrupted" : "finished");
  if (!ctx.last_checkpoint().empty()) s.set_string("last_checkpoint", ctx.last_checkpoint().string());
  const std::string json = s.json();  // on every rank, so a missing field fails them all alike
  if (comm.rank() == 0) write_file_atomically(options.out_dir / "summary.json", json);
  ctx.log()("run {} after {:.3f} s", ctx.interrupted() ? "interrupted" : "finished", ctx.wall_s());
  return !ctx.interrupted();
}

}  // namespace valveflow::driver
