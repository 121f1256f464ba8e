// The run of a flow with a known solution on a periodic box, on one level or on a hierarchy
// (amr.levels > 1: levels on amr.refine_boxes or on vorticity tags, regridded every
// amr.regrid_interval steps), through INSHierarchyIntegrator, shared by the taylor_green and
// advected_vortex scenes.
// A Flow gives the initial velocity u(x, c, 0), the velocity scale speed() that sets Δt from time.cfl,
// and, when exact(), the solution u(x, c, t), p(x, t) against which summary.json reports the errors.
#pragma once

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <span>
#include <string>
#include <vector>

#include "amr/Cluster.h"
#include "amr/Composite.h"
#include "amr/Digest.h"
#include "drivers/CflPolicy.h"
#include "drivers/FluidRun.h"
#include "drivers/FluidScene.h"
#include "drivers/Scene.h"
#include "drivers/SceneHierarchy.h"
#include "fluid/FlowErrors.h"
#include "fluid/INSHierarchyIntegrator.h"
#include "fluid/VorticityTags.h"

namespace valveflow::driver::periodic_flow {

// tag_key: the scene's vorticity threshold key (0: amr.refine_boxes only, with amr.levels > 1).
template <int D, class Flow>
void run_flow(const Scene& scene, RunContext& ctx, const Flow& flow, const std::string& tag_key) {
  using namespace amr;
  using namespace fluid;
  const Geometry<D> geom = scene_geometry<D>(scene);
  const auto params = scene_hierarchy_params<D>(scene);
  // The scene's own threshold wins over the common amr.tag_vorticity.
  const double tag_w =
      scene.get_double(tag_key) > 0 ? scene.get_double(tag_key) : scene.get_double("amr.tag_vorticity");
  if (params.max_levels > 1 && params.fixed_boxes.empty() && !(tag_w > 0))
    throw InputError(scene.where("amr.levels") + ": " + scene.kind() +
                     " on more than one level needs amr.refine_boxes or " + tag_key +
                     " (or amr.tag_vorticity) > 0");
  Hierarchy<D> h(geom, params, ctx.comm());
  FluidProperties props{scene.get_double("fluid.rho"), scene.get_double("fluid.mu")};
  INSHierarchyIntegrator<D> ins(h, props, fluid_options(scene));
  ins.initialize([&](const std::array<double, D>& x, int c) { return flow.u(x, c, 0.0); });
  if (tag_w > 0)
    ins.set_tagger([&](int l, const FieldSet<D>& f, std::vector<IntVect<D>>& tags) {
      fluid::tag_vorticity(f(ins.velocity_field(), l), h.level(l).geom, tag_w, tags);
    });

  const double t_end = scene.get_double("time.end");
  const double hf = h.geometry(h.max_levels() - 1).dx(0);  // the time step follows the finest spacing
  const double dt0 = scene.get_double("time.dt") > 0 ? scene.get_double("time.dt")
                                                     : scene.get_double("time.cfl") * hf / flow.speed();
  const std::int64_t ts_every = scene.get_int("output.timeseries_interval");
  const std::int64_t regrid_every = scene.get_int("amr.regrid_interval");
  FluidRun<D, INSHierarchyIntegrator<D>> run(scene, ctx, ins, dt0, true);
  if (!run.restore()) ins.init_from_scratch(0.0);
  // time.cfl_violation = "reduce": checked once on the grids of the start, as on one level (the
  // velocity scale of these flows never grows), refitting Δt so that the run ends at time.end. A
  // restart continues with its checkpoint's Δt, which the reduction of the first run has already set.
  CflPolicy cfl(scene);
  if (run.restarted() && cfl.reduces() && run.checkpoint_dt() > 0) {
    run.plan_fixed(t_end, run.checkpoint_dt());
  } else {
    run.plan_fixed(t_end, dt0);
    if (!run.restarted()) {
      const double dr = cfl.step_dt(ctx, ins, 0.0, run.dt());
      if (dr != run.dt()) run.plan_fixed(t_end, dr);
    }
  }
  double dt = run.dt();
  TimeSeries& ts = ctx.open_timeseries(
      {"step", "t", "dt"}, {"kinetic_energy", "max_div_u", "iterations", "levels", "cells", "step_wall_s"});
  double t = run.t(), step_wall = 0;
  std::int64_t step = run.step();
  auto record = [&] {
    const auto& st = ins.stats();
    ts.row({static_cast<double>(step), t, dt, kinetic_energy<D>(ins), ins.max_divergence(),
            static_cast<double>(st.mac_iterations + st.helmholtz_iterations + st.projection_iterations +
                                st.pressure_iterations),
            static_cast<double>(h.num_levels()), static_cast<double>(h.num_cells()), step_wall});
  };
  if (!run.restarted()) record();
  auto w0 = std::chrono::steady_clock::now();
  typename FluidRun<D, INSHierarchyIntegrator<D>>::Hooks hooks;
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
  set_run_summary<D>(s, ins, step, t);
  cfl.record(s);
  const FieldSet<D>& f = ins.fields();
  if (flow.exact()) {
    // Composite norms over uncovered cells; the pressure (at t − Δt/2) with both means removed.
    const double tp = t - 0.5 * dt;
    const FlowErrors e = flow_errors<D>(
        h, f, ins.velocity_field(), ins.pressure_field(),
        [&](const std::array<double, D>& x, int c) { return flow.u(x, c, t); },
        [&](const std::array<double, D>& x) { return flow.p(x, tp); });
    s.set_error("u", {e.u.L1, e.u.L2, e.u.max});
    s.set_error("p", {e.p.L1, e.p.L2, e.p.max});
  }
  const auto& st = ins.stats();
  ctx.log()("{}: {} levels, {} steps, last step iterations mac {} helmholtz {} projection {} pressure {}",
            scene.kind(), h.num_levels(), step, st.mac_iterations, st.helmholtz_iterations,
            st.projection_iterations, st.pressure_iterations);
}

// After checking that every axis is periodic.
template <int D, class Flow>
void run(const Scene& scene, RunContext& ctx, const Flow& flow, const std::string& tag_key) {
  const amr::Geometry<D> geom = scene_geometry<D>(scene);
  for (int d = 0; d < D; ++d)
    if (!geom.periodic[d])
      throw InputError(scene.where("domain.periodic") + ": " + scene.kind() + " needs every axis periodic");
  run_flow<D>(scene, ctx, flow, tag_key);
}

}  // namespace valveflow::driver::periodic_flow
