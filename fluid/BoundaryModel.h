// BoundaryModel: a stateful model that gives a boundary region its datum — the pressure of a traction
// region, or the factor of the profile (in place of the waveform) of a prescribed-velocity region — and
// is fed the flow rate through that region after every step: a Windkessel at an outlet, a resistance,
// a pressure source with a valve model. A region gets one through BoundaryRegion::model; the
// integrator (INSHierarchyIntegrator) measures the flux and advances it, and checkpoints its state.
//
// Coupling (docs/numerics.md §5.1): explicit and lagged by one step. During the step from t^n to t^{n+1} the
// model answers value(t) for the times the step asks (t^{n−½}, t^{n+½}, t^{n+1}) from its state after
// the previous step; then advance(t^{n+1}, Δt, Q^{n+1}) with the flux just computed. A model may keep
// the values it gave and interpolate in them for times before its last advance.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace valveflow::fluid {

class BoundaryModel {
 public:
  virtual ~BoundaryModel() = default;
  // The region's datum at time t.
  virtual double value(double t) const = 0;
  // After the step of length dt that ended at t; Q is the volume flux out of the domain through the
  // region at t (positive for outflow).
  virtual void advance(double t, double dt, double Q) = 0;
  // Everything that advance() depends on, for checkpoints and state_digest; set_state takes what
  // state() gave (InputError when its size is not the model's).
  virtual std::vector<double> state() const = 0;
  virtual void set_state(const std::vector<double>& s) = 0;
  // Named quantities of its state for the time series (a Windkessel's capacitor pressure, a source's
  // ejected volume), as (name, value); the names must not change during a run. None by default.
  virtual std::vector<std::pair<std::string, double>> records() const { return {}; }
};

}  // namespace valveflow::fluid
