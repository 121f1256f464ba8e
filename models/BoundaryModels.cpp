#include "models/BoundaryModels.h"

#include "amr/Error.h"
#include "amr/Registry.h"
#include "models/Circulation.h"

namespace valveflow::models {

void ResistanceModel::set_state(const std::vector<double>& s) {
  if (s.size() != 2)
    throw InputError("a resistance model's state has 2 numbers (p, Q), got " + std::to_string(s.size()));
  p_ = s[0];
  Q_ = s[1];
}

namespace {

BoundaryModelInfo resistance_info() {
  BoundaryModelInfo m;
  m.name = "resistance";
  m.doc =
      "p = R·Q, the pressure of an outlet proportional to the flow rate out through it (lagged by one step)";
  m.parameters = {"R (dyn s/cm^5)"};
  m.regions = "pressure";
  m.check = [](const std::vector<double>& p) {
    return p[0] >= 0 ? std::string() : std::string("the resistance R must not be negative");
  };
  m.make = [](const std::vector<double>& p) { return std::make_shared<ResistanceModel>(p[0]); };
  return m;
}

BoundaryModelInfo windkessel3_info() {
  BoundaryModelInfo m;
  m.name = "windkessel3";
  m.doc =
      "the three-element Windkessel C dP_Wk/dt = Q − P_Wk/R_p, p = P_Wk + R_c·Q at an outlet (trapezoidal "
      "rule, lagged by one step); with ramp_end > ramp_start p rises linearly from 0 to P_Wk0 between them "
      "(pre-pressurization) and the Windkessel starts after";
  m.parameters = {"R_c (dyn s/cm^5)", "R_p (dyn s/cm^5)", "C (cm^5/dyn)",
                  "P_Wk0 (dyn/cm^2)", "ramp_start (s)",   "ramp_end (s)"};
  m.regions = "pressure";
  m.check = windkessel3_problem;
  m.make = [](const std::vector<double>& p) {
    return std::make_shared<Windkessel3>(Windkessel3::Parameters{p[0], p[1], p[2], p[3], p[4], p[5]});
  };
  return m;
}

BoundaryModelInfo ventricle_info() {
  BoundaryModelInfo m;
  m.name = "ventricle";
  m.doc =
      "a ventricular pressure: P_max·(0 → 1 over t_rise, 1 for t_hold, 1 → 0 over t_fall), 0 before "
      "start, repeated every period from start (period 0: once); records the volume it ejects";
  m.parameters = {"P_max (dyn/cm^2)", "t_rise (s)", "t_hold (s)", "t_fall (s)", "period (s)", "start (s)"};
  m.regions = "pressure";
  m.check = ventricle_problem;
  m.make = [](const std::vector<double>& p) {
    return std::make_shared<PressureSource>(PressureSource::Parameters{p[0], p[1], p[2], p[3], p[4], p[5]});
  };
  return m;
}

Registry<BoundaryModelInfo>& registry() {
  static Registry<BoundaryModelInfo> r([](auto& m) {
    m["resistance"] = resistance_info();
    m["windkessel3"] = windkessel3_info();
    m["ventricle"] = ventricle_info();
  });
  return r;
}

}  // namespace

std::vector<BoundaryModelInfo> boundary_models() { return registry().all(); }

bool find_boundary_model(const std::string& name, BoundaryModelInfo& out) {
  return registry().find(name, out);
}

void register_boundary_model(BoundaryModelInfo info) {
  const std::string name = info.name;
  registry().add(name, std::move(info));
}

}  // namespace valveflow::models
