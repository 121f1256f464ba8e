#include "drivers/CflPolicy.h"

#include <algorithm>

namespace valveflow::driver {

CflPolicy::CflPolicy(const Scene& scene)
    : reduce_(scene.get_string("time.cfl_violation") == "reduce"), cfl_(scene.get_double("time.cfl")) {}

template <class Ins>
double CflPolicy::step_dt(RunContext& ctx, const Ins& ins, double t, double dt) {
  if (!reduce_) return dt;
  const double c = ins.courant_number(dt);
  if (!(c > ins.max_cfl())) return dt;
  // time.cfl ≤ 1 = max_cfl by its range, so the new Δt passes the integrator's check.
  const double reduced = std::min(cfl_, ins.max_cfl()) * dt / c;
  ++reductions_;
  ctx.log()("t = {}: dt = {:.6e} gives max|u| dt/h = {:.4f} above {}; dt reduced to {:.6e} (time.cfl = {})",
            t, dt, c, ins.max_cfl(), reduced, cfl_);
  return reduced;
}

void CflPolicy::record(Summary& s) const {
  s.set_instrument("cfl_reductions", static_cast<double>(reductions_));
}

template double CflPolicy::step_dt(RunContext&, const fluid::INSHierarchyIntegrator<2>&, double, double);
template double CflPolicy::step_dt(RunContext&, const fluid::INSHierarchyIntegrator<3>&, double, double);

}  // namespace valveflow::driver
