// Reduced models of the circulation that drive a boundary region (fluid/BoundaryModel.h), and the
// registry through which a scene file names them: `boundary.FACE.model = "NAME"` with
// `boundary.FACE.model_parameters = [...]` (drivers/BoundaryKeys.cpp). Each model registers its name,
// its parameters (names with units, for the docs and the messages), a check of their values and a
// factory; register_boundary_model adds one of one's own (docs/extending.md). The registry is filled on
// first use with the models of this directory:
//   resistance   p = R·Q, the pressure of an outlet proportional to its outflow (one parameter R);
//   windkessel3  the three-element Windkessel with a pre-pressurization ramp (models/Circulation.h);
//   ventricle    a ventricular pressure of ramps, repeated every beat (models/Circulation.h).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fluid/BoundaryModel.h"

namespace valveflow::models {

// p = R·Q: the pressure of a traction region proportional to the outflow through it, lagged by one step
// (docs/numerics.md §5.1): value(t) is R times the flux of the last advance, p0 before the first.
class ResistanceModel : public fluid::BoundaryModel {
 public:
  explicit ResistanceModel(double R, double p0 = 0.0) : R_(R), p_(p0) {}
  double value(double /*t*/) const override { return p_; }
  void advance(double /*t*/, double /*dt*/, double Q) override {
    Q_ = Q;
    p_ = R_ * Q;
  }
  std::vector<double> state() const override { return {p_, Q_}; }
  void set_state(const std::vector<double>& s) override;
  double resistance() const { return R_; }
  double flux() const { return Q_; }

 private:
  double R_, p_, Q_ = 0.0;
};

struct BoundaryModelInfo {
  std::string name, doc;
  std::vector<std::string> parameters;  // "R (dyn s/cm^5)", ... in the order of model_parameters
  std::string regions = "pressure";     // the region kinds it can drive: "pressure", "velocity" or both
  // Why these parameter values are refused ("" when they are fine); called with the right count.
  std::function<std::string(const std::vector<double>&)> check;
  std::function<std::shared_ptr<fluid::BoundaryModel>(const std::vector<double>&)> make;
};

// Every registered model, alphabetical.
std::vector<BoundaryModelInfo> boundary_models();
// The model of that name, or false (thread-safe).
bool find_boundary_model(const std::string& name, BoundaryModelInfo& out);
// Adds or replaces a model (thread-safe).
void register_boundary_model(BoundaryModelInfo info);

}  // namespace valveflow::models
