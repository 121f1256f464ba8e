#include "drivers/ClosedForms.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "amr/Error.h"
#include "amr/Registry.h"
#include "drivers/BoundaryKeys.h"
#include "drivers/Scene.h"
#include "drivers/SceneKeys.h"

namespace valveflow::driver {

double Duct::u(double y, double z) const {
  double s = 0;
  for (int m = 1; m <= kTerms; m += 2)
    for (int n = 1; n <= kTerms; n += 2) {
      const double lam = std::pow(m * M_PI / b, 2) + std::pow(n * M_PI / c, 2);
      s +=
          16 * G / (mu * M_PI * M_PI * m * n * lam) * std::sin(m * M_PI * y / b) * std::sin(n * M_PI * z / c);
    }
  return s;
}

double Duct::flux() const {
  double s = 0;
  for (int m = 1; m <= kTerms; m += 2)
    for (int n = 1; n <= kTerms; n += 2) {
      const double lam = std::pow(m * M_PI / b, 2) + std::pow(n * M_PI / c, 2);
      s += 64 * G * b * c / (mu * std::pow(M_PI, 4) * m * m * n * n * lam);
    }
  return s;
}

bool whole_pressure_duct(const Scene& scene) {
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < 2; ++s) {
      const std::string f = "boundary." + face_name(a, s);
      const std::string kind = scene.get_string(f + ".kind");
      if (a == 0 && (kind != "pressure" || scene.get_string(f + ".region") != "whole" ||
                     scene.get_string(f + ".waveform") != "1" || !scene.get_string(f + ".table").empty()))
        return false;
      if (a > 0 && kind != "wall") return false;
    }
  return true;
}

namespace {

// ------------------------------------------------------------------ duct
Duct scene_duct(const Scene& scene) {
  const auto lo = scene.get_doubles("domain.lo"), hi = scene.get_doubles("domain.hi");
  Duct d;
  d.G = (scene.get_double("boundary.x_lo.pressure") - scene.get_double("boundary.x_hi.pressure")) /
        (hi[0] - lo[0]);
  d.mu = scene.get_double("fluid.mu");
  d.b = hi[1] - lo[1];
  d.c = hi[2] - lo[2];
  return d;
}

ClosedFormInfo duct_info() {
  ClosedFormInfo c;
  c.name = "duct";
  c.dim = 3;
  c.doc =
      "steady flow along x in the box's rectangular cross-section, driven by whole-face constant "
      "pressures on the x faces (boundary.x_lo/x_hi.kind = \"pressure\"), walls elsewhere: the double "
      "sine series of u_x, p linear in x; instrument flux_exact";
  c.validate = [](const Scene& scene) {
    const auto per = scene.get_bools("domain.periodic");
    if (std::any_of(per.begin(), per.end(), [](auto p) { return p != 0; }) || !whole_pressure_duct(scene))
      throw InputError(fmt::format(
          "{}: flow.exact = \"duct\" is the flow of a closed box with whole-face constant pressures on both "
          "x faces (boundary.x_lo.kind = boundary.x_hi.kind = \"pressure\") and walls on the others; this "
          "scene's boundaries are not that",
          scene.where("flow.exact")));
  };
  c.make3 = [](const Scene& scene) {
    const Duct d = scene_duct(scene);
    const auto lo = scene.get_doubles("domain.lo");
    const double x0 = lo[0], y0 = lo[1], z0 = lo[2], p_in = scene.get_double("boundary.x_lo.pressure");
    ClosedForm<3> f;
    f.u = [d, y0, z0](const std::array<double, 3>& x, int comp, double) {
      return comp == 0 ? d.u(x[1] - y0, x[2] - z0) : 0.0;
    };
    f.p = [d, x0, p_in](const std::array<double, 3>& x, double) { return p_in - d.G * (x[0] - x0); };
    f.instruments = {{"flux_exact", d.flux()}};
    return f;
  };
  return c;
}

Registry<ClosedFormInfo>& registry() {
  static Registry<ClosedFormInfo> r([](auto& m) { m["duct"] = duct_info(); });
  return r;
}

ClosedFormInfo find_form(const Scene& scene) {
  const std::string name = scene.get_string("flow.exact");
  ClosedFormInfo found;
  if (registry().find(name, found)) return found;
  const std::vector<std::string> names = registry().names();
  const std::string near = suggest(name, names);
  throw InputError(fmt::format(
      "{}: flow.exact names '{}', which is no closed form{}; they are: {}", scene.where("flow.exact"), name,
      near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near), fmt::join(names, ", ")));
}

}  // namespace

std::vector<ClosedFormInfo> closed_forms() { return registry().all(); }

void register_closed_form(ClosedFormInfo info) {
  const std::string name = info.name;
  registry().add(name, std::move(info));
}

void validate_closed_form(const Scene& scene) {
  const ClosedFormInfo c = find_form(scene);
  if (c.dim != 0 && c.dim != scene.dim())
    throw InputError(fmt::format("{}: flow.exact = \"{}\" is a {}D flow; this scene has dim = {}",
                                 scene.where("flow.exact"), c.name, c.dim, scene.dim()));
  if (!scene.get_strings("flow.exact_u").empty() || !scene.get_string("flow.exact_p").empty())
    throw InputError(fmt::format(
        "{}: flow.exact names the closed form '{}'; flow.exact_u and flow.exact_p give formulas instead — "
        "set one or the other",
        scene.where("flow.exact"), c.name));
  if (c.validate) c.validate(scene);
}

template <int D>
ClosedForm<D> scene_closed_form(const Scene& scene) {
  validate_closed_form(scene);
  const ClosedFormInfo c = find_form(scene);
  if constexpr (D == 2)
    return c.make2(scene);
  else
    return c.make3(scene);
}

template ClosedForm<2> scene_closed_form<2>(const Scene&);
template ClosedForm<3> scene_closed_form<3>(const Scene&);

}  // namespace valveflow::driver
