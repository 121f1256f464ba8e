#include "drivers/BoundaryKeys.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>

#include "amr/Error.h"
#include "drivers/Expression.h"
#include "drivers/Scene.h"
#include "drivers/SceneHierarchy.h"
#include "models/BoundaryModels.h"
#include "models/TimeFunction.h"

namespace valveflow::driver {

namespace {

std::string key(int axis, int side, const char* leaf) {
  return fmt::format("boundary.{}.{}", face_name(axis, side), leaf);
}

// The keys that only some kinds or regions use, with who uses them.
struct Applies {
  const char* leaf;
  const char* kinds;    // space-separated kinds, "" for every non-wall kind
  const char* regions;  // space-separated regions, "" for every region
};
constexpr Applies kApplies[] = {
    {"region", "", ""},
    {"center", "", "disc"},
    {"radius", "", "disc"},
    {"lo", "", "rectangle"},
    {"hi", "", "rectangle"},
    {"speed", "velocity", ""},
    {"velocity", "velocity", ""},
    {"profile", "velocity", ""},
    {"pressure", "pressure", ""},
    {"flow_rate", "velocity", ""},
    {"velocity_formula", "velocity", ""},
    {"waveform", "velocity pressure", ""},
    {"table", "velocity pressure", ""},
    {"period", "velocity pressure", ""},
    {"model", "velocity pressure", ""},
    {"model_parameters", "velocity pressure", ""},
    {"outside", "velocity pressure", "disc rectangle"},
    {"wall_band", "velocity pressure", "disc rectangle"},
    {"backflow", "velocity pressure", ""},
};

bool given(const Scene& scene, const std::string& k) { return scene.given(k); }

// The time function of face (axis, side) (models/TimeFunction.h): the formula `waveform` in t or the
// CSV `table`, repeated every `period` when that is positive; none for the default waveform "1"
// without a table. Every mistake is an InputError naming the key.
std::optional<models::TimeFunction> face_time_function(const Scene& scene, int a, int s) {
  const std::string kw = key(a, s, "waveform"), kt = key(a, s, "table"), kp = key(a, s, "period");
  const std::string wf = scene.get_string(kw);
  if (wf == "constant" || wf == "sine" || wf == "table")
    throw InputError(
        fmt::format("{}: key '{}' is a formula in t now, not \"{}\": write the factor itself, e.g. \"1\", "
                    "\"1 + 0.5*sin(2*pi*t/0.8)\" or \"ramp(t, 0, 0.05)\", or name a CSV file with '{}'",
                    scene.where(kw), kw, wf, kt));
  std::optional<models::TimeFunction> f;
  if (given(scene, kt)) {
    if (given(scene, kw))
      throw InputError(fmt::format("{}: keys '{}' and '{}' both set; the time factor is a formula or a table",
                                   scene.where(kt), kw, kt));
    f = models::TimeFunction::table(scene.get_file(kt), fmt::format("{}: key '{}'", scene.where(kt), kt));
  } else if (given(scene, kw)) {
    auto fn = [&]() -> std::function<double(double)> {
      if (scene.dim() == 2)
        return [e = std::make_shared<ScalarExpression<2>>(scalar_expression<2>(scene, kw))](double t) {
          return (*e)({0.0, 0.0}, t);
        };
      return [e = std::make_shared<ScalarExpression<3>>(scalar_expression<3>(scene, kw))](double t) {
        return (*e)({0.0, 0.0, 0.0}, t);
      };
    }();
    f = models::TimeFunction::formula(std::move(fn), wf);
  }
  const double period = scene.get_double(kp);
  if (period > 0) {
    if (!f)
      throw InputError(fmt::format("{}: key '{}' repeats the time factor, but '{}' and '{}' give none",
                                   scene.where(kp), kp, kw, kt));
    f = f->periodic(period);
  }
  return f;
}

// The tangential coordinates of key k (dim − 1 entries) placed into a D-array around `axis`.
template <int D>
std::array<double, D> tangential(const Scene& scene, const std::string& k, int axis) {
  const auto& v = scene.get_doubles(k);
  if (v.size() != static_cast<std::size_t>(D - 1))
    throw InputError(
        fmt::format("{}: key '{}' must have {} entries (the coordinates along the face's "
                    "tangential axes, in increasing axis order), got {}",
                    scene.where(k), k, D - 1, v.size()));
  std::array<double, D> x{};
  for (int d = 0, j = 0; d < D; ++d)
    if (d != axis) x[d] = v[j++];
  return x;
}

// The model a face names (models/BoundaryModels.h): one that exists, drives this kind of region and
// gets the right number of valid parameters; it replaces the waveform and, on a pressure region, the
// pressure, and a velocity region takes its profile from `speed` (the model's factor multiplies it).
models::BoundaryModelInfo check_model(const Scene& scene, int a, int s, const std::string& kind) {
  const std::string k = key(a, s, "model"), name = scene.get_string(k);
  models::BoundaryModelInfo m;
  if (!models::find_boundary_model(name, m)) {
    std::vector<std::string> names;
    for (const auto& i : models::boundary_models()) names.push_back(i.name);
    const std::string near = suggest(name, names);
    throw InputError(fmt::format(
        "{}: key '{}' names '{}', which is no boundary model{}; they are: {}", scene.where(k), k, name,
        near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near), fmt::join(names, ", ")));
  }
  if (!listed(m.regions.c_str(), kind))
    throw InputError(fmt::format("{}: key '{}': the model '{}' drives regions of kind \"{}\", not \"{}\"",
                                 scene.where(k), k, name, m.regions, kind));
  const std::string kp = key(a, s, "model_parameters");
  const auto& p = scene.get_doubles(kp);
  if (p.size() != m.parameters.size())
    throw InputError(fmt::format("{}: key '{}': the model '{}' takes {} parameter{} ({}), got {}",
                                 scene.where(given(scene, kp) ? kp : k), kp, name, m.parameters.size(),
                                 m.parameters.size() == 1 ? "" : "s", fmt::join(m.parameters, ", "),
                                 p.size()));
  if (m.check)
    if (const std::string why = m.check(p); !why.empty())
      throw InputError(fmt::format("{}: key '{}': {}", scene.where(kp), kp, why));
  for (const char* leaf : {"waveform", "table", "period", "pressure", "velocity", "velocity_formula"})
    if (given(scene, key(a, s, leaf)))
      throw InputError(fmt::format("{}: key '{}': the model '{}' of this face gives its {}; drop '{}'",
                                   scene.where(key(a, s, leaf)), key(a, s, leaf), name,
                                   kind == "pressure" ? "pressure" : "time factor of `speed`",
                                   key(a, s, leaf)));
  return m;
}

template <int D>
void check_keys(const Scene& scene, bool takes_boundary) {
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < 2; ++s) {
      const std::string kind = scene.get_string(key(a, s, "kind"));
      for (const auto& ap : kApplies) {
        const std::string k = key(a, s, ap.leaf);
        if (!given(scene, k)) continue;
        if (!takes_boundary)
          throw InputError(
              fmt::format("{}: key '{}': scene kind '{}' sets its own boundaries and takes no "
                          "boundary.* keys",
                          scene.where(k), k, scene.kind()));
        if (a >= D)
          throw InputError(fmt::format("{}: key '{}': face {} does not exist in {}D (faces: x_lo … {}_hi)",
                                       scene.where(k), k, face_name(a, s), D, D == 2 ? "y" : "z"));
        const std::string region = scene.get_string(key(a, s, "region"));
        if (kind == "wall" || (*ap.kinds && !listed(ap.kinds, kind)))
          throw InputError(fmt::format("{}: key '{}' does not apply to a face of kind \"{}\"{}",
                                       scene.where(k), k, kind,
                                       *ap.kinds ? fmt::format(" (only to kind \"{}\")", ap.kinds)
                                                 : std::string(" (set boundary.") + face_name(a, s) +
                                                       ".kind to \"velocity\", \"pressure\" or \"slip\")"));
        if (*ap.regions && !listed(ap.regions, region))
          throw InputError(fmt::format("{}: key '{}' does not apply to region \"{}\" (only to region \"{}\")",
                                       scene.where(k), k, region, ap.regions));
      }
      if (given(scene, key(a, s, "kind")) && !takes_boundary)
        throw InputError(
            fmt::format("{}: key '{}': scene kind '{}' sets its own boundaries and takes no "
                        "boundary.* keys",
                        scene.where(key(a, s, "kind")), key(a, s, "kind"), scene.kind()));
      if (a >= D && given(scene, key(a, s, "kind")))
        throw InputError(fmt::format("{}: key '{}': face {} does not exist in {}D",
                                     scene.where(key(a, s, "kind")), key(a, s, "kind"), face_name(a, s), D));
      if (a >= D || kind == "wall" || kind == "slip") continue;
      face_time_function(scene, a, s);
      if (kind == "velocity") {
        std::vector<std::string> set;
        for (const char* leaf : {"speed", "velocity", "flow_rate", "velocity_formula"})
          if (given(scene, key(a, s, leaf))) set.push_back(key(a, s, leaf));
        if (set.size() > 1)
          throw InputError(fmt::format(
              "{}: keys '{}' and '{}' both set; give one of speed (the normal inflow speed), velocity (the "
              "vector), flow_rate (the volume per time) and velocity_formula (formulas in x and t)",
              scene.where(set[1]), set[0], set[1]));
        if (given(scene, key(a, s, "velocity_formula"))) {
          for (const char* leaf : {"waveform", "table", "profile"})
            if (given(scene, key(a, s, leaf)))
              throw InputError(fmt::format(
                  "{}: key '{}' does not apply with '{}' (the formulas give the velocity and its time "
                  "dependence)",
                  scene.where(key(a, s, leaf)), key(a, s, leaf), key(a, s, "velocity_formula")));
          if (D == 2)
            vector_expression<2>(scene, key(a, s, "velocity_formula"));
          else
            vector_expression<3>(scene, key(a, s, "velocity_formula"));
        }
      }
      if (kind == "velocity" && given(scene, key(a, s, "speed")) && given(scene, key(a, s, "velocity")))
        throw InputError(
            fmt::format("{}: keys '{}' and '{}' both set; give the normal inflow speed or the "
                        "velocity vector, not both",
                        scene.where(key(a, s, "velocity")), key(a, s, "speed"), key(a, s, "velocity")));
      if (kind == "velocity" && given(scene, key(a, s, "velocity")) &&
          scene.get_doubles(key(a, s, "velocity")).size() != static_cast<std::size_t>(D))
        throw InputError(fmt::format("{}: key '{}' must have dim = {} entries, got {}",
                                     scene.where(key(a, s, "velocity")), key(a, s, "velocity"), D,
                                     scene.get_doubles(key(a, s, "velocity")).size()));
      if (given(scene, key(a, s, "model"))) check_model(scene, a, s, kind);
      if (given(scene, key(a, s, "model_parameters")) && !given(scene, key(a, s, "model")))
        throw InputError(fmt::format("{}: key '{}' is given but '{}' names no model",
                                     scene.where(key(a, s, "model_parameters")),
                                     key(a, s, "model_parameters"), key(a, s, "model")));
      if (given(scene, key(a, s, "wall_band")) && scene.get_string(key(a, s, "outside")) != "pressure")
        throw InputError(
            fmt::format("{}: key '{}' applies only with {} = \"pressure\" (a wall surrounds the "
                        "region already)",
                        scene.where(key(a, s, "wall_band")), key(a, s, "wall_band"), key(a, s, "outside")));
      if (const std::string bf = scene.get_string(key(a, s, "backflow")); bf != "none") {
        const bool outside = scene.get_string(key(a, s, "outside")) == "pressure";
        if (bf == "outside" && !outside)
          throw InputError(
              fmt::format("{}: key '{}' = \"outside\" needs {} = \"pressure\" (outside its "
                          "region the face is a wall); for the region itself use \"all\"",
                          scene.where(key(a, s, "backflow")), key(a, s, "backflow"), key(a, s, "outside")));
        if (bf == "all" && kind == "velocity" && !outside)
          throw InputError(
              fmt::format("{}: key '{}' applies to pressure regions: this face has none (a "
                          "velocity region with a wall around it)",
                          scene.where(key(a, s, "backflow")), key(a, s, "backflow")));
      }
      const std::string region = scene.get_string(key(a, s, "region"));
      if (region == "disc") {
        tangential<D>(scene, key(a, s, "center"), a);
        if (!(scene.get_double(key(a, s, "radius")) > 0))
          throw InputError(fmt::format("{}: key '{}' must be positive for a disc region",
                                       scene.where(key(a, s, "radius")), key(a, s, "radius")));
      }
      if (region == "rectangle") {
        tangential<D>(scene, key(a, s, "lo"), a);
        tangential<D>(scene, key(a, s, "hi"), a);
      }
    }
  // Regions inside their faces and no net flux through a closed box: VelocityBoundary::validate,
  // whose messages name each region's key and line.
  if (takes_boundary) scene_boundary<D>(scene, scene_geometry<D>(scene)).validate(0.0);
}

}  // namespace

std::string face_name(int axis, int side) {
  return fmt::format("{}_{}", "xyz"[axis], side == 0 ? "lo" : "hi");
}

std::vector<KeyDecl> boundary_keys() {
  std::vector<KeyDecl> keys;
  for (int a = 0; a < 3; ++a)
    for (int s = 0; s < 2; ++s) {
      const std::string f = face_name(a, s);
      const auto k = [&](const char* leaf) { return key(a, s, leaf); };
      keys.push_back(string_key(k("kind"), "wall",
                                fmt::format("face {}: no-slip wall, or a region of prescribed velocity or "
                                            "pressure, or a free-slip wall (no normal flow, no tangential "
                                            "stress: the far field of an external flow), with a no-slip "
                                            "wall around it",
                                            f))
                         .one_of({"wall", "velocity", "pressure", "slip"}));
      keys.push_back(string_key(k("region"), "whole", "where on the face: all of it, a disc or a rectangle")
                         .one_of({"whole", "disc", "rectangle"}));
      keys.push_back(doubles_key(k("center"), {}, "cm", "disc centre: the dim − 1 tangential coordinates"));
      keys.push_back(double_key(k("radius"), 0.0, "cm", "disc radius").in(Range::at_least(0)));
      keys.push_back(
          doubles_key(k("lo"), {}, "cm", "rectangle lower corner: the dim − 1 tangential coordinates"));
      keys.push_back(
          doubles_key(k("hi"), {}, "cm", "rectangle upper corner: the dim − 1 tangential coordinates"));
      keys.push_back(
          double_key(k("speed"), 0.0, "cm/s",
                     "velocity: inflow speed into the domain along the normal (peak of a parabolic "
                     "profile)"));
      keys.push_back(doubles_key(k("velocity"), {}, "cm/s",
                                 "velocity: the full velocity vector (dim entries) instead of `speed`"));
      keys.push_back(string_key(k("profile"), "uniform",
                                "velocity: uniform, or parabolic (1 − (r/R)² in a disc, Π(1 − s²) in a "
                                "rectangle or across the whole face)")
                         .one_of({"uniform", "parabolic"}));
      keys.push_back(double_key(k("pressure"), 0.0, "dyn/cm^2",
                                "pressure: the prescribed pressure (normal "
                                "traction −p, zero tangential velocity)"));
      keys.push_back(double_key(k("flow_rate"), 0.0, "cm^3/s (2D: cm^2/s)",
                                "velocity: the volume per time into the domain, instead of `speed`: the "
                                "profile scaled so that its flux over the region's faces is flow_rate × the "
                                "time factor"));
      keys.push_back(strings_key(k("velocity_formula"), {},
                                 "velocity: dim formulas in x, y, z, t (cm/s) of the velocity on the "
                                 "region, instead of `speed` (no waveform, table or profile with it)"));
      keys.push_back(string_key(k("waveform"), "1",
                                "time factor of the speed, velocity, flow rate or pressure: a formula in t "
                                "(see *Formulas*), e.g. \"ramp(t, 0, 0.05)\" or \"1 + 0.2*sin(2*pi*t)\""));
      keys.push_back(string_key(k("table"), "",
                                "time factor from a CSV file of t,value rows (linear in between, end values "
                                "held), relative to the scene file, instead of `waveform`")
                         .file_path());
      keys.push_back(double_key(k("period"), 0.0, "s",
                                "repeat the time factor (waveform or table) every period: f(mod(t, period)); "
                                "0: no repeat")
                         .in(Range::at_least(0)));
      keys.push_back(
          string_key(k("model"), "",
                     "a reduced model that gives the region's pressure (pressure) or the factor of "
                     "its `speed` (velocity) each step, fed the flow rate through the face: "
                     "resistance, or one registered in C++ (see *Boundary models*); empty: none"));
      keys.push_back(doubles_key(k("model_parameters"), {}, "-",
                                 "the model's parameters, in the order *Boundary models* gives them"));
      keys.push_back(string_key(k("outside"), "wall",
                                "what the face is outside its disc or rectangle: a no-slip wall, or zero "
                                "pressure (traction-free: the fluid around a vessel, paper §4.2)")
                         .one_of({"wall", "pressure"}));
      keys.push_back(double_key(k("wall_band"), 0.0, "cm",
                                "with outside = \"pressure\": a no-slip band this wide around the region "
                                "(the vessel's end)")
                         .in(Range::at_least(0)));
      keys.push_back(string_key(k("backflow"), "none",
                                "stabilize inflow through the face's pressure parts (docs/numerics.md "
                                "§9.3): where fluid enters, the pressure is p − ρ(u·n)²/2, so that it "
                                "brings in no energy the prescribed pressure does not give it: none, only "
                                "the part outside the region (outside = \"pressure\"), or all of them")
                         .one_of({"none", "outside", "all"}));
    }
  keys.push_back(int_key("boundary.fringe_width", 0, "cells",
                         "cells next to prescribed-velocity sides forced towards the boundary velocity "
                         "(paper (2.58)–(2.61)); 0: none")
                     .in(Range::closed(0, 8)));
  return keys;
}

std::function<double(double)> face_waveform(const Scene& scene, int axis, int side) {
  auto f = face_time_function(scene, axis, side);
  if (!f) return {};
  return [f = std::move(*f)](double t) { return f(t); };
}

void validate_boundary_keys(const Scene& scene, bool takes_boundary) {
  if (scene.dim() == 2)
    check_keys<2>(scene, takes_boundary);
  else
    check_keys<3>(scene, takes_boundary);
}

template <int D>
fluid::VelocityBoundary<D> scene_boundary(const Scene& scene, const amr::Geometry<D>& geom) {
  using fluid::BoundaryKind;
  using Shape = fluid::RegionShape<D>;
  fluid::VelocityBoundary<D> bc(geom);
  for (int a = 0; a < D; ++a)
    for (int s = 0; s < 2; ++s) {
      const std::string kind = scene.get_string(key(a, s, "kind"));
      if (kind == "wall") continue;
      fluid::BoundaryRegion<D> r;
      r.key = fmt::format("{}: key 'boundary.{}'", scene.where(key(a, s, "kind")), face_name(a, s));
      const std::string region = scene.get_string(key(a, s, "region"));
      if (region == "disc") {
        r.shape.kind = Shape::Kind::disc;
        r.shape.center = tangential<D>(scene, key(a, s, "center"), a);
        r.shape.radius = scene.get_double(key(a, s, "radius"));
      } else if (region == "rectangle") {
        r.shape.kind = Shape::Kind::rectangle;
        r.shape.lo = tangential<D>(scene, key(a, s, "lo"), a);
        r.shape.hi = tangential<D>(scene, key(a, s, "hi"), a);
      } else if (scene.get_string(key(a, s, "profile")) == "parabolic") {
        // A parabola across the whole face: the rectangle that is the face.
        r.shape.kind = Shape::Kind::rectangle;
        r.shape.lo = geom.prob_lo;
        r.shape.hi = geom.prob_hi;
      }
      if (kind == "slip") {
        r.kind = BoundaryKind::slip;
        bc.add(a, s, std::move(r));
        continue;
      }
      r.waveform = face_waveform(scene, a, s);
      if (!scene.get_string(key(a, s, "model")).empty())
        r.model = check_model(scene, a, s, kind).make(scene.get_doubles(key(a, s, "model_parameters")));
      const std::string backflow = scene.get_string(key(a, s, "backflow"));
      if (kind == "pressure") {
        r.kind = BoundaryKind::traction;
        r.stabilize_backflow = backflow == "all";
        r.pressure = scene.get_double(key(a, s, "pressure"));
        if (r.waveform) {
          const double p = r.pressure;
          r.pressure_fn = [p, w = r.waveform](const std::array<double, D>&, double t) { return p * w(t); };
        }
      } else {
        r.kind = BoundaryKind::velocity;
        r.parabolic = scene.get_string(key(a, s, "profile")) == "parabolic";
        const auto& vel = scene.get_doubles(key(a, s, "velocity"));
        if (given(scene, key(a, s, "velocity_formula"))) {
          r.velocity = [e = vector_expression<D>(scene, key(a, s, "velocity_formula"))](
                           const std::array<double, D>& x, int c, double t) { return e(x, c, t); };
        } else if (given(scene, key(a, s, "flow_rate"))) {
          const double q = scene.get_double(key(a, s, "flow_rate"));
          const double area = bc.profile_integral(a, s, r.shape, r.parabolic);
          if (!(area > 0))
            throw InputError(
                fmt::format("{}: key '{}': the region holds no boundary face of the grid, so no "
                            "profile can carry a flow rate",
                            scene.where(key(a, s, "flow_rate")), key(a, s, "flow_rate")));
          r.speed = q / area;
        } else if (!vel.empty()) {
          std::array<double, D> v{};
          for (int d = 0; d < D; ++d) v[d] = vel[d];
          const Shape shape = r.shape;
          const bool par = r.parabolic;
          r.velocity = [v, shape, par, a, w = r.waveform](const std::array<double, D>& x, int c, double t) {
            return v[c] * (par ? shape.parabola(x, a) : 1.0) * (w ? w(t) : 1.0);
          };
        } else {
          r.speed = scene.get_double(key(a, s, "speed"));
        }
      }
      if (scene.get_string(key(a, s, "outside")) == "pressure") {
        // Regions added later win: zero pressure over the face, the wall band, then the region.
        fluid::BoundaryRegion<D> rest;
        rest.kind = BoundaryKind::traction;
        rest.stabilize_backflow = backflow != "none";
        rest.key = fmt::format("{}: key '{}'", scene.where(key(a, s, "outside")), key(a, s, "outside"));
        bc.add(a, s, rest);
        if (const double w = scene.get_double(key(a, s, "wall_band")); w > 0) {
          fluid::BoundaryRegion<D> band;
          band.kind = BoundaryKind::wall;
          band.key = fmt::format("{}: key '{}'", scene.where(key(a, s, "wall_band")), key(a, s, "wall_band"));
          band.shape = r.shape;
          band.shape.radius += w;
          for (int d = 0; d < D; ++d) {
            if (d == a || band.shape.kind != Shape::Kind::rectangle) continue;
            band.shape.lo[d] = std::max(band.shape.lo[d] - w, geom.prob_lo[d]);
            band.shape.hi[d] = std::min(band.shape.hi[d] + w, geom.prob_hi[d]);
          }
          bc.add(a, s, band);
        }
      }
      bc.add(a, s, std::move(r));
    }
  return bc;
}

template fluid::VelocityBoundary<2> scene_boundary(const Scene&, const amr::Geometry<2>&);
template fluid::VelocityBoundary<3> scene_boundary(const Scene&, const amr::Geometry<3>&);

}  // namespace valveflow::driver
