// The 2D Taylor–Green vortex on fixed AMR hierarchies for the tests of INSHierarchyIntegrator: exact
// solution, a run to a given time at CFL 0.5 on the finest spacing, and its composite errors.
#pragma once

#include <cmath>
#include <memory>

#include "amr/Composite.h"
#include "composite_setup.h"
#include "fluid/FlowErrors.h"
#include "fluid/INSHierarchyIntegrator.h"

namespace valveflow::fluid::testing {

constexpr double tg_nu = 0.01;

inline double tg_F(double t) { return std::exp(-8 * M_PI * M_PI * tg_nu * t); }
inline double tg_u(const std::array<double, 2>& x, int c, double t) {
  return c == 0 ? -std::cos(2 * M_PI * x[0]) * std::sin(2 * M_PI * x[1]) * tg_F(t)
                : std::sin(2 * M_PI * x[0]) * std::cos(2 * M_PI * x[1]) * tg_F(t);
}
inline double tg_p(const std::array<double, 2>& x, double t) {
  return -0.25 * (std::cos(4 * M_PI * x[0]) + std::cos(4 * M_PI * x[1])) * tg_F(t) * tg_F(t);
}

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

// Finest spacing of a configuration at a scale.
inline double finest_h(const Config<2>& c, int scale) {
  double h = 1.0 / (c.n0 * scale);
  for (std::size_t l = 0; l < c.boxes.size(); ++l) h /= c.ratios[l];
  return h;
}

struct TGErrors {
  amr::Norms u, p;
  double div = 0;
};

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

}  // namespace valveflow::fluid::testing
