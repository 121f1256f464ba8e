#include "drivers/RunCheckpoint.h"

#include <fmt/format.h>

#include <sstream>

#include "amr/Error.h"

namespace valveflow::driver {

using namespace amr;

std::filesystem::path checkpoint_path(const RunContext& ctx, std::int64_t step) {
  return ctx.checkpoint_dir() / fmt::format("chk_{:08d}.h5", step);
}

template <int D>
std::filesystem::path write_run_checkpoint(RunContext& ctx, const std::string& kind,
                                           const Geometry<D>& level0, std::int64_t step, double t, double dt,
                                           const CheckpointContents<D>& add) {
  ctx.open_outputs();
  if (ctx.is_root()) std::filesystem::create_directories(ctx.checkpoint_dir());
  ctx.comm().barrier();
  const std::filesystem::path path = checkpoint_path(ctx, step);
  CheckpointWriter<D> w(path.string(), level0, ctx.comm());
  CheckpointMeta meta;
  meta.time = t;
  meta.step = step;
  meta.scalars["dt"] = dt;
  meta.strings["scene"] = kind;
  add(w, meta);
  w.set_meta(meta);
  w.commit();
  ctx.set_last_checkpoint(path);
  return path;
}

namespace {
template <int D>
std::string str(const Box<D>& b) {
  std::ostringstream s;
  s << b;
  return s.str();
}
template <typename A>
std::string list(const A& a) {
  std::string s = "[";
  for (std::size_t k = 0; k < a.size(); ++k) s += (k ? ", " : "") + fmt::format("{}", a[k]);
  return s + "]";
}
}  // namespace

template <int D>
std::unique_ptr<CheckpointReader<D>> open_restart(RunContext& ctx, const std::string& kind,
                                                  const Geometry<D>& level0) {
  const std::string path = ctx.restart()->string();
  // The reader refuses another dimension with a message naming the file and both dimensions.
  auto in = std::make_unique<CheckpointReader<D>>(path, ctx.comm());
  const auto& strings = in->meta().strings;
  const auto it = strings.find("scene");
  const std::string found = it == strings.end() ? "no scene kind" : "scene kind '" + it->second + "'";
  if (it == strings.end() || it->second != kind)
    throw InputError(
        fmt::format("checkpoint '{}' has {}, this scene is '{}': restart a scene from its own "
                    "checkpoints",
                    path, found, kind));
  const Geometry<D>& g = in->geometry();
  if (!(g.domain == level0.domain))
    throw InputError(
        fmt::format("checkpoint '{}' has the level-0 grid {}, the scene {}: restart with the "
                    "grid.n and domain of the run that wrote it",
                    path, str(g.domain), str(level0.domain)));
  if (g.prob_lo != level0.prob_lo || g.prob_hi != level0.prob_hi || g.periodic != level0.periodic)
    throw InputError(
        fmt::format("checkpoint '{}' covers {} to {} (periodic {}), the scene {} to {} (periodic "
                    "{}): restart with the domain.* keys of the run that wrote it",
                    path, list(g.prob_lo), list(g.prob_hi), list(g.periodic), list(level0.prob_lo),
                    list(level0.prob_hi), list(level0.periodic)));
  return in;
}

#define VALVEFLOW_RUN_CHECKPOINT(D)                                                                        \
  template std::filesystem::path write_run_checkpoint<D>(RunContext&, const std::string&,                  \
                                                         const Geometry<D>&, std::int64_t, double, double, \
                                                         const CheckpointContents<D>&);                    \
  template std::unique_ptr<CheckpointReader<D>> open_restart<D>(RunContext&, const std::string&,           \
                                                                const Geometry<D>&);
VALVEFLOW_RUN_CHECKPOINT(2)
VALVEFLOW_RUN_CHECKPOINT(3)
#undef VALVEFLOW_RUN_CHECKPOINT

}  // namespace valveflow::driver
