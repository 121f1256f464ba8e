// taylor_green: the Taylor–Green vortex on a periodic box, the first check of the Navier–Stokes step.
// In 2D the decaying vortex u = (−cos 2πkx sin 2πky, sin 2πkx cos 2πky) e^{−8π²k²νt} is exact, and
// summary.json reports the velocity and pressure errors; in 3D the classic vortex
// u = (sin x cos y cos z, −cos x sin y cos z, 0) (scaled to the box) breaks down to turbulence and the
// time series records its kinetic energy and dissipation.
#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "amr/Cluster.h"
#include "amr/Composite.h"
#include "amr/Digest.h"
#include "drivers/CflPolicy.h"
#include "drivers/FluidRun.h"
#include "drivers/FluidScene.h"
#include "drivers/Runners.h"
#include "drivers/Scene.h"
#include "drivers/SceneHierarchy.h"
#include "fluid/FlowErrors.h"
#include "fluid/INSHierarchyIntegrator.h"
#include "fluid/INSLevelIntegrator.h"
#include "fluid/Operators.h"
#include "fluid/VorticityTags.h"

namespace valveflow::driver {

namespace {

using namespace amr;
using namespace fluid;

AdvectionScheme scheme_of(const std::string& s) {
  if (s == "xsppm7") return AdvectionScheme::godunov_xsppm7;
  if (s == "ppm") return AdvectionScheme::godunov_ppm;
  if (s == "centered") return AdvectionScheme::centered;
  return AdvectionScheme::none;
}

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

// amr.levels > 1: INSHierarchyIntegrator on fixed refine boxes (amr.refine_boxes) or on cells of
// vorticity magnitude above taylor_green.tag_vorticity, regridded every amr.regrid_interval steps.
template <int D>
void run_tg_amr(const Scene& scene, RunContext& ctx) {
  const Geometry<D> geom = scene_geometry<D>(scene);
  const auto params = scene_hierarchy_params<D>(scene);
  const double tag_w = scene.get_double("taylor_green.tag_vorticity") > 0
                           ? scene.get_double("taylor_green.tag_vorticity")
                           : scene.get_double("amr.tag_vorticity");
  if (params.fixed_boxes.empty() && !(tag_w > 0))
    throw InputError(
        scene.where("amr.levels") +
        ": taylor_green on more than one level needs amr.refine_boxes or taylor_green.tag_vorticity > 0");
  Hierarchy<D> h(geom, params, ctx.comm());
  Vortex<D> v;
  v.L = geom.prob_hi[0] - geom.prob_lo[0];
  v.rho = scene.get_double("fluid.rho");
  v.nu = scene.get_double("fluid.mu") / v.rho;
  v.U = scene.get_double("taylor_green.amplitude");
  v.k = static_cast<double>(scene.get_int("taylor_green.wavenumber"));
  FluidProperties props{v.rho, scene.get_double("fluid.mu")};
  INSOptions opts;
  opts.scheme = scheme_of(scene.get_string("fluid.advection"));
  opts.solver.rel_tol = scene.get_double("solver.rel_tol");
  opts.solver.max_iter = static_cast<int>(scene.get_int("solver.max_iterations"));
  opts.max_cfl = scene.get_double("fluid.max_cfl");
  INSHierarchyIntegrator<D> ins(h, props, opts);
  ins.initialize([&](const std::array<double, D>& x, int c) { return v.u(x, c, 0.0); });
  if (tag_w > 0)
    ins.set_tagger([&](int l, const FieldSet<D>& f, std::vector<IntVect<D>>& tags) {
      fluid::tag_vorticity(f(ins.velocity_field(), l), h.level(l).geom, tag_w, tags);
    });

  const double t_end = scene.get_double("time.end");
  const double hf = h.geometry(h.max_levels() - 1).dx(0);  // the time step follows the finest spacing
  const double dt0 =
      scene.get_double("time.dt") > 0 ? scene.get_double("time.dt") : scene.get_double("time.cfl") * hf / v.U;
  const std::int64_t steps_needed = static_cast<std::int64_t>(std::ceil(t_end / dt0 - 1e-9));
  const double dt = t_end / static_cast<double>(steps_needed);
  const std::int64_t ts_every = scene.get_int("output.timeseries_interval");
  const std::int64_t regrid_every = scene.get_int("amr.regrid_interval");
  FluidRun<D, INSHierarchyIntegrator<D>> run(scene, ctx, ins, dt, true);
  if (!run.restore()) h.init_from_scratch(ins, 0.0);
  TimeSeries& ts = ctx.open_timeseries({"step", "t", "dt"}, {"max_div_u", "levels", "cells", "step_wall_s"});
  double t = run.t(), step_wall = 0;
  std::int64_t step = run.step();
  auto record = [&] {
    ts.row({static_cast<double>(step), t, dt, ins.max_divergence(), static_cast<double>(h.num_levels()),
            static_cast<double>(h.num_cells()), step_wall});
  };
  if (!run.restarted()) record();
  auto w0 = std::chrono::steady_clock::now();
  typename FluidRun<D, INSHierarchyIntegrator<D>>::Hooks hooks;
  hooks.more = [&] { return run.step() < steps_needed; };
  hooks.before = [&] {
    w0 = std::chrono::steady_clock::now();
    if (regrid_every > 0 && step > 0 && step % regrid_every == 0) ins.regrid(0, t);
  };
  hooks.after = [&] {
    step_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    step = run.step();
    t = run.t();
    if (step % ts_every == 0) record();
    return true;
  };
  run.run(hooks);

  Summary& s = ctx.summary();
  s.set_dim(D);
  s.set_levels(h.num_levels());
  s.set_cells(h.num_cells());
  s.set_steps(step);
  s.set_t_end(t);
  s.set_max_div_u(ins.max_divergence());
  const FieldSet<D>& f = ins.fields();
  if constexpr (D == 2) {
    // Composite norms over uncovered cells; the pressure (at t − Δt/2) with both means removed.
    const double tp = t - 0.5 * dt;
    const FlowErrors e = flow_errors<D>(
        h, f, ins.velocity_field(), ins.pressure_field(),
        [&](const std::array<double, D>& x, int c) { return v.u(x, c, t); },
        [&](const std::array<double, D>& x) { return v.p(x, tp); });
    const auto &eu = e.u, &ep = e.p;
    s.set_error("u", {eu.L1, eu.L2, eu.max});
    s.set_error("p", {ep.L1, ep.L2, ep.max});
  }
  s.set_state_digest(fmt::format("{:016x}", digest(h, f, {ins.velocity_field(), ins.pressure_field()})));
  const auto& st = ins.stats();
  ctx.log()(
      "taylor_green: {} levels, {} steps, last step iterations mac {} helmholtz {} projection {} pressure {}",
      h.num_levels(), step, st.mac_iterations, st.helmholtz_iterations, st.projection_iterations,
      st.pressure_iterations);
}

template <int D>
void run_tg(const Scene& scene, RunContext& ctx) {
  const Geometry<D> geom = scene_geometry<D>(scene);
  for (int d = 0; d < D; ++d)
    if (!geom.periodic[d])
      throw InputError(scene.where("domain.periodic") + ": taylor_green needs every axis periodic");
  if (scene.get_int("amr.levels") > 1) return run_tg_amr<D>(scene, ctx);
  const auto params = scene_hierarchy_params<D>(scene);
  Hierarchy<D> h(geom, params, ctx.comm());
  const BoxList<D> boxes = chop(BoxList<D>{geom.domain}, params.max_box_size, params.blocking_factor);
  const Level<D>& level = h.set_level(0, boxes);

  Vortex<D> v;
  v.L = geom.prob_hi[0] - geom.prob_lo[0];
  v.rho = scene.get_double("fluid.rho");
  v.nu = scene.get_double("fluid.mu") / v.rho;
  v.U = scene.get_double("taylor_green.amplitude");
  v.k = static_cast<double>(scene.get_int("taylor_green.wavenumber"));
  FluidProperties props{v.rho, scene.get_double("fluid.mu")};
  INSOptions opts;
  opts.scheme = scheme_of(scene.get_string("fluid.advection"));
  opts.solver.rel_tol = scene.get_double("solver.rel_tol");
  opts.solver.max_iter = static_cast<int>(scene.get_int("solver.max_iterations"));
  opts.max_cfl = scene.get_double("fluid.max_cfl");
  opts.implicit_predictor_above = scene.get_double("fluid.implicit_predictor_above");
  INSLevelIntegrator<D> ins(level, props, opts);
  ins.initialize([&](const std::array<double, D>& x, int c) { return v.u(x, c, 0.0); });

  const double t_end = scene.get_double("time.end");
  const double h0 = geom.dx(0);
  const double dt0 =
      scene.get_double("time.dt") > 0 ? scene.get_double("time.dt") : scene.get_double("time.cfl") * h0 / v.U;
  std::int64_t steps_needed = static_cast<std::int64_t>(std::ceil(t_end / dt0 - 1e-9));
  double dt = t_end / static_cast<double>(steps_needed);  // ends exactly at time.end
  // time.cfl_violation = "reduce": checked once, since max|u| of the decaying vortex never grows.
  CflPolicy cfl(scene);
  if (const double dr = cfl.step_dt(ctx, ins, 0.0, dt); dr < dt) {
    steps_needed = static_cast<std::int64_t>(std::ceil(t_end / dr - 1e-9));
    dt = t_end / static_cast<double>(steps_needed);
  }
  const std::int64_t ts_every = scene.get_int("output.timeseries_interval");

  FluidRun<D, INSLevelIntegrator<D>> run(scene, ctx, ins, dt, true);
  run.restore();
  TimeSeries& ts =
      ctx.open_timeseries({"step", "t", "dt"}, {"kinetic_energy", "max_div_u", "iterations", "step_wall_s"});
  double t = run.t(), step_wall = 0;
  std::int64_t step = run.step();
  auto record = [&] {
    const auto& s = ins.stats();
    ts.row({static_cast<double>(step), t, dt, kinetic_energy<D>(ins), ins.max_divergence(),
            static_cast<double>(s.mac_iterations + s.helmholtz_iterations + s.projection_iterations +
                                s.pressure_iterations),
            step_wall});
  };
  if (!run.restarted()) record();
  auto w0 = std::chrono::steady_clock::now();
  typename FluidRun<D, INSLevelIntegrator<D>>::Hooks hooks;
  hooks.more = [&] { return run.step() < steps_needed; };
  hooks.before = [&] { w0 = std::chrono::steady_clock::now(); };
  hooks.after = [&] {
    step_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    step = run.step();
    t = run.t();
    if (step % ts_every == 0) record();
    return true;
  };
  run.run(hooks);

  Summary& s = ctx.summary();
  s.set_dim(D);
  s.set_levels(1);
  s.set_cells(level.num_cells());
  s.set_steps(step);
  s.set_t_end(t);
  s.set_max_div_u(ins.max_divergence());
  cfl.record(s);
  if constexpr (D == 2) {
    // Volume-weighted norms; the pressure (at t − Δt/2) is compared with both means removed.
    const double tp = t - 0.5 * dt;
    const FlowErrors e = flow_errors<D>(
        ins.velocity(), ins.pressure(), geom,
        [&](const std::array<double, D>& x, int c) { return v.u(x, c, t); },
        [&](const std::array<double, D>& x) { return v.p(x, tp); });
    s.set_error("u", {e.u.L1, e.u.L2, e.u.max});
    s.set_error("p", {e.p.L1, e.p.L2, e.p.max});
  }
  // Digest over u and p in box order.
  Digest dg;
  for (int b = 0; b < level.size(); ++b) {
    std::vector<double> vals;
    if (level.owns(b)) {
      const int li = ins.velocity().local_index(b);
      for (int c = 0; c < D; ++c)
        for_each_cell(level.layout[b],
                      [&](const IntVect<D>& i) { vals.push_back(ins.velocity().patch(li)(i, c)); });
      for_each_cell(level.layout[b],
                    [&](const IntVect<D>& i) { vals.push_back(ins.pressure().patch(li)(i)); });
    }
    int n = static_cast<int>(vals.size());
    MPI_Bcast(&n, 1, MPI_INT, level.owners[b], level.comm.get());
    vals.resize(n);
    MPI_Bcast(vals.data(), n, MPI_DOUBLE, level.owners[b], level.comm.get());
    dg.add(std::span<const double>(vals));
  }
  s.set_state_digest(dg.hex());
  const auto& st = ins.stats();
  ctx.log()("taylor_green: {} steps, last step iterations mac {} helmholtz {} projection {} pressure {}",
            step, st.mac_iterations, st.helmholtz_iterations, st.projection_iterations,
            st.pressure_iterations);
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
