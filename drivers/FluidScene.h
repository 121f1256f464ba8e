// What the fluid scenes share (FluidKind.cpp, the fluid kind with or without structures): the hierarchy — one
// level, or with amr.levels > 1 levels over amr.refine_boxes or vorticity tags — and the one
// Navier–Stokes integrator on it (INSHierarchyIntegrator), the integrator options from the scene keys,
// the time step, the stepping loop with its time series and summary, and error norms against an exact
// solution.
#pragma once

#include <cmath>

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

namespace valveflow::driver {

template <int D>
struct FluidSetup {
  amr::Geometry<D> geom;
  std::unique_ptr<amr::Hierarchy<D>> h;
  double finest_dx = 0;                      // smallest spacing of the finest level
  double tag_vorticity = 0;                  // amr.tag_vorticity: refine where |ω| exceeds it (0: no tags)
  std::vector<double> tag_vorticity_levels;  // amr.tag_vorticity_levels: per level (empty: tag_vorticity)
  // The threshold of level l (0: no vorticity tags there).
  double vorticity_threshold(int l) const {
    if (tag_vorticity_levels.empty()) return tag_vorticity;
    return tag_vorticity_levels[std::min<std::size_t>(static_cast<std::size_t>(l),
                                                      tag_vorticity_levels.size() - 1)];
  }
  bool tags_vorticity() const {
    if (tag_vorticity_levels.empty()) return tag_vorticity > 0;
    for (double w : tag_vorticity_levels)
      if (w > 0) return true;
    return false;
  }
};

// The empty hierarchy of a fluid scene: one level, or (amr.levels > 1) levels from amr.refine_boxes or
// from the cells where |ω| exceeds amr.tag_vorticity, made by init_from_scratch (see advance_fluid).
template <int D>
FluidSetup<D> make_fluid_setup(const Scene& scene, RunContext& ctx);

// The integrator of a setup with the boundary bc, initialised with u0, tagging by s.tag_vorticity
// when positive (fluid/VorticityTags.h); advance_fluid makes its levels.
template <int D>
std::unique_ptr<fluid::INSHierarchyIntegrator<D>> make_fluid_hierarchy(
    FluidSetup<D>& s, const fluid::FluidProperties& props, const fluid::INSOptions& options,
    fluid::VelocityBoundary<D> bc, const std::function<double(const std::array<double, D>&, int)>& u0);

// The validation of amr.levels that every fluid kind shares (RunnerInfo::validate, so `valveflow
// check` makes it too): with more than one level, each finer level comes from amr.refine_boxes (a
// region names the finest level that must cover it; the coarser ones follow) or from vorticity tags
// (amr.tag_vorticity) or from an immersed structure's tags; a level that neither gives is an
// InputError naming amr.levels, never a level dropped in silence.
void validate_fluid_levels(const Scene& scene);

// What every fluid kind validates (RunnerInfo::validate): validate_fluid_levels, and a grid that fits
// in memory — the cells of level 0 and of the fixed refine regions at about kFluidBytesPerCell each
// (measured on one level: 0.91–0.95 kB per cell in 2D, 0.93–0.96 kB in 3D; the bound leaves room for
// the composite solvers of a hierarchy; docs/performance.md) against the memory the machine has
// available (MemAvailable of /proc/meminfo), an InputError naming grid.n before anything is allocated.
void validate_fluid_scene(const Scene& scene);
inline constexpr double kFluidBytesPerCell = 1400;
// The same memory check with `extra_cells` more (the finer levels an immersed structure's tags
// make, validate_structure), naming amr.levels beside grid.n when they are what does not fit.
void check_fluid_memory(const Scene& scene, double extra_cells);
// The estimate of validate_fluid_scene: the cells of level 0 and of the fixed refine regions.
double estimated_fluid_cells(const Scene& scene);

// Advection scheme, solver tolerance and boundary.fringe_width.
fluid::INSOptions fluid_options(const Scene& scene);

// Δt from time.dt, else time.cfl·h/U for the velocity scale U; InputError when U Δt/h > 1 unless
// time.cfl_violation = "reduce" (advance_fluid then lowers Δt against the actual max|u|).
double fluid_time_step(const Scene& scene, double h, double U);

// A record: a named group of a module's columns that is also written to DIR/records/NAME.csv (step,
// t, dt, then its columns) every `interval` steps, beside timeseries.csv (docs/cli.md, "Records").
struct RecordGroup {
  std::string name;
  std::size_t first = 0, count = 0;  // its columns among FluidExtras::columns
  std::int64_t interval = 0;         // 0: in timeseries.csv only
};

// What a module of a scene adds to the stepping loop of advance_fluid: instruments appended to each
// row of timeseries.csv (their last values go to summary.json), and a regrid it asks for before a
// step (beside amr.regrid_interval), e.g. a structure that has moved. `values` is called after every
// step, whatever the intervals of the files (accumulators such as the valve's volumes integrate
// there), so it must be cheap beside a step.
struct FluidExtras {
  std::vector<std::string> columns;
  std::function<std::vector<double>()> values;  // one per column
  std::vector<RecordGroup> records;
  std::function<bool()> regrid_due;
  std::function<void(std::int64_t step, double t)> viz;  // with each fluid picture
  double dt_max = INFINITY;      // a bound on Δt (an immersed structure's stable estimate)
  std::function<void()> at_end;  // after the last step of a run that finished
};
// a's columns, values, regrid condition and pictures followed by b's (either may be empty).
FluidExtras merge_extras(FluidExtras a, FluidExtras b);

// Makes the levels (from scratch, or from --restart), then advances to time.end (or time.max_steps)
// in steps of at most dt (FluidRun::plan_fixed; dt is the Δt of the last step on return),
// or until max|Δu|/Δt < steady_tol when that is positive, writing timeseries.csv (kinetic energy,
// levels and cells; regrids every amr.regrid_interval steps) and the common summary entries,
// state_digest included; Δt follows time.cfl_violation (CflPolicy.h). Continues from --restart and
// writes checkpoints (FluidRun.h). Returns the last max|Δu|/Δt.
template <int D>
double advance_fluid(const Scene& scene, RunContext& ctx, fluid::INSHierarchyIntegrator<D>& ins, double& dt,
                     double steady_tol, std::int64_t& step, double& t, const FluidExtras& extras = {});

// Σ ½ρ|u|² V over the uncovered cells of every level (on every rank).
template <int D>
double kinetic_energy(const fluid::INSHierarchyIntegrator<D>& ins);

// The common summary entries of a fluid run after `step` steps, at t: dim, levels, cells, steps,
// t_end, max|D·u| and state_digest (the same on any number of ranks).
template <int D>
void set_run_summary(Summary& s, fluid::INSHierarchyIntegrator<D>& ins, std::int64_t step, double t);

// Values of component c on all cells of the level in domain order, x fastest (on every rank).
template <int D>
std::vector<double> gather_cells(const amr::LevelData<D>& q, int c, const amr::Level<D>& level);

// Volume-weighted L1, L2, max errors of u (vector norm over components) at t and of p (both means
// removed) at tp, against the exact u(x, c) and p(x), over the uncovered cells of the hierarchy
// (composite norms, amr/Composite.h); stored as summary errors "u" and "p".
template <int D>
std::array<ErrorNorms, 2> exact_errors(RunContext& ctx, fluid::INSHierarchyIntegrator<D>& ins,
                                       const std::function<double(const std::array<double, D>&, int)>& u,
                                       const std::function<double(const std::array<double, D>&)>& p);

}  // namespace valveflow::driver
