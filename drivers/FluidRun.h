// The stepping loop of every fluid scene (INSHierarchyIntegrator, on one level or many), with what a
// run needs around the steps: the restart from --restart, checkpoints every
// output.checkpoint_interval steps and at the end, the stop on SIGINT/SIGTERM
// (RunContext::stop_requested) after a checkpoint, and a step that fails or leaves a non-finite
// velocity, which ends the run with an Error naming the step and time and keeps the last checkpoint.
// The scene keeps its time series and instruments in the hooks.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "drivers/Run.h"
#include "drivers/Scene.h"

namespace valveflow::driver {

template <int D, class Ins>  // Ins: fluid::INSHierarchyIntegrator<D>
class FluidRun {
 public:
  struct Hooks {
    std::function<bool()> more = [] { return true; };   // another step? (time.max_steps is checked too)
    std::function<void()> before = [] {};               // ahead of each step (a regrid, say)
    std::function<bool()> after = [] { return true; };  // after each step; false ends the run (steady)
  };

  // With time_from_step, t = t₀ + (step − step₀) Δt, so that the end time carries no accumulated
  // rounding (t₀ = step₀ = 0 unless a restart changed Δt); otherwise t += Δt each step.
  FluidRun(const Scene& scene, RunContext& ctx, Ins& ins, double dt, bool time_from_step);

  // With --restart: the integrator's state (levels too, on a hierarchy), step and t from the
  // checkpoint; InputError naming the file when it is of another scene kind, dimension or grid.
  // Returns whether it restarted; call before any step and, on a hierarchy, instead of
  // init_from_scratch.
  bool restore();
  // Steps until hooks.more() or hooks.after() says no, time.max_steps is reached or a stop is
  // requested, then writes the final checkpoint.
  void run(const Hooks& hooks);

  std::int64_t step() const { return step_; }
  double t() const { return t_; }
  double dt() const { return dt_; }
  // The Δt of the steps from now on (a Courant-limited run reduces it between steps, in hooks.before).
  void set_dt(double dt) { dt_ = dt; }
  // The Δt the restart checkpoint was written with (0 before a restart or when it has none).
  double checkpoint_dt() const { return checkpoint_dt_; }
  bool restarted() const { return restarted_; }
  // The last checkpoint written by this run (empty before the first).
  const std::filesystem::path& last_checkpoint() const { return last_; }

 private:
  void checkpoint();

  const Scene& scene_;
  RunContext& ctx_;
  Ins& ins_;
  double dt_;
  bool time_from_step_;
  std::int64_t step_ = 0, step0_ = 0;
  double t_ = 0, t0_ = 0, checkpoint_dt_ = 0;
  bool restarted_ = false;
  std::filesystem::path last_;
};

}  // namespace valveflow::driver
