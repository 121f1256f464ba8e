// The parameters of the Navier–Stokes step (INSHierarchyIntegrator.h): the fluid's properties, the
// options of the scheme and its solvers, and the per-stage statistics of a step.
#pragma once

#include "fluid/Advection.h"
#include "fluid/CellPoisson.h"

namespace valveflow::fluid {

struct FluidProperties {
  double rho = 1.0;  // density
  double mu = 0.01;  // dynamic viscosity
};

struct INSOptions {
  AdvectionScheme scheme = AdvectionScheme::godunov_xsppm7;
  PoissonOptions solver;                // every Poisson and Helmholtz solve
  int initial_pressure_iterations = 2;  // first step repeated with the last p^{1/2} as p^{-1/2}
  // Fringe forcing (2.58)–(2.61): κ = ρ/(2Δt) in this many cells next to Dirichlet sides (0: none).
  int fringe_width = 0;
  // Largest advective Courant number max|u|Δt/h a step accepts (the Godunov scheme is stable to 1).
  double max_cfl = 1.0;
  // Viscous number νΔt/h² above which the predictor's viscous term (the q of the face-state tracing)
  // comes from a backward-Euler half step, (I − (Δt/2)νL) w = u, q = w + (Δt/2ρ)(−Gp + f), instead of
  // the explicit q = u + (Δt/2ρ)(−Gp + μLu + f), which multiplies the grid-scale modes of q by
  // 1 − 2DνΔt/h²: in the lid cavity it leaves a non-decaying oscillation at νΔt/h² = 1.3 and blows the
  // first step up from about 4 (docs/verification.md § Stability). Both are O(Δt²) at t^{n+½} and give
  // the same convergence (measured there); the implicit one costs D Helmholtz solves per step, so the
  // explicit one is kept where it was measured to be harmless. 0: always implicit.
  double implicit_predictor_above = 1.0;
  // On a hierarchy of 2+ levels, the composite solves that diagonal scaling does not take are
  // preconditioned by the geometric composite multigrid (CompositeFAC.h); false: by BoomerAMG (for
  // comparisons; docs/performance.md, "Composite multigrid").
  bool composite_multigrid = true;
};

// Solver iterations and time of one step, by stage. The stages do not overlap: advection_s includes the
// prediction of the advective velocity, mac_s its projection, projection_s the projection (2.53).
// ghost_s is the time of the cell ghost fills, which is also counted in the stage each fill belongs to.
struct StepStats {
  int mac_iterations = 0, helmholtz_iterations = 0, projection_iterations = 0, pressure_iterations = 0;
  double advection_s = 0, mac_s = 0, helmholtz_s = 0, projection_s = 0, pressure_s = 0, ghost_s = 0;
};

}  // namespace valveflow::fluid
