#include "models/BoundaryModels.h"

#include <map>
#include <mutex>

#include "amr/Error.h"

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

struct Registry {
  std::mutex mutex;
  std::map<std::string, BoundaryModelInfo> models;
  Registry() { models["resistance"] = resistance_info(); }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

std::vector<BoundaryModelInfo> boundary_models() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<BoundaryModelInfo> v;
  for (const auto& [n, m] : r.models) v.push_back(m);
  return v;
}

bool find_boundary_model(const std::string& name, BoundaryModelInfo& out) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  const auto it = r.models.find(name);
  if (it == r.models.end()) return false;
  out = it->second;
  return true;
}

void register_boundary_model(BoundaryModelInfo info) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  const std::string name = info.name;
  r.models[name] = std::move(info);
}

}  // namespace valveflow::models
