// The 2D Taylor–Green vortex on fixed AMR hierarchies for the tests of INSHierarchyIntegrator: exact
// solution, a run to a given time at CFL 0.5 on the finest spacing, and its composite errors.
#pragma once

#include <cmath>
#include <memory>

#include "amr/Composite.h"
#include "composite_setup.h"
#include "fluid/FlowErrors.h"
#include "fluid/INSHierarchyIntegrator.h"
#include "taylor_green_exact.h"

namespace valveflow::fluid::testing {

inline Config<2> periodic(Config<2> c) {
  c.periodic = {true, true};
  return c;
}

inline INSOptions tg_options(AdvectionScheme scheme) {
  INSOptions o;
  o.scheme = scheme;
  o.solver.rel_tol = 1e-10;
  return o;
}

// Level 1 over [1/4, 3/4]², level 2 over [3/8, 5/8]², ratio 2 each (coarsest 8 cells at scale 1).
inline Config<2> three_levels() {
  Config<2> c;
  c.n0 = 8;
  c.ratios = {2, 2};
  c.boxes = {{amr::Box<2>({2, 2}, {5, 5})}, {amr::Box<2>({6, 6}, {9, 9})}};
  return c;
}

// Finest spacing of a configuration at a scale.
inline double finest_h(const Config<2>& c, int scale) {
  double h = 1.0 / (c.n0 * scale);
  for (std::size_t l = 0; l < c.boxes.size(); ++l) h /= c.ratios[l];
  return h;
}

struct TGErrors {
  amr::Norms u, p;
  double div = 0;
  // max|D·u| of the exact velocity at t on the same hierarchy: the composite divergence's own
  // truncation error, O(h) at coarse cells beside a coarse–fine interface that the flow crosses.
  double exact_div = 0;
};

// max over the composite grid of |D·u| for the exact Taylor–Green velocity at t.
inline double tg_exact_divergence(const amr::Hierarchy<2>& h, double t) {
  amr::FieldSet<2> fs(h);
  const int fu = fs.add({"u", 2, 1, amr::RefineLimiter::none, {}});
  const int fd = fs.add({"div", 1, 0, amr::RefineLimiter::none, {}});
  for (int l = 0; l < h.num_levels(); ++l) {
    fs.make_level(l, h.level(l));
    fs(fu, l).set(h.level(l).geom, [t](const std::array<double, 2>& x, int c) { return tg_u(x, c, t); });
  }
  composite_divergence<2>(h, level_fields(fs, fu), 0, level_fields(fs, fd), 0, {}, t);
  return amr::composite_norms(h, fs, fd, 0).max;
}

// Composite errors of u (vector) at t and of p (both means removed) at t − Δt/2.
inline TGErrors tg_errors(INSHierarchyIntegrator<2>& ins, double t, double dt) {
  const double tp = t - 0.5 * dt;
  const FlowErrors fe = flow_errors<2>(
      ins.hierarchy(), ins.fields(), ins.velocity_field(), ins.pressure_field(),
      [&](const std::array<double, 2>& x, int c) { return tg_u(x, c, t); },
      [&](const std::array<double, 2>& x) { return tg_p(x, tp); });
  TGErrors e;
  e.u = fe.u;
  e.p = fe.p;
  e.div = ins.max_divergence();
  e.exact_div = tg_exact_divergence(ins.hierarchy(), t);
  return e;
}

struct TGRun {
  std::unique_ptr<amr::Hierarchy<2>> h;
  std::unique_ptr<INSHierarchyIntegrator<2>> ins;
  double dt = 0;
  int steps = 0;
};

inline TGRun tg_setup(const Config<2>& c, int scale, AdvectionScheme scheme, double t_end,
                      Comm comm = Comm()) {
  TGRun r;
  r.h = make_hierarchy(periodic(c), scale, comm);
  r.ins = std::make_unique<INSHierarchyIntegrator<2>>(*r.h, FluidProperties{1.0, tg_nu}, tg_options(scheme));
  r.ins->initialize([](const auto& x, int comp) { return tg_u(x, comp, 0.0); });
  r.steps = static_cast<int>(std::ceil(t_end / (0.5 * finest_h(c, scale)) - 1e-9));
  r.dt = t_end / r.steps;
  return r;
}

inline TGErrors tg_run(const Config<2>& c, int scale, AdvectionScheme scheme, double t_end) {
  TGRun r = tg_setup(c, scale, scheme, t_end);
  for (int s = 0; s < r.steps; ++s) r.ins->step(s * r.dt, r.dt);
  return tg_errors(*r.ins, t_end, r.dt);
}

// The largest differences of u and p, and max|u|, between a run distributed over the ranks (`par`)
// and the same run held whole on every rank (`one`, on MPI_COMM_SELF), over the valid cells of every
// level: the measure of the 2-rank tests.
struct RankDifferences {
  double du = 0, dp = 0, umax = 0;
};
inline RankDifferences rank_differences(const INSHierarchyIntegrator<2>& par,
                                        const INSHierarchyIntegrator<2>& one) {
  RankDifferences r;
  for (int l = 0; l < par.hierarchy().num_levels(); ++l) {
    const amr::LevelData<2>& u = par.fields()(par.velocity_field(), l);
    const amr::LevelData<2>& u1 = one.fields()(one.velocity_field(), l);
    const amr::LevelData<2>& p = par.fields()(par.pressure_field(), l);
    const amr::LevelData<2>& p1 = one.fields()(one.pressure_field(), l);
    for (int li = 0; li < u.num_local(); ++li) {
      const int lj = u1.local_index(u.box_index(li));
      if (lj < 0) {  // `one` must hold every box
        r.du = r.dp = INFINITY;
        continue;
      }
      amr::for_each_cell(u.patch(li).box(), [&](const amr::IntVect<2>& i) {
        for (int k = 0; k < 2; ++k) {
          r.du = std::max(r.du, std::abs(u.patch(li)(i, k) - u1.patch(lj)(i, k)));
          r.umax = std::max(r.umax, std::abs(u.patch(li)(i, k)));
        }
        r.dp = std::max(r.dp, std::abs(p.patch(li)(i) - p1.patch(lj)(i)));
      });
    }
  }
  const Comm comm = par.fields()(par.velocity_field(), 0).comm();
  r.du = comm.max(r.du), r.dp = comm.max(r.dp), r.umax = comm.max(r.umax);
  return r;
}

}  // namespace valveflow::fluid::testing
