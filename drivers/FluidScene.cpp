#include "drivers/FluidScene.h"

#include <fmt/format.h>
#include <mpi.h>

#include <chrono>
#include <cmath>

#include "amr/Cluster.h"
#include "amr/Error.h"
#include "amr/Loop.h"
#include "drivers/CflPolicy.h"
#include "drivers/SceneHierarchy.h"

namespace valveflow::driver {

using namespace amr;
using namespace fluid;

namespace {
AdvectionScheme scheme_of(const std::string& s) {
  if (s == "xsppm7") return AdvectionScheme::godunov_xsppm7;
  if (s == "ppm") return AdvectionScheme::godunov_ppm;
  if (s == "centered") return AdvectionScheme::centered;
  return AdvectionScheme::none;
}
}  // namespace

template <int D>
FluidSetup<D> make_fluid_level(const Scene& scene, RunContext& ctx, const std::string& kind) {
  if (scene.dim() != D)
    throw InputError(fmt::format("{}: {} is a {}D scene (dim = {})", scene.where("dim"), kind, D, D));
  if (scene.get_int("amr.levels") != 1)
    throw InputError(scene.where("amr.levels") + ": " + kind +
                     " runs on a uniform grid so far (amr.levels = 1)");
  FluidSetup<D> s;
  s.geom = scene_geometry<D>(scene);
  for (int d = 0; d < D; ++d)
    if (s.geom.periodic[d])
      throw InputError(fmt::format("{}: {} has physical boundaries on every side; make no axis periodic",
                                   scene.where("domain.periodic"), kind));
  const auto params = scene_hierarchy_params<D>(scene);
  s.h = std::make_unique<Hierarchy<D>>(s.geom, params, ctx.comm());
  s.level = &s.h->set_level(0, chop(BoxList<D>{s.geom.domain}, params.max_box_size, params.blocking_factor));
  return s;
}

INSOptions fluid_options(const Scene& scene) {
  INSOptions o;
  o.scheme = scheme_of(scene.get_string("fluid.advection"));
  o.solver.rel_tol = scene.get_double("solver.rel_tol");
  o.solver.max_iter = static_cast<int>(scene.get_int("solver.max_iterations"));
  o.fringe_width = static_cast<int>(scene.get_int("boundary.fringe_width"));
  o.implicit_predictor_above = scene.get_double("fluid.implicit_predictor_above");
  return o;
}

double fluid_time_step(const Scene& scene, double h, double U) {
  const double dt =
      scene.get_double("time.dt") > 0 ? scene.get_double("time.dt") : scene.get_double("time.cfl") * h / U;
  // With time.cfl_violation = "reduce" the step loop lowers Δt against the actual max|u| instead.
  if (dt * U / h > 1.0 && scene.get_string("time.cfl_violation") != "reduce")
    throw InputError(
        fmt::format("{}: dt = {} gives a Courant number U dt/h = {} above 1; lower time.dt or time.cfl",
                    scene.where("time.dt"), dt, dt * U / h));
  return dt;
}

template <int D>
double advance_fluid(const Scene& scene, RunContext& ctx, INSLevelIntegrator<D>& ins, double dt,
                     double steady_tol, std::int64_t& step, double& t) {
  const Level<D>& level = ins.level();
  const double t_end = scene.get_double("time.end");
  const std::int64_t max_steps = scene.get_int("time.max_steps");
  const std::int64_t ts_every = scene.get_int("output.timeseries_interval");
  TimeSeries& ts =
      ctx.open_timeseries({"step", "t", "dt"}, {"max_du_dt", "max_div_u", "kinetic_energy", "step_wall_s"});
  LevelData<D> prev(level.layout, level.owners, D, 0, level.comm);
  double change = INFINITY;
  CflPolicy cfl(scene);
  while (t < t_end - 1e-12 * dt && (max_steps <= 0 || step < max_steps)) {
    prev.copy_from(ins.velocity(), 0, 0, D);
    dt = cfl.step_dt(ctx, ins, t, dt);
    const auto w0 = std::chrono::steady_clock::now();
    ins.step(t, dt);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    ++step;
    t += dt;
    double c = 0;
    for (int li = 0; li < prev.num_local(); ++li)
      for_each_cell(prev.patch(li).box(), [&](const IntVect<D>& i) {
        for (int k = 0; k < D; ++k)
          c = std::max(c, std::abs(ins.velocity().patch(li)(i, k) - prev.patch(li)(i, k)));
      });
    change = ctx.comm().max(c) / dt;
    const double div = ins.max_divergence();
    if (!std::isfinite(div))
      throw Error(fmt::format("the run diverged at step {}, t = {}: |D·u| is not finite", step, t));
    if (step % ts_every == 0)
      ts.row({static_cast<double>(step), t, dt, change, div, kinetic_energy(ins), wall});
    ctx.progress().update(t, step, dt);
    if (steady_tol > 0 && change < steady_tol) break;
  }
  ctx.progress().finish(t, step, dt);
  Summary& s = ctx.summary();
  s.set_dim(D);
  s.set_levels(1);
  s.set_cells(level.num_cells());
  s.set_steps(step);
  s.set_t_end(t);
  s.set_max_div_u(ins.max_divergence());
  s.set_instrument("max_du_dt", change);
  cfl.record(s);
  return change;
}

template <int D>
double kinetic_energy(const INSLevelIntegrator<D>& ins) {
  const LevelData<D>& u = ins.velocity();
  const double vol = ins.level().geom.cell_volume();
  double e = 0;
  for (int li = 0; li < u.num_local(); ++li)
    for_each_cell(u.patch(li).box(), [&](const IntVect<D>& i) {
      for (int c = 0; c < D; ++c) e += 0.5 * ins.density() * u.patch(li)(i, c) * u.patch(li)(i, c) * vol;
    });
  return ins.level().comm.sum(e);
}

template <int D>
std::vector<double> gather_cells(const LevelData<D>& q, int c, const Level<D>& level) {
  const Box<D>& dom = level.geom.domain;
  std::vector<double> v(static_cast<std::size_t>(dom.num_cells()), 0.0);
  for (int li = 0; li < q.num_local(); ++li)
    for_each_cell(q.patch(li).box(), [&](const IntVect<D>& i) {
      std::int64_t k = 0;
      for (int d = D - 1; d >= 0; --d) k = k * dom.size(d) + (i[d] - dom.lo[d]);
      v[static_cast<std::size_t>(k)] = q.patch(li)(i, c);
    });
  MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_SUM, level.comm.get());
  return v;
}

template <int D>
std::array<ErrorNorms, 2> exact_errors(RunContext& ctx, INSLevelIntegrator<D>& ins,
                                       const std::function<double(const std::array<double, D>&, int)>& u,
                                       const std::function<double(const std::array<double, D>&)>& p) {
  const Level<D>& level = ins.level();
  const auto& g = level.geom;
  const double vol = g.cell_volume(), V = vol * static_cast<double>(g.domain.num_cells());
  // Sums in a fixed order on every rank count: local sums, then one reduction.
  double pm = 0, pem = 0;
  for (int li = 0; li < ins.pressure().num_local(); ++li)
    for_each_cell(ins.pressure().patch(li).box(), [&](const IntVect<D>& i) {
      pm += ins.pressure().patch(li)(i) * vol / V;
      pem += p(g.center(i)) * vol / V;
    });
  pm = ctx.comm().sum(pm), pem = ctx.comm().sum(pem);
  ErrorNorms eu{}, ep{};
  for (int li = 0; li < ins.velocity().num_local(); ++li)
    for_each_cell(ins.velocity().patch(li).box(), [&](const IntVect<D>& i) {
      const auto x = g.center(i);
      double e2 = 0;
      for (int c = 0; c < D; ++c) e2 += std::pow(ins.velocity().patch(li)(i, c) - u(x, c), 2);
      const double e = std::sqrt(e2), q = std::abs(ins.pressure().patch(li)(i) - pm - (p(x) - pem));
      eu.L1 += e * vol, eu.L2 += e2 * vol, eu.max = std::max(eu.max, e);
      ep.L1 += q * vol, ep.L2 += q * q * vol, ep.max = std::max(ep.max, q);
    });
  for (ErrorNorms* n : {&eu, &ep}) {
    n->L1 = ctx.comm().sum(n->L1);
    n->L2 = std::sqrt(ctx.comm().sum(n->L2));
    n->max = ctx.comm().max(n->max);
  }
  ctx.summary().set_error("u", eu);
  ctx.summary().set_error("p", ep);
  return {eu, ep};
}

#define VALVEFLOW_FLUID_SCENE(D)                                                                            \
  template FluidSetup<D> make_fluid_level<D>(const Scene&, RunContext&, const std::string&);                \
  template double advance_fluid<D>(const Scene&, RunContext&, INSLevelIntegrator<D>&, double, double,       \
                                   std::int64_t&, double&);                                                 \
  template double kinetic_energy<D>(const INSLevelIntegrator<D>&);                                          \
  template std::vector<double> gather_cells<D>(const LevelData<D>&, int, const Level<D>&);                  \
  template std::array<ErrorNorms, 2> exact_errors<D>(                                                       \
      RunContext&, INSLevelIntegrator<D>&, const std::function<double(const std::array<double, D>&, int)>&, \
      const std::function<double(const std::array<double, D>&)>&);
VALVEFLOW_FLUID_SCENE(2)
VALVEFLOW_FLUID_SCENE(3)
#undef VALVEFLOW_FLUID_SCENE

}  // namespace valveflow::driver
