// Physical-boundary cases of the Navier–Stokes step on hierarchies (INSHierarchyIntegrator with a
// VelocityBoundary): the exact Taylor–Green vortex of docs/numerics.md §2.2 on [0,1]² with its velocity on
// every side, its composite errors, and a mixed boundary (walls, an inflow region, a traction side).
#pragma once

#include <cmath>
#include <memory>

#include "amr/Composite.h"
#include "composite_setup.h"
#include "fluid/INSHierarchyIntegrator.h"
#include "taylor_green_walls.h"

namespace valveflow::fluid::testing {

// No-slip walls in y, a parabolic inflow over part of x = 0 (the rest a wall), a traction side at
// x = 1 with a pressure that varies in time.
inline VelocityBoundary<2> mixed_boundary(const amr::Geometry<2>& g) {
  VelocityBoundary<2> bc(g);
  BoundaryRegion<2> in;
  in.kind = BoundaryKind::velocity;
  in.shape.kind = RegionShape<2>::Kind::rectangle;
  in.shape.lo = {0.0, 0.25};
  in.shape.hi = {0.0, 0.75};
  in.speed = 1.0;
  in.parabolic = true;
  in.key = "inlet";
  bc.add(0, 0, in);
  BoundaryRegion<2> out;
  out.kind = BoundaryKind::traction;
  out.pressure_fn = [](const std::array<double, 2>& x, double t) { return 0.1 * t * x[1]; };
  out.key = "outlet";
  bc.add(0, 1, out);
  return bc;
}

inline INSOptions tgd_options(AdvectionScheme scheme = AdvectionScheme::godunov_xsppm7) {
  INSOptions o;
  o.scheme = scheme;
  o.solver.rel_tol = 1e-10;
  return o;
}

struct TGDErrors {
  amr::Norms u, p;
  double div = 0;
};

// Composite errors of u at t and of p (both means removed) at t − Δt/2 over uncovered cells.
inline TGDErrors tgd_errors(INSHierarchyIntegrator<2>& ins, double t, double dt) {
  const auto& h = ins.hierarchy();
  const auto& f = ins.fields();
  TGDErrors e;
  e.u = amr::composite_vector_norms<2>(
      h, f, ins.velocity_field(), 0, 2,
      [&](double v, const std::array<double, 2>& x, int c) { return v - tg_walls_u(x, c, t); });
  const double tp = t - 0.5 * dt;
  const double pm = amr::composite_integral<2>(h, f, ins.pressure_field(), 0);
  const double pem =
      amr::composite_integral<2>(h, f, ins.pressure_field(), 0,
                                 [&](double, const std::array<double, 2>& x) { return tg_walls_p(x, tp); });
  e.p = amr::composite_norms<2>(h, f, ins.pressure_field(), 0, [&](double v, const std::array<double, 2>& x) {
    return (v - pm) - (tg_walls_p(x, tp) - pem);
  });
  e.div = ins.max_divergence();
  return e;
}

// The vortex to t_end at Δt = h_finest/2 on configuration c (non-periodic) refined by `scale`.
inline TGDErrors tgd_run(const Config<2>& c, int scale, double t_end, Comm comm = Comm()) {
  auto h = make_hierarchy(c, scale, comm);
  INSHierarchyIntegrator<2> ins(*h, FluidProperties{1.0, tg_walls_nu}, tgd_options(),
                                tg_walls_boundary(h->geometry(0)));
  ins.initialize([](const auto& x, int comp) { return tg_walls_u(x, comp, 0.0); });
  double hf = 1.0 / (c.n0 * scale);
  for (std::size_t l = 0; l < c.boxes.size(); ++l) hf /= c.ratios[l];
  const int steps = static_cast<int>(std::ceil(t_end / (0.5 * hf) - 1e-9));
  const double dt = t_end / steps;
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  return tgd_errors(ins, t_end, dt);
}

}  // namespace valveflow::fluid::testing
