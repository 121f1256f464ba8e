#include "models/BoundaryModels.h"

#include "amr/Error.h"
#include "amr/Registry.h"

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

Registry<BoundaryModelInfo>& registry() {
  static Registry<BoundaryModelInfo> r([](auto& m) { m["resistance"] = resistance_info(); });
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
