#include "drivers/Run.h"

#include <csignal>

#include <fmt/format.h>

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

RunContext::RunContext(const Scene& scene, RunOptions options, Comm comm)
    : options_(std::move(options)),
      comm_(comm),
      progress_(scene.get_double("output.progress_interval"), scene.get_double("time.end"),
                scene.get_int("time.max_steps"), comm.rank() == 0),
      start_(std::chrono::steady_clock::now()) {
  log_.open(options_.out_dir / "log.txt", is_root());
}

TimeSeries& RunContext::open_timeseries(std::vector<std::string> bookkeeping,
                                        std::vector<std::string> instruments) {
  timeseries_.open(options_.out_dir / "timeseries.csv", std::move(bookkeeping), std::move(instruments),
                   is_root(), options_.restart.has_value());
  return timeseries_;
}

namespace {
volatile std::sig_atomic_t g_stop = 0;
extern "C" void request_stop(int) { g_stop = 1; }

// SIGINT/SIGTERM set a flag for the duration of a run instead of killing the process.
class StopSignals {
 public:
  StopSignals() {
    g_stop = 0;
    old_int_ = std::signal(SIGINT, request_stop);
    old_term_ = std::signal(SIGTERM, request_stop);
  }
  ~StopSignals() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
  }

 private:
  void (*old_int_)(int) = SIG_DFL;
  void (*old_term_)(int) = SIG_DFL;
};
}  // namespace

bool RunContext::stop_requested() {
  if (comm_.any(g_stop != 0)) interrupted_ = true;
  return interrupted_;
}

double RunContext::wall_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void check_run_options(const RunOptions& options) {
  if (options.restart && !std::filesystem::exists(*options.restart))
    throw InputError(fmt::format("--restart {}: no such checkpoint (checkpoints are under DIR/checkpoints/)",
                                 options.restart->string()));
  if (std::filesystem::exists(options.out_dir) && !std::filesystem::is_directory(options.out_dir))
    throw InputError(
        fmt::format("output directory {} exists and is not a directory; choose another with --out",
                    options.out_dir.string()));
}

bool execute_run(const Scene& scene, const RunOptions& options, Comm comm) {
  check_run_options(options);
  const RunnerInfo* info = find_runner(scene.kind());
  if (!info || !info->make)
    throw Error(fmt::format("no runner registered for scene kind '{}'", scene.kind()));
  // Rank 0 creates the directory; every rank learns whether it could.
  std::string failure;
  if (comm.rank() == 0) {
    std::error_code ec;
    std::filesystem::create_directories(options.out_dir, ec);
    if (ec)
      failure = fmt::format("cannot create output directory {}: {}", options.out_dir.string(), ec.message());
    else
      write_file_atomically(options.out_dir / "scene.toml", scene.to_toml());
  }
  if (comm.any(!failure.empty()))
    throw Error(failure.empty() ? std::string("rank 0 could not create the output directory") : failure);

  RunContext ctx(scene, options, comm);
  const StopSignals signals;
  ctx.log()("valveflow run: scene {} (kind {}), dim {}, {} ranks", scene.source(), scene.kind(), scene.dim(),
            comm.size());
  if (options.restart) ctx.log()("restarting from {}", options.restart->string());
  try {
    info->make()->run(scene, ctx);
  } catch (const std::exception& e) {
    ctx.log()("run failed: {}", e.what());
    throw;
  }
  Summary& s = ctx.summary();
  s.set_wall_s(comm.max(ctx.wall_s()));
  // The last time-series values of every instrument the runner did not set itself.
  for (const auto& [name, v] : ctx.timeseries().last_instruments())
    if (!s.has_instrument(name)) s.set_instrument(name, v);
  s.set_string("scene", scene.kind());
  s.set_string("status", ctx.interrupted() ? "interrupted" : "finished");
  const std::string json = s.json();  // on every rank, so a missing field fails them all alike
  if (comm.rank() == 0) write_file_atomically(options.out_dir / "summary.json", json);
  ctx.log()("run {} after {:.3f} s", ctx.interrupted() ? "interrupted" : "finished", ctx.wall_s());
  return !ctx.interrupted();
}

}  // namespace valveflow::driver
