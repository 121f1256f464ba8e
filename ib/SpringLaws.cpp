// The registry of spring tension laws (ib/Structure.h): 0 linear, 1 exponential, 2 cable, others
// registered.
#include <fmt/format.h>

#include <cmath>
#include <map>
#include <mutex>

#include "ib/Structure.h"

namespace valveflow::ib {

namespace {

// Law 0: T = k(ℓ − L₀), E = ½k(ℓ − L₀)².
double linear_tension(double len, double k, double rest, const double*) { return k * (len - rest); }
double linear_energy(double len, double k, double rest, const double*) {
  return 0.5 * k * (len - rest) * (len - rest);
}

// Law 1: T = k L₀ (e^{aε} − 1)/a, ε = (ℓ − L₀)/L₀; E = ∫ T dℓ = k L₀²/a ((e^{aε} − 1)/a − ε).
// The slope at ε = 0 is k (the linear spring's); it stiffens like collagen as the fiber stretches.
double exp_tension(double len, double k, double rest, const double* p) {
  const double a = p[0], eps = (len - rest) / rest;
  return k * rest * std::expm1(a * eps) / a;
}
double exp_energy(double len, double k, double rest, const double* p) {
  const double a = p[0], eps = (len - rest) / rest;
  return k * rest * rest / a * (std::expm1(a * eps) / a - eps);
}
std::string exp_check(double, double rest, const double* p) {
  if (!(rest > 0)) return "the exponential law needs a rest length > 0";
  if (!(p[0] > 0)) return fmt::format("the exponential law's parameter a must be > 0, found {}", p[0]);
  return "";
}

// Law 2, a cable: the linear law in tension and nothing in compression, T = k max(ℓ − L₀, 0),
// E = ½k max(ℓ − L₀, 0)²: a chord or tether that goes slack when its ends come closer than L₀.
double cable_tension(double len, double k, double rest, const double*) {
  return len > rest ? k * (len - rest) : 0.0;
}
double cable_energy(double len, double k, double rest, const double*) {
  return len > rest ? 0.5 * k * (len - rest) * (len - rest) : 0.0;
}

struct Registry {
  std::mutex m;
  std::map<int, SpringLaw> laws;
  Registry() {
    laws[0] = SpringLaw{"linear", 0, linear_tension, linear_energy, nullptr};
    laws[1] = SpringLaw{"exponential", 1, exp_tension, exp_energy, exp_check};
    laws[2] = SpringLaw{"cable", 0, cable_tension, cable_energy, nullptr};
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

const SpringLaw& spring_law(int index) {
  {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.m);
    if (const auto it = r.laws.find(index); it != r.laws.end()) return it->second;
  }
  throw InputError(fmt::format("spring law {} is not known; the laws are {}", index, known_spring_laws()));
}

std::string known_spring_laws() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.m);
  std::string known;
  for (const auto& [i, law] : r.laws)
    known += fmt::format("{}{} ({})", known.empty() ? "" : ", ", i, law.name);
  return known;
}

bool has_spring_law(int index) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.m);
  return r.laws.count(index) > 0;
}

void register_spring_law(int index, SpringLaw law) {
  if (!law.tension || !law.energy || law.params < 0 || law.params > kMaxLawParams)
    throw InputError(fmt::format("spring law {} ('{}'): needs a tension, an energy and 0 to {} parameters",
                                 index, law.name, kMaxLawParams));
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.m);
  if (!r.laws.emplace(index, std::move(law)).second)
    throw InputError(fmt::format("spring law {} is already registered ('{}')", index, r.laws[index].name));
}

}  // namespace valveflow::ib
