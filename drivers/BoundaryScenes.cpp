// Scenes with physical boundaries (fluid/VelocityBoundary.h), on one level or (amr.levels > 1) on a
// hierarchy over amr.refine_boxes or where |ω| > amr.tag_vorticity (regridded every
// amr.regrid_interval steps) with INSHierarchyIntegrator:
//   taylor_green_dirichlet  the exact 2D vortex of NUMERICS §2.2 on any rectangle (the unit square by
//                           default) with its time-dependent velocity on every side; summary.json has
//                           the u and p errors;
//   lid_cavity              the lid-driven unit square (lid speed 1, ν = 1/Re) run to steady state;
//                           centre-line profiles in probe_u_vertical.csv / probe_v_horizontal.csv and
//                           the largest deviation from Ghia et al. (1982) in the instruments;
//   poiseuille_channel      a channel driven by a pressure difference through traction sides
//                           (NUMERICS §2.4), run to steady state; flux and peak velocity errors.
#include <fmt/format.h>

#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "amr/Cluster.h"
#include "amr/Composite.h"
#include "amr/PointSampler.h"
#include "drivers/BoundaryKeys.h"
#include "drivers/FluidOutputs.h"
#include "drivers/FluidScene.h"
#include "drivers/Ghia.h"
#include "drivers/Runners.h"
#include "drivers/Scene.h"

namespace valveflow::driver {

namespace {

using namespace amr;
using namespace fluid;

// ------------------------------------------------------------------ taylor_green_dirichlet
struct Vortex {
  double nu = 0.01;
  double F(double t) const { return std::exp(-2 * M_PI * M_PI * nu * t); }
  double u(const std::array<double, 2>& x, int c, double t) const {
    return (c == 0 ? -std::cos(M_PI * x[0]) * std::sin(M_PI * x[1])
                   : std::sin(M_PI * x[0]) * std::cos(M_PI * x[1])) *
           F(t);
  }
  double p(const std::array<double, 2>& x, double t) const {
    return -0.25 * (std::cos(2 * M_PI * x[0]) + std::cos(2 * M_PI * x[1])) * F(t) * F(t);
  }
};

class TaylorGreenDirichletRunner : public SceneRunner {
 public:
  void run(const Scene& scene, RunContext& ctx) override {
    FluidSetup<2> S = make_fluid_setup<2>(scene, ctx, "taylor_green_dirichlet");
    const auto& g = S.geom;
    const double rho = scene.get_double("fluid.rho"), mu = scene.get_double("fluid.mu");
    Vortex v;
    v.nu = mu / rho;
    VelocityBoundary<2> bc(g);
    for (int a = 0; a < 2; ++a)
      for (int s = 0; s < 2; ++s) {
        BoundaryRegion<2> r;
        r.velocity = [v](const std::array<double, 2>& x, int c, double t) { return v.u(x, c, t); };
        r.key = "scene";
        bc.add(a, s, r);
      }
    const auto u0 = [&](const std::array<double, 2>& x, int c) { return v.u(x, c, 0.0); };
    const double dt0 = fluid_time_step(scene, S.finest_dx, 1.0);
    double dt = dt0;  // advance_fluid refits it to end at time.end
    std::int64_t step = 0;
    double t = 0;
    auto finish = [&](auto& ins) {
      advance_fluid<2>(scene, ctx, ins, dt, 0.0, step, t);
      // p is p^{n+½}: compared at t − Δt/2.
      const double tp = t - 0.5 * dt;
      exact_errors<2>(
          ctx, ins, [&](const std::array<double, 2>& x, int c) { return v.u(x, c, t); },
          [&](const std::array<double, 2>& x) { return v.p(x, tp); });
    };
    finish(*make_fluid_hierarchy<2>(S, FluidProperties{rho, mu}, fluid_options(scene), bc, u0));
  }
};

// ------------------------------------------------------------------ lid_cavity
class LidCavityRunner : public SceneRunner {
 public:
  void run(const Scene& scene, RunContext& ctx) override {
    if (scene.dim() == 3) return run_lid_cavity_3d(scene, ctx);
    FluidSetup<2> S = make_fluid_setup<2>(scene, ctx, "lid_cavity");
    const auto& g = S.geom;
    const double Re = scene.get_double("cavity.reynolds"), rho = scene.get_double("fluid.rho");
    const VelocityBoundary<2> bc = scene_boundary<2>(scene, g);
    // ν = U L / Re with U = 1 and L the side.
    const double side = g.prob_hi[0] - g.prob_lo[0];
    const FluidProperties props{rho, rho * side / Re};
    const auto zero = [](const std::array<double, 2>&, int) { return 0.0; };
    double dt = fluid_time_step(scene, S.finest_dx, 1.0);
    const double tol = scene.get_double("cavity.steady_tol");
    std::int64_t step = 0;
    double t = 0, change = 0;
    auto ins = make_fluid_hierarchy<2>(S, props, fluid_options(scene), bc, zero);
    change = advance_fluid<2>(scene, ctx, *ins, dt, tol, step, t);
    ghia_comparison(ctx, *ins, Re);
    ctx.summary().set_instrument("steady", change < scene.get_double("cavity.steady_tol") ? 1.0 : 0.0);
  }
};

// ------------------------------------------------------------------ poiseuille_channel
class PoiseuilleRunner : public SceneRunner {
 public:
  void run(const Scene& scene, RunContext& ctx) override {
    FluidSetup<2> S = make_fluid_setup<2>(scene, ctx, "poiseuille_channel");
    const auto& g = S.geom;
    const double rho = scene.get_double("fluid.rho"), mu = scene.get_double("fluid.mu");
    const double dp = scene.get_double("channel.pressure_drop");
    const double Lx = g.prob_hi[0] - g.prob_lo[0], H = g.prob_hi[1] - g.prob_lo[1], G = dp / Lx;
    VelocityBoundary<2> bc(g);
    for (int s = 0; s < 2; ++s) {
      BoundaryRegion<2> r;
      r.kind = BoundaryKind::traction;
      r.pressure = s == 0 ? dp : 0.0;
      r.key = "channel.pressure_drop";
      bc.add(0, s, r);
    }
    const auto zero = [](const std::array<double, 2>&, int) { return 0.0; };
    const double Umax = G * H * H / (8 * mu), Q = G * H * H * H / (12 * mu);
    double dt = fluid_time_step(scene, S.finest_dx, Umax);
    const double tol = scene.get_double("channel.steady_tol");
    std::int64_t step = 0;
    double t = 0, change = 0, flux = 0, peak = 0;
    auto ins = make_fluid_hierarchy<2>(S, FluidProperties{rho, mu}, fluid_options(scene), bc, zero);
    change = advance_fluid<2>(scene, ctx, *ins, dt, tol, step, t);
    const Hierarchy<2>& h = ins->hierarchy();
    // The flux averaged over x: the composite integral of u over the length; the peak the mean of
    // the centre-line samples at the cell centres of level 0 in x.
    flux = composite_integral<2>(h, ins->fields(), ins->velocity_field(), 0) / Lx;
    std::vector<PointSampler<2>::Point> pts;
    const int n0 = g.domain.size(0);
    for (int i = 0; i < n0; ++i) pts.push_back({g.center(0, i), g.prob_lo[1] + 0.5 * H});
    std::vector<const Level<2>*> levels;
    std::vector<const LevelData<2>*> data;
    for (int l = 0; l < h.num_levels(); ++l) {
      levels.push_back(&h.level(l));
      data.push_back(&ins->fields()(ins->velocity_field(), l));
    }
    for (double v : PointSampler<2>(levels, pts).sample(data, 0, 1)) peak += v / n0;
    ctx.summary().set_instrument("flux", flux);
    ctx.summary().set_instrument("flux_exact", Q);
    ctx.summary().set_instrument("flux_rel_error", std::abs(flux - Q) / Q);
    ctx.summary().set_instrument("peak_velocity", peak);
    ctx.summary().set_instrument("peak_velocity_exact", Umax);
    ctx.summary().set_instrument("peak_rel_error", std::abs(peak - Umax) / Umax);
    ctx.summary().set_instrument("steady", change < scene.get_double("channel.steady_tol") ? 1.0 : 0.0);
  }
};

template <class R>
std::unique_ptr<SceneRunner> make_runner() {
  return std::unique_ptr<SceneRunner>(new R);
}

}  // namespace

RunnerInfo taylor_green_dirichlet_runner() {
  RunnerInfo r;
  r.name = "taylor_green_dirichlet";
  r.validate = validate_fluid_scene;
  r.probe_fields = fluid_probe_fields();
  r.doc =
      "The exact 2D Taylor–Green vortex u = (−cos πx sin πy, sin πx cos πy) e^{−2π²νt} on the rectangle "
      "domain.lo–domain.hi (the unit square, where ∂p/∂n = 0 on the sides; a shifted box has ∂p/∂n ≠ 0) "
      "with its time-dependent velocity prescribed on every side (NUMERICS §2.2); summary.json has the u "
      "and p errors.";
  r.make = make_runner<TaylorGreenDirichletRunner>;
  return r;
}

RunnerInfo lid_cavity_runner() {
  RunnerInfo r;
  r.name = "lid_cavity";
  r.validate = validate_fluid_scene;
  r.probe_fields = fluid_probe_fields();
  r.doc =
      "The lid-driven square cavity or cube, its walls and lid from the boundary.* keys (the scene files "
      "move the y = hi face in x at speed 1), ν = side/`cavity.reynolds` for that lid speed (fluid.mu is "
      "ignored), "
      "run until max|Δu|/Δt < `cavity.steady_tol` or time.end. Writes the centre-line profiles to "
      "probe_u_vertical.csv and probe_v_horizontal.csv and, for Re 100, 400 or 1000, the largest deviation "
      "from "
      "Ghia et al. (1982) (regression_data/) as the instruments ghia_max_dev_u/v and the RMS deviation as "
      "ghia_rms_dev_u/v, over their stations inside the cavity (Re 400's misprinted v at x = 0.9063 left "
      "out).";
  r.keys = {
      double_key("cavity.reynolds", 100.0, "-", "Reynolds number U L / ν of the cavity").in(Range::above(0)),
      double_key("cavity.steady_tol", 1e-5, "1/s", "steady when max|Δu|/Δt falls below this")
          .in(Range::above(0)),
  };
  r.boundary_keys = true;
  r.make = make_runner<LidCavityRunner>;
  return r;
}

RunnerInfo poiseuille_channel_runner() {
  RunnerInfo r;
  r.name = "poiseuille_channel";
  r.validate = validate_fluid_scene;
  r.probe_fields = fluid_probe_fields();
  r.doc =
      "A 2D channel driven by the pressure difference `channel.pressure_drop` through traction sides (normal "
      "traction −p, zero tangential velocity) at x = lo and x = hi, no-slip walls in y, started from rest; "
      "run until "
      "max|Δu|/Δt < `channel.steady_tol` or time.end. The instruments compare flux and peak velocity with "
      "the exact "
      "values G H³/12μ and G H²/8μ (NUMERICS §2.4).";
  r.keys = {
      double_key("channel.pressure_drop", 1.0, "dyn/cm^2", "p_in − p_out across the channel"),
      double_key("channel.steady_tol", 1e-6, "cm/s^2", "steady when max|Δu|/Δt falls below this")
          .in(Range::above(0)),
  };
  r.make = make_runner<PoiseuilleRunner>;
  return r;
}

}  // namespace valveflow::driver
