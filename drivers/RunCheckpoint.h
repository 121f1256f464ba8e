// The checkpoints of a run (docs/checkpoint-format.md): DIR/checkpoints/chk_<step>.h5 with the run
// state every scene kind stores (time, step, Δt, the scene kind), and the checks a restart makes
// before any scene reads a field: dimension, scene kind and level-0 grid. The scene adds its levels,
// fields and further meta through a callback, so the file handling is written once.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "amr/Checkpoint.h"
#include "drivers/Run.h"

namespace valveflow::driver {

// DIR/checkpoints/chk_<step, 8 digits>.h5: names that sort by step.
std::filesystem::path checkpoint_path(const RunContext& ctx, std::int64_t step);

template <int D>
using CheckpointContents = std::function<void(amr::CheckpointWriter<D>&, amr::CheckpointMeta&)>;

// Writes the checkpoint of `step` atomically (collective): meta time = t, step, scalars["dt"] = dt,
// strings["scene"] = kind, then whatever `add` adds. Returns its path.
template <int D>
std::filesystem::path write_run_checkpoint(RunContext& ctx, const std::string& kind,
                                           const amr::Geometry<D>& level0, std::int64_t step, double t,
                                           double dt, const CheckpointContents<D>& add);

// Opens ctx.restart() (which must be set) for a `kind` scene whose level 0 is `level0`. InputError
// naming the file when it is not a checkpoint, is of another dimension or scene kind, or its level-0
// domain, physical extent or periodicity differ.
template <int D>
std::unique_ptr<amr::CheckpointReader<D>> open_restart(RunContext& ctx, const std::string& kind,
                                                       const amr::Geometry<D>& level0);

}  // namespace valveflow::driver
