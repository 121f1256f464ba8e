// The pictures and probes of every fluid run, on one level or many (FluidRun calls them, so every
// fluid scene has them):
//  - output.viz_interval > 0: DIR/viz/fluid_<step>.hdf (VTKHDF AMR, all levels) with the velocity
//    (u, v, w), the pressure p, the vorticity (2D: vorticity; 3D: vorticity_x, _y, _z and its
//    magnitude vorticity) and the level number of each cell, at step 0, every viz_interval steps and
//    at the last step, listed with their times in DIR/viz/fluid.hdf.series (drivers/VizSeries.h);
//  - probes.* keys: points and lines sampled (drivers/Probes.h) for the fields u, v, w (3D), p and
//    vorticity, every probes.interval steps or at the end of the step that reaches each of
//    probes.times (the fluid step is not shortened to land on them).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "amr/LevelData.h"
#include "drivers/Probes.h"
#include "drivers/Run.h"
#include "drivers/Scene.h"
#include "drivers/VizSeries.h"
#include "fluid/INSHierarchyIntegrator.h"

namespace valveflow::driver {

// The probe fields of the fluid kinds (RunnerInfo::probe_fields; "w" in 3D only).
const std::vector<std::string>& fluid_probe_fields();

template <int D>
class FluidOutputs {
 public:
  // on_viz is called with each picture written (step, t).
  FluidOutputs(
      const Scene& scene, RunContext& ctx,
      std::function<void(std::int64_t, double)> on_viz = [](std::int64_t, double) {});

  // Step 0 of a run from scratch.
  void initial(const fluid::INSHierarchyIntegrator<D>& ins, std::int64_t step, double t);
  // After the step from t_prev to t.
  void after_step(const fluid::INSHierarchyIntegrator<D>& ins, std::int64_t step, double t_prev, double t);
  // After the last step of the run (writes its picture unless the interval already did).
  void final(const fluid::INSHierarchyIntegrator<D>& ins, std::int64_t step, double t);

 private:
  void viz(const fluid::INSHierarchyIntegrator<D>& ins, std::int64_t step, double t);
  void probe(const fluid::INSHierarchyIntegrator<D>& ins, double t);
  // The vorticity of each level (fluid::vorticity).
  std::vector<amr::LevelData<D>> vorticity(const fluid::INSHierarchyIntegrator<D>& ins) const;

  RunContext& ctx_;
  std::function<void(std::int64_t, double)> on_viz_;
  std::int64_t viz_every_;
  std::optional<VizSeries> series_;
  Probes<D> probes_;
};

}  // namespace valveflow::driver
