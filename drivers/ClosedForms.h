// Closed forms: exact solutions written in C++ where a formula of the scene file cannot say them — the
// rectangular duct's double sine series — named by the `fluid` kind's key `flow.exact` in place of the
// formulas flow.exact_u / flow.exact_p. Each reads what it needs from the scene (viscosity, box,
// boundary pressures), checks that the scene is the flow it solves (an InputError naming the key
// otherwise) and gives u(x, c, t), p(x, t) and instruments of its own (e.g. the exact flux).
// register_closed_form adds one; the registry is filled on first use.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace valveflow::driver {

class Scene;

template <int D>
struct ClosedForm {
  std::function<double(const std::array<double, D>&, int, double)> u;
  std::function<double(const std::array<double, D>&, double)> p;  // empty: no pressure error
  std::vector<std::pair<std::string, double>> instruments;        // to summary.json
};

struct ClosedFormInfo {
  std::string name, doc;
  int dim = 0;                                 // 2 or 3; 0: either
  std::function<void(const Scene&)> validate;  // InputError naming flow.exact when the scene is not its flow
  std::function<ClosedForm<2>(const Scene&)> make2;
  std::function<ClosedForm<3>(const Scene&)> make3;
};

// The closed forms by name (registered ones included), alphabetical.
std::vector<ClosedFormInfo> closed_forms();
// Adds or replaces a closed form (thread-safe).
void register_closed_form(ClosedFormInfo info);

// The closed form the scene's flow.exact names, after its checks (InputError naming flow.exact for an
// unknown name, another dimension or a scene that is not its flow).
template <int D>
ClosedForm<D> scene_closed_form(const Scene& scene);
void validate_closed_form(const Scene& scene);

// The steady flow along x in the duct of sides b (y) and c (z) under the pressure gradient G = −∂p/∂x:
// μ∇²u = −G with u = 0 on the walls, the double sine series
//   u = Σ_{m,n odd} 16G / (μπ² m n λ_mn) sin(mπy/b) sin(nπz/c),   λ_mn = (mπ/b)² + (nπ/c)²,
// and its flux Q = Σ 64 G b c / (μ π⁴ m² n² λ_mn).
struct Duct {
  double G = 0, mu = 1, b = 1, c = 1;
  static constexpr int kTerms = 199;  // odd m, n up to this: relative truncation below 1e-6
  double u(double y, double z) const;
  double flux() const;
};

// True when the scene's boundary.* keys make the duct: whole-face constant pressures on both x faces,
// walls on the other four.
bool whole_pressure_duct(const Scene& scene);

}  // namespace valveflow::driver
