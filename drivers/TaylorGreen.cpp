// taylor_green: the Taylor–Green vortex on a periodic box, the first check of the Navier–Stokes step.
// In 2D the decaying vortex u = (−cos 2πkx sin 2πky, sin 2πkx cos 2πky) e^{−8π²k²νt} is exact, and
// summary.json reports the velocity and pressure errors; in 3D the classic vortex
// u = (sin x cos y cos z, −cos x sin y cos z, 0) (scaled to the box) breaks down to turbulence and the
// time series records its kinetic energy and dissipation.
#include <cmath>

#include "drivers/FluidOutputs.h"
#include "drivers/FluidScene.h"
#include "drivers/PeriodicFlow.h"
#include "drivers/Runners.h"
#include "drivers/Scene.h"

namespace valveflow::driver {

namespace {

using namespace amr;
using namespace fluid;

template <int D>
struct Vortex {
  double L = 1, k = 1, nu = 0.01, rho = 1, U = 1;
  // 2D exact solution.
  double F(double t) const { return std::exp(-2 * std::pow(2 * M_PI * k / L, 2) * nu * t); }
  double u(const std::array<double, D>& x, int c, double t) const {
    const double a = 2 * M_PI * k / L;
    if constexpr (D == 2) {
      return U *
             (c == 0 ? -std::cos(a * x[0]) * std::sin(a * x[1]) : std::sin(a * x[0]) * std::cos(a * x[1])) *
             F(t);
    } else {
      const double b = 2 * M_PI / L;
      if (c == 0) return U * std::sin(b * x[0]) * std::cos(b * x[1]) * std::cos(b * x[2]);
      if (c == 1) return -U * std::cos(b * x[0]) * std::sin(b * x[1]) * std::cos(b * x[2]);
      (void)t;
      return 0.0;
    }
  }
  double p(const std::array<double, D>& x, double t) const {
    const double a = 2 * M_PI * k / L;
    return -0.25 * rho * U * U * (std::cos(2 * a * x[0]) + std::cos(2 * a * x[1])) * F(t) * F(t);
  }
};

template <int D>
struct TaylorGreenFlow : Vortex<D> {
  double speed() const { return this->U; }
  bool exact() const { return D == 2; }  // the 3D vortex breaks down; its time series has the energy
};

template <int D>
void run_tg(const Scene& scene, RunContext& ctx) {
  const Geometry<D> geom = scene_geometry<D>(scene);
  TaylorGreenFlow<D> v;
  v.L = geom.prob_hi[0] - geom.prob_lo[0];
  v.rho = scene.get_double("fluid.rho");
  v.nu = scene.get_double("fluid.mu") / v.rho;
  v.U = scene.get_double("taylor_green.amplitude");
  v.k = static_cast<double>(scene.get_int("taylor_green.wavenumber"));
  periodic_flow::run<D>(scene, ctx, v, "taylor_green.tag_vorticity");
}

class TaylorGreenRunner : public SceneRunner {
 public:
  void run(const Scene& scene, RunContext& ctx) override {
    if (scene.dim() == 2)
      run_tg<2>(scene, ctx);
    else
      run_tg<3>(scene, ctx);
  }
};

}  // namespace

RunnerInfo taylor_green_runner() {
  RunnerInfo r;
  r.name = "taylor_green";
  r.validate = validate_fluid_scene;
  r.probe_fields = fluid_probe_fields();
  r.doc =
      "The Taylor–Green vortex in a periodic box, on a uniform grid or (amr.levels > 1) on refine boxes or "
      "vorticity tags. 2D: the exact decaying vortex of wavenumber "
      "`taylor_green.wavenumber`; summary.json has the velocity and pressure errors. 3D: the classic vortex "
      "(sin x cos y cos z, −cos x sin y cos z, 0) scaled to the box; the time series has its kinetic energy.";
  r.keys = {
      double_key("taylor_green.amplitude", 1.0, "cm/s", "velocity amplitude U").in(Range::above(0)),
      int_key("taylor_green.wavenumber", 1, "-", "periods of the 2D vortex across the box")
          .in(Range::at_least(1)),
      double_key("taylor_green.tag_vorticity", 0.0, "1/s",
                 "with amr.levels > 1 and no amr.refine_boxes: refine cells where |vorticity| exceeds this")
          .in(Range::at_least(0)),
  };
  r.make = [] { return std::unique_ptr<SceneRunner>(new TaylorGreenRunner); };
  return r;
}

}  // namespace valveflow::driver
