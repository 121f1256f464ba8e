// The exact 2D Taylor–Green vortex on a periodic level (ν = 0.01, unit square) and a run of
// INSHierarchyIntegrator (one level) to a given time at CFL 0.5, with its errors: the measure of
// test_taylor_green.cpp and test_taylor_green_long.cpp.
#pragma once

#include <cmath>

#include "fluid/FlowErrors.h"
#include "fluid_levels.h"
#include "one_level_ins.h"
#include "taylor_green_exact.h"

namespace valveflow::fluid::testing::tg_level {
struct Errors {
  double u1, u2, umax, p1, p2, pmax, div;
};

inline Errors run(int n, AdvectionScheme scheme, double t_end) {
  const amr::Level<2> L = periodic_level<2>(n, n / 2);
  FluidProperties props{1.0, tg_nu};
  INSOptions opts;
  opts.scheme = scheme;
  opts.solver.rel_tol = 1e-10;
  valveflow::fluid::testing::OneLevelINS<2> ins(L, props, opts);
  ins.initialize([](const auto& x, int c) { return tg_u(x, c, 0.0); });
  const double h = 1.0 / n;
  const int steps = static_cast<int>(std::ceil(t_end / (0.5 * h)));
  const double dt = t_end / steps;
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  Errors e{};
  const double tp = t_end - 0.5 * dt;  // p^{n+½} after the last step
  const FlowErrors f = flow_errors<2>(
      ins.velocity(), ins.pressure(), L.geom, [&](const auto& x, int c) { return tg_u(x, c, t_end); },
      [&](const auto& x) { return tg_p(x, tp); });
  e.u1 = f.u.L1, e.u2 = f.u.L2, e.umax = f.u.max, e.p1 = f.p.L1, e.p2 = f.p.L2, e.pmax = f.p.max;
  e.div = ins.max_divergence();
  return e;
}

inline double order(double coarse, double fine) { return std::log2(coarse / fine); }
}  // namespace valveflow::fluid::testing::tg_level
