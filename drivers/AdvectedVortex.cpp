// advected_vortex: the shielded Gaussian vortex of AdvectedVortex.h carried across a periodic box by a
// uniform flow, on one level or (amr.levels > 1) on levels that follow its vorticity; summary.json has
// the composite velocity and pressure errors against the exact solution.
#include "drivers/AdvectedVortex.h"

#include "drivers/FluidOutputs.h"
#include "drivers/FluidScene.h"
#include "drivers/PeriodicFlow.h"
#include "drivers/Runners.h"
#include "drivers/Scene.h"

namespace valveflow::driver {

namespace {

template <int D>
void run_vortex(const Scene& scene, RunContext& ctx) {
  const amr::Geometry<D> geom = scene_geometry<D>(scene);
  AdvectedVortex<D> v;
  v.rho = scene.get_double("fluid.rho");
  v.nu = scene.get_double("fluid.mu") / v.rho;
  v.swirl = scene.get_double("advected_vortex.swirl");
  v.core = scene.get_double("advected_vortex.core");
  const auto c = scene.get_doubles("advected_vortex.center");
  const auto U = scene.get_doubles("advected_vortex.background");
  for (int d = 0; d < D; ++d) {
    v.center[d] = c[d];
    v.background[d] = U[d];
    v.length[d] = geom.prob_hi[d] - geom.prob_lo[d];
  }
  // The Gaussian must have decayed at the nearest image for the solution to be exact.
  const double half = 0.5 * std::min(v.length[0], v.length[1]);
  const double sigma_end = std::sqrt(v.sigma2(scene.get_double("time.end")));
  if (half < 6 * sigma_end)
    throw InputError(scene.where("advected_vortex.core") + ": the vortex (σ = " + std::to_string(sigma_end) +
                     " at time.end) must be smaller than 1/12 of the box's x-y extent, so that its periodic "
                     "images do not touch it; lower advected_vortex.core, fluid.mu or time.end");
  periodic_flow::run<D>(scene, ctx, v, "advected_vortex.tag_vorticity");
}

class AdvectedVortexRunner : public SceneRunner {
 public:
  void run(const Scene& scene, RunContext& ctx) override {
    if (scene.dim() == 2)
      run_vortex<2>(scene, ctx);
    else
      run_vortex<3>(scene, ctx);
  }
};

}  // namespace

RunnerInfo advected_vortex_runner() {
  RunnerInfo r;
  r.name = "advected_vortex";
  r.validate = validate_fluid_scene;
  r.probe_fields = fluid_probe_fields();
  r.doc =
      "A shielded Gaussian vortex (stream function ∝ exp(−r²/2σ²), no net circulation; in 3D a column "
      "along z) carried by a uniform flow across a periodic box: an exact Navier–Stokes solution with a "
      "local feature (drivers/AdvectedVortex.h). On one level or (amr.levels > 1) on refine boxes or "
      "levels following the vorticity (`advected_vortex.tag_vorticity`, regridded every "
      "amr.regrid_interval steps); summary.json has the composite velocity and pressure errors.";
  r.keys = {
      double_key("advected_vortex.swirl", 1.0, "cm/s",
                 "largest swirl speed of the vortex at t = 0 (at r = σ)")
          .in(Range::above(0)),
      double_key("advected_vortex.core", 0.04, "cm", "core size σ₀ of the Gaussian stream function at t = 0")
          .in(Range::above(0)),
      doubles_key("advected_vortex.center", {0.5, 0.5, 0.5}, "cm", "centre of the vortex at t = 0").axis(),
      doubles_key("advected_vortex.background", {1.0, 0.5, 0.0}, "cm/s",
                  "uniform velocity carrying the vortex")
          .axis(),
      double_key("advected_vortex.tag_vorticity", 0.0, "1/s",
                 "with amr.levels > 1 and no amr.refine_boxes: refine cells where |vorticity| exceeds this")
          .in(Range::at_least(0)),
  };
  r.make = [] { return std::unique_ptr<SceneRunner>(new AdvectedVortexRunner); };
  return r;
}

}  // namespace valveflow::driver
