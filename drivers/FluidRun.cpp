#include "drivers/FluidRun.h"

#include <fmt/format.h>

#include <cmath>

#include "amr/Error.h"
#include "amr/Loop.h"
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
  const auto it = in->meta().scalars.find("dt");
  if (it != in->meta().scalars.end()) checkpoint_dt_ = it->second;
  if (it == in->meta().scalars.end() || it->second != dt_) {
    // Another Δt than the run that wrote it: count time from the checkpoint on.
    step0_ = step_;
    t0_ = t_;
    ctx_.log()("restart: the checkpoint's dt differs from this run's dt = {}", dt_);
  }
  restarted_ = true;
  ctx_.log()("restarted from {} at step {}, t = {}", in->path(), step_, t_);
  return true;
}

template <int D, class Ins>
void FluidRun<D, Ins>::checkpoint() {
  last_ = write_run_checkpoint<D>(ctx_, scene_.kind(), level0(ins_), step_, t_, dt_,
                                  [&](CheckpointWriter<D>& w, CheckpointMeta& meta) { ins_.save(w, meta); });
}

template <int D, class Ins>
void FluidRun<D, Ins>::run(const Hooks& hooks) {
  const std::int64_t max_steps = scene_.get_int("time.max_steps");
  const std::int64_t chk_every = scene_.get_int("output.checkpoint_interval");
  auto failed = [&](const std::string& what) {
    return Error(
        fmt::format("the run diverged at step {}, t = {} (dt = {}): {}; {}", step_ + 1, t_ + dt_, dt_, what,
                    last_.empty() ? std::string("no checkpoint was written")
                                  : fmt::format("the last checkpoint, {}, is kept", last_.string())));
  };
  std::int64_t written = -1;
  while ((max_steps <= 0 || step_ < max_steps) && hooks.more()) {
    hooks.before();
    try {
      ins_.step(t_, dt_);
    } catch (const InputError&) {
      throw;  // e.g. the CFL check, made before the state is touched
    } catch (const Error& e) {
      throw failed(e.what());
    }
    if (!velocity_finite(ins_, ctx_.comm())) throw failed("the velocity is not finite");
    ++step_;
    t_ = time_from_step_ ? t0_ + static_cast<double>(step_ - step0_) * dt_ : t_ + dt_;
    const bool go_on = hooks.after();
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
  if (written != step_) checkpoint();
}

template class FluidRun<2, INSHierarchyIntegrator<2>>;
template class FluidRun<3, INSHierarchyIntegrator<3>>;

}  // namespace valveflow::driver
