#include "drivers/FluidRun.h"

#include <fmt/format.h>

#include <cmath>

#include "amr/Error.h"
#include "amr/Loop.h"
#include "drivers/FluidOutputs.h"
#include "drivers/RunCheckpoint.h"
#include "fluid/INSHierarchyIntegrator.h"

namespace valveflow::driver {

using namespace amr;
using namespace fluid;

namespace {
template <int D>
const Geometry<D>& level0(const INSHierarchyIntegrator<D>& ins) {
  return ins.hierarchy().geometry(0);
}

// Valid cells only, on this rank (LevelData::max_abs passes over NaN).
template <int D>
bool finite(const LevelData<D>& q) {
  bool ok = true;
  for (int li = 0; li < q.num_local(); ++li)
    for (int c = 0; c < q.ncomp(); ++c)
      for_each_cell(q.patch(li).box(),
                    [&](const IntVect<D>& i) { ok = ok && std::isfinite(q.patch(li)(i, c)); });
  return ok;
}
template <int D>
bool velocity_finite(const INSHierarchyIntegrator<D>& ins, Comm comm) {
  bool ok = true;
  for (int l = 0; l < ins.hierarchy().num_levels(); ++l)
    ok = ok && finite(ins.fields()(ins.velocity_field(), l));
  return !comm.any(!ok);
}
}  // namespace

template <int D, class Ins>
FluidRun<D, Ins>::FluidRun(const Scene& scene, RunContext& ctx, Ins& ins, double dt, bool time_from_step)
    : scene_(scene), ctx_(ctx), ins_(ins), dt_(dt), time_from_step_(time_from_step) {}

template <int D, class Ins>
bool FluidRun<D, Ins>::restore() {
  if (!ctx_.restart()) return false;
  const auto in = open_restart<D>(ctx_, scene_.kind(), level0(ins_));
  ins_.restore(*in);
  step_ = in->meta().step;
  t_ = in->meta().time;
  const auto& sc = in->meta().scalars;
  const auto get = [&](const char* key, double fallback) {
    const auto it = sc.find(key);
    return it == sc.end() ? fallback : it->second;
  };
  checkpoint_dt_ = get("dt", 0);
  checkpoint_request_ = get("dt_request", checkpoint_dt_);
  cell_steps_ = get("cell_steps", 0);
  // Where the run that wrote it counted its time from (FluidRun's time_from_step).
  t0_ = get("t0", 0);
  step0_ = static_cast<std::int64_t>(get("step0", 0));
  if (checkpoint_dt_ > 0) dt_ = checkpoint_dt_;
  restarted_ = true;
  ctx_.set_restart_point(step_, t_);
  ctx_.log()("restarted from {} at step {}, t = {}", in->path(), step_, t_);
  return true;
}

template <int D, class Ins>
void FluidRun<D, Ins>::start_at(double t) {
  t_ = t0_ = t;
}

template <int D, class Ins>
void FluidRun<D, Ins>::check_end(double t_end) const {
  if (restarted_ && !(t_end > t_ * (1 + 1e-12)))
    throw InputError(
        fmt::format("{}: time.end = {} is not after the time of the checkpoint, t = {} (step {}): "
                    "raise time.end to continue the run",
                    scene_.where("time.end"), t_end, t_, step_));
}

template <int D, class Ins>
void FluidRun<D, Ins>::plan_fixed(double t_end, double dt_max) {
  check_end(t_end);
  t_end_ = t_end;
  variable_ = false;
  dt_request_ = dt_max;
  const double left = t_end - t_;
  // A restart continues with its checkpoint's Δt when this run asks for the same and it lands on t_end.
  if (restarted_ && checkpoint_dt_ > 0 && (dt_max == checkpoint_request_ || dt_max == checkpoint_dt_)) {
    const double n = std::round(left / checkpoint_dt_);
    if (n >= 1 && std::abs(left / checkpoint_dt_ - n) < 1e-9 * n) {
      dt_ = checkpoint_dt_;
      end_step_ = step_ + static_cast<std::int64_t>(n);
      return;
    }
  }
  const auto n = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(left / dt_max - 1e-9)));
  dt_ = left / static_cast<double>(n);
  end_step_ = step_ + n;
  if (restarted_) {
    // Another Δt than the checkpoint's: count time from the checkpoint on.
    step0_ = step_;
    t0_ = t_;
    ctx_.log()("restart: dt = {} (the checkpoint's was {}), {} steps from t = {} to time.end = {}", dt_,
               checkpoint_dt_, n, t_, t_end);
  }
  if (std::abs(dt_ - dt_max) > 1e-12 * dt_max)
    ctx_.log()("dt = {} (not the {} asked for): {} equal steps from t = {} end at time.end = {}", dt_, dt_max,
               n, t_, t_end);
}

template <int D, class Ins>
void FluidRun<D, Ins>::plan_variable(double t_end) {
  check_end(t_end);
  t_end_ = t_end;
  variable_ = true;
  end_step_ = -1;
  dt_request_ = dt_;
}

template <int D, class Ins>
void FluidRun<D, Ins>::checkpoint() {
  last_ = write_run_checkpoint<D>(ctx_, scene_.kind(), level0(ins_), step_, t_, dt_,
                                  [&](CheckpointWriter<D>& w, CheckpointMeta& meta) {
                                    meta.scalars["dt_request"] = dt_request_;
                                    meta.scalars["cell_steps"] = cell_steps_;
                                    meta.scalars["t0"] = t0_;
                                    meta.scalars["step0"] = static_cast<double>(step0_);
                                    ins_.save(w, meta);
                                  });
}

template <int D, class Ins>
void FluidRun<D, Ins>::run(const Hooks& hooks) {
  const std::int64_t max_steps = scene_.get_int("time.max_steps");
  const std::int64_t chk_every = scene_.get_int("output.checkpoint_interval");
  const std::int64_t first = step_;
  auto failed = [&](const std::string& what, const char* how = "diverged") {
    return Error(
        fmt::format("the run {} at step {}, t = {} (dt = {}): {}; {}", how, step_ + 1, t_ + dt_, dt_, what,
                    last_.empty() ? std::string("no checkpoint was written")
                                  : fmt::format("the last checkpoint, {}, is kept", last_.string())));
  };
  const auto planned = [&] {
    if (end_step_ >= 0) return step_ < end_step_;
    if (variable_) return t_ < t_end_ - 1e-12 * std::max(dt_, std::abs(t_end_));
    return true;
  };
  FluidOutputs<D> outputs(scene_, ctx_, hooks.viz);
  if (!restarted_) outputs.initial(ins_, step_, t_);
  std::int64_t written = -1;
  while ((max_steps <= 0 || step_ < max_steps) && planned() && hooks.more()) {
    try {
      hooks.before();
      if (variable_ && t_end_ - t_ - dt_ < 1e-9 * dt_) dt_ = t_end_ - t_;  // land on t_end
      cell_steps_ += static_cast<double>(ins_.hierarchy().num_cells());
      ins_.step(t_, dt_);
    } catch (const InputError& e) {
      // The Courant check, made before the state is touched: bad input at the first step, a failed
      // run later.
      if (step_ == first) throw;
      throw failed(e.what(), "stopped");
    } catch (const Error& e) {
      throw failed(e.what());
    }
    if (!velocity_finite(ins_, ctx_.comm())) throw failed("the velocity is not finite");
    ++step_;
    const double t_prev = t_;
    t_ = time_from_step_ && !variable_ ? t0_ + static_cast<double>(step_ - step0_) * dt_ : t_ + dt_;
    if (variable_ && std::abs(t_ - t_end_) < 1e-12 * std::max(1.0, std::abs(t_end_))) t_ = t_end_;
    const bool go_on = hooks.after();
    outputs.after_step(ins_, step_, t_prev, t_);
    ctx_.progress().update(t_, step_, dt_);
    if (chk_every > 0 && step_ % chk_every == 0) {
      checkpoint();
      written = step_;
    }
    if (!go_on) break;
    if (ctx_.stop_requested()) {
      ctx_.log()("{}: stop requested at step {}, t = {}; writing a checkpoint", scene_.kind(), step_, t_);
      break;
    }
  }
  ctx_.progress().finish(t_, step_, dt_);
  outputs.final(ins_, step_, t_);
  if (written != step_) checkpoint();
  ctx_.summary().set_instrument("cell_steps", cell_steps_);
}

template class FluidRun<2, INSHierarchyIntegrator<2>>;
template class FluidRun<3, INSHierarchyIntegrator<3>>;

}  // namespace valveflow::driver
