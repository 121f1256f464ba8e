// What a fluid run, on one level or on a hierarchy, does when a step would exceed the integrator's
// advective Courant limit (INSOptions::max_cfl), the scene key time.cfl_violation:
//   "stop"    the run ends with the integrator's InputError, which names time.dt and time.cfl, before
//             the state is touched (the default);
//   "reduce"  Δt becomes time.cfl·h/max|u| for that step and the ones after it, logged, and counted in
//             summary.json as the instrument cfl_reductions.
#pragma once

#include <cstdint>

#include "drivers/Run.h"
#include "drivers/Scene.h"
#include "fluid/INSHierarchyIntegrator.h"

namespace valveflow::driver {

class CflPolicy {
 public:
  explicit CflPolicy(const Scene& scene);
  bool reduces() const { return reduce_; }
  // The Δt for the step from t: dt, unless "reduce" and max|u|dt/h exceeds the integrator's limit.
  // Ins: fluid::INSHierarchyIntegrator<D> (courant_number, max_cfl).
  template <class Ins>
  double step_dt(RunContext& ctx, const Ins& ins, double t, double dt);
  std::int64_t reductions() const { return reductions_; }
  // Sets the instrument cfl_reductions.
  void record(Summary& s) const;

 private:
  bool reduce_ = false;
  double cfl_ = 0.5;
  std::int64_t reductions_ = 0;
};

}  // namespace valveflow::driver
