// The stepping loop of every fluid scene (INSHierarchyIntegrator, on one level or many), with what a
// run needs around the steps: the restart from --restart, the plan of steps to time.end, checkpoints
// every output.checkpoint_interval steps and at the end, the stop on SIGINT/SIGTERM/SIGUSR1
// (RunContext::stop_requested) after a checkpoint, and a step that fails or leaves a non-finite
// velocity, which ends the run with an Error naming the step and time and keeps the last checkpoint
// (a Courant check that refuses the first step of a run stays an InputError: the input asked for
// it). It counts the work (cells of all levels summed over the steps, the instrument cell_steps,
// carried across restarts). The scene keeps its time series and instruments in the hooks.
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
    // With each fluid picture (output.viz_interval): pictures of the scene's own, e.g. a structure.
    std::function<void(std::int64_t step, double t)> viz = [](std::int64_t, double) {};
  };

  // With time_from_step, t = t₀ + (step − step₀) Δt, so that the end time carries no accumulated
  // rounding (t₀ = step₀ = 0 unless a restart changed Δt); otherwise t += Δt each step.
  FluidRun(const Scene& scene, RunContext& ctx, Ins& ins, double dt, bool time_from_step);

  // With --restart: the integrator's state (levels too, on a hierarchy), step and t from the
  // checkpoint; InputError naming the file when it is of another scene kind, dimension or grid.
  // Returns whether it restarted; call before any step and, on a hierarchy, instead of
  // init_from_scratch.
  bool restore();
  // Without a restart: the run starts at t (time.start, which validate_fluid has checked is before
  // time.end) instead of 0.
  void start_at(double t);
  // The steps from the current time (0, or the restart's) to t_end, of at most dt_max each: n =
  // ⌈(t_end − t)/dt_max⌉ steps of (t_end − t)/n, logged when that is not dt_max. A restart keeps its
  // checkpoint's Δt when that still lands on t_end (so that it continues the interrupted run bit for
  // bit). InputError naming time.end when t_end is not after the restart's time. After it, run()
  // stops at the last planned step.
  void plan_fixed(double t_end, double dt_max);
  // Steps whose Δt the hooks may change (set_dt in hooks.before); the last one is shortened to end
  // at t_end. InputError as plan_fixed.
  void plan_variable(double t_end);
  // Steps until the plan is done, hooks.more() or hooks.after() says no, time.max_steps is reached or
  // a stop is requested, then writes the final checkpoint.
  void run(const Hooks& hooks);
  // Cells of all levels summed over the steps taken, restarts included.
  double cell_steps() const { return cell_steps_; }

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
  void check_end(double t_end) const;

  const Scene& scene_;
  RunContext& ctx_;
  Ins& ins_;
  double dt_;
  bool time_from_step_;
  std::int64_t step_ = 0, step0_ = 0;
  double t_ = 0, t0_ = 0, checkpoint_dt_ = 0;
  double dt_request_ = 0, checkpoint_request_ = 0;  // the dt_max of plan_fixed (this run, the checkpoint's)
  double t_end_ = 0;
  std::int64_t end_step_ = -1;  // the last planned step (fixed plan), −1 without one
  bool variable_ = false;
  double cell_steps_ = 0;
  bool restarted_ = false;
  std::filesystem::path last_;
};

}  // namespace valveflow::driver
