// What the fluid scenes with physical boundaries share (BoundaryScenes.cpp, Scenes3D.cpp): the uniform
// level, or with amr.levels > 1 a hierarchy over amr.refine_boxes, with every axis non-periodic, the
// integrator options from the scene keys, the time step, the stepping loop with its time series and summary,
// and error norms against an exact solution.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "amr/Hierarchy.h"
#include "drivers/Run.h"
#include "drivers/Scene.h"
#include "fluid/INSHierarchyIntegrator.h"
#include "fluid/INSLevelIntegrator.h"

namespace valveflow::driver {

template <int D>
struct FluidSetup {
  amr::Geometry<D> geom;
  std::unique_ptr<amr::Hierarchy<D>> h;
  const amr::Level<D>* level = nullptr;  // level 0 of a uniform grid; null for a hierarchy
  double finest_dx = 0;                  // smallest spacing of the finest level
  double tag_vorticity = 0;              // amr.tag_vorticity: refine where |ω| exceeds it (0: no tags)
  bool amr() const { return level == nullptr; }
};

// The uniform level of a `kind` scene in D dimensions with every axis non-periodic, or (amr.levels > 1)
// the empty hierarchy whose levels come from amr.refine_boxes, or from the cells where |ω| exceeds
// amr.tag_vorticity, through init_from_scratch (see make_fluid_hierarchy) when allow_amr; InputError
// (naming dim, amr.levels, amr.refine_boxes or domain.periodic) otherwise.
template <int D>
FluidSetup<D> make_fluid_level(const Scene& scene, RunContext& ctx, const std::string& kind,
                               bool allow_amr = false);

// The hierarchy integrator of an amr() setup with the boundary bc, initialised with u0, tagging by
// s.tag_vorticity when positive (fluid/VorticityTags.h); advance_fluid makes its levels.
template <int D>
std::unique_ptr<fluid::INSHierarchyIntegrator<D>> make_fluid_hierarchy(
    FluidSetup<D>& s, const fluid::FluidProperties& props, const fluid::INSOptions& options,
    fluid::VelocityBoundary<D> bc, const std::function<double(const std::array<double, D>&, int)>& u0);

// Advection scheme, solver tolerance and boundary.fringe_width.
fluid::INSOptions fluid_options(const Scene& scene);

// Δt from time.dt, else time.cfl·h/U for the velocity scale U; InputError when U Δt/h > 1 unless
// time.cfl_violation = "reduce" (advance_fluid then lowers Δt against the actual max|u|).
double fluid_time_step(const Scene& scene, double h, double U);

// Advances to time.end (or time.max_steps), or until max|Δu|/Δt < steady_tol when that is positive,
// writing timeseries.csv (with the kinetic energy on one level, the levels and cells on a hierarchy,
// which regrids every amr.regrid_interval steps) and the common summary entries,
// state_digest (u and p) included; Δt follows time.cfl_violation (CflPolicy.h) on one level. Continues
// from --restart and writes checkpoints (FluidRun.h). Returns the last max|Δu|/Δt.
template <int D>
double advance_fluid(const Scene& scene, RunContext& ctx, fluid::INSLevelIntegrator<D>& ins, double dt,
                     double steady_tol, std::int64_t& step, double& t);

template <int D>
double advance_fluid(const Scene& scene, RunContext& ctx, fluid::INSHierarchyIntegrator<D>& ins, double dt,
                     double steady_tol, std::int64_t& step, double& t);

// A digest of the valid cells of `fields` on `level`, box by box in box order (any rank count).
template <int D>
std::string level_digest(const amr::Level<D>& level, const std::vector<const amr::LevelData<D>*>& fields);

// Σ ½ρ|u|² over the level's cells, times the cell volume (on every rank).
template <int D>
double kinetic_energy(const fluid::INSLevelIntegrator<D>& ins);

// The common summary entries of a fluid run after `step` steps, at t: dim, levels, cells, steps,
// t_end, max|D·u| and state_digest (of u and p, the same on any number of ranks).
template <int D>
void set_run_summary(Summary& s, fluid::INSLevelIntegrator<D>& ins, std::int64_t step, double t);
template <int D>
void set_run_summary(Summary& s, fluid::INSHierarchyIntegrator<D>& ins, std::int64_t step, double t);

// Values of component c on all cells of the level in domain order, x fastest (on every rank).
template <int D>
std::vector<double> gather_cells(const amr::LevelData<D>& q, int c, const amr::Level<D>& level);

// Volume-weighted L1, L2, max errors of u (vector norm over components) at t and of p (both means
// removed) at tp, against the exact u(x, c) and p(x); stored as summary errors "u" and "p".
template <int D>
std::array<ErrorNorms, 2> exact_errors(RunContext& ctx, fluid::INSLevelIntegrator<D>& ins,
                                       const std::function<double(const std::array<double, D>&, int)>& u,
                                       const std::function<double(const std::array<double, D>&)>& p);

// The same over the uncovered cells of a hierarchy (composite norms, amr/Composite.h).
template <int D>
std::array<ErrorNorms, 2> exact_errors(RunContext& ctx, fluid::INSHierarchyIntegrator<D>& ins,
                                       const std::function<double(const std::array<double, D>&, int)>& u,
                                       const std::function<double(const std::array<double, D>&)>& p);

}  // namespace valveflow::driver
