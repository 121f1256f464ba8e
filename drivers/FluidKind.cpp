// fluid: a flow composed in its scene file, without C++. Initial velocity and pressure, a body force and
// an exact solution are formulas in x, y, z and t with the [constants] of the scene (drivers/Expression.h);
// the boundaries are the boundary.* regions, or the exact velocity on every non-periodic side; the
// hierarchy, time step, checkpoints and outputs are those of every fluid scene (FluidScene.h). The
// force joins the step as a ForceSource of the integrator (fluid/StepExtensions.h), evaluated at
// t^{n+½} at the cell centres of every level.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>

#include "amr/Composite.h"
#include "amr/Loop.h"
#include "drivers/BoundaryKeys.h"
#include "drivers/ClosedForms.h"
#include "drivers/Expression.h"
#include "drivers/FluidOutputs.h"
#include "drivers/FluidScene.h"
#include "drivers/FluxPlanes.h"
#include "drivers/Ghia.h"
#include "drivers/Markers.h"
#include "drivers/Runners.h"
#include "drivers/Scene.h"
#include "drivers/SceneHierarchy.h"
#include "drivers/StructureModule.h"
#include "drivers/ValveRecords.h"
#include "fluid/FlowErrors.h"
#include "fluid/StepExtensions.h"

namespace valveflow::driver {

namespace {

using namespace amr;
using namespace fluid;

// f^{n+½} = flow.force at the cell centres, at t + Δt/2.
template <int D>
class FormulaForce : public ForceSource<D> {
 public:
  explicit FormulaForce(VectorExpression<D> f) : f_(std::move(f)) {}
  void add_force(const Hierarchy<D>& h, const LevelFields<D>& f, double t, double dt) override {
    const double th = t + 0.5 * dt;
    for (int l = 0; l < h.num_levels(); ++l) {
      const Geometry<D>& g = h.geometry(l);
      LevelData<D>& F = *f[l];
      for (int li = 0; li < F.num_local(); ++li)
        for (int c = 0; c < D; ++c)
          for_each_cell(F.patch(li).box(),
                        [&](const IntVect<D>& i) { F.patch(li)(i, c) += f_(g.center(i), c, th); });
    }
  }

 private:
  VectorExpression<D> f_;
};

// The time-series columns of the regions driven by boundary models (boundary.FACE.model):
// FACE_model_value (the pressure or inflow factor the model answers now) and FACE_model_outflow (the
// flow rate out of the domain through the face).
template <int D>
FluidExtras model_records(const VelocityBoundary<D>& bc, INSHierarchyIntegrator<D>& ins) {
  struct Face {
    int axis, side;
    std::shared_ptr<BoundaryModel> model;
    const BoundaryRegion<D>* region;  // in bc
  };
  std::vector<Face> faces;
  FluidExtras x;
  bc.for_each_region([&](int a, int s, const BoundaryRegion<D>& r) {
    if (!r.model) return;
    faces.push_back({a, s, r.model, &r});
    x.columns.push_back(face_name(a, s) + "_model_value");
    x.columns.push_back(face_name(a, s) + "_model_outflow");
    for (const auto& [name, value] : r.model->records())
      x.columns.push_back(face_name(a, s) + "_model_" + name);
  });
  if (faces.empty()) return {};
  x.values = [faces, &ins, &bc] {
    std::vector<double> v;
    for (const Face& f : faces) {
      v.push_back(f.model->value(ins.time()));
      // Through the faces the region decides (the face may have other regions: `outside`).
      const double q = ins.boundary_flux(f.axis, f.side, [&](const std::array<double, D>& at) {
        return bc.region(f.axis, f.side, at) == f.region;
      });
      v.push_back(f.side == 1 ? q : -q);
      for (const auto& [name, value] : f.model->records()) v.push_back(value);
    }
    return v;
  };
  return x;
}

// An exact solution is given, by formulas or by name.
bool has_exact(const Scene& scene) {
  return !scene.get_strings("flow.exact_u").empty() || !scene.get_string("flow.exact").empty();
}

// The modules of flow.diagnostics; without the key, "errors" when an exact solution is given.
const std::vector<std::string> kDiagnostics = {"errors",         "flux",       "ghia",     "centre_lines",
                                               "kinetic_energy", "divergence", "z_mirror", "momentum"};
std::vector<std::string> diagnostics(const Scene& scene) {
  if (scene.is_set("flow.diagnostics")) return scene.get_strings("flow.diagnostics");
  if (has_exact(scene)) return {"errors"};
  return {};
}

// The cavity's Reynolds number for "ghia": ρ U L / μ with U = flow.speed and L the side.
double reynolds(const Scene& scene) {
  const auto lo = scene.get_doubles("domain.lo"), hi = scene.get_doubles("domain.hi");
  return scene.get_double("fluid.rho") * scene.get_double("flow.speed") * (hi[0] - lo[0]) /
         scene.get_double("fluid.mu");
}

template <int D>
void run_fluid(const Scene& scene, RunContext& ctx) {
  FluidSetup<D> S = make_fluid_setup<D>(scene, ctx);
  const double rho = scene.get_double("fluid.rho"), mu = scene.get_double("fluid.mu");
  const VectorExpression<D> u0 = vector_expression<D>(scene, "flow.u");
  std::optional<ScalarExpression<D>> p0;
  if (!scene.get_string("flow.p").empty()) p0 = scalar_expression<D>(scene, "flow.p");
  // The exact solution: formulas (flow.exact_u, flow.exact_p) or a closed form by name (flow.exact).
  ClosedForm<D> exact;
  if (!scene.get_string("flow.exact").empty()) {
    exact = scene_closed_form<D>(scene);
  } else {
    if (!scene.get_strings("flow.exact_u").empty())
      exact.u = [e = vector_expression<D>(scene, "flow.exact_u")](const std::array<double, D>& x, int c,
                                                                  double t) { return e(x, c, t); };
    if (!scene.get_string("flow.exact_p").empty())
      exact.p = [e = scalar_expression<D>(scene, "flow.exact_p")](const std::array<double, D>& x, double t) {
        return e(x, t);
      };
  }
  VelocityBoundary<D> bc(S.geom);
  if (scene.get_bool("flow.exact_boundary")) {
    // The exact velocity on every non-periodic side (validate_fluid makes sure flow.exact_u is given).
    for (int a = 0; a < D; ++a)
      for (int s = 0; s < 2 && !S.geom.periodic[a]; ++s) {
        BoundaryRegion<D> r;
        r.velocity = exact.u;
        r.key = scene.where("flow.exact_boundary") + ": key 'flow.exact_boundary'";
        bc.add(a, s, r);
      }
  } else {
    bc = scene_boundary<D>(scene, S.geom);
  }
  // The initial fields at time.start (a restart replaces them by the checkpoint's).
  const double t0 = scene.get_double("time.start");
  const auto u_init = [&u0, t0](const std::array<double, D>& x, int c) { return u0(x, c, t0); };
  auto ins = make_fluid_hierarchy<D>(S, FluidProperties{rho, mu}, fluid_options(scene), bc, u_init);
  if (p0) ins->initialize(u_init, [&p0, t0](const std::array<double, D>& x) { return (*p0)(x, t0); });
  if (!scene.get_strings("flow.force").empty())
    ins->add_force_source(std::make_shared<FormulaForce<D>>(vector_expression<D>(scene, "flow.force")));
  // The velocity scale of the time step: flow.speed, or max|u⁰| over the level-0 cell centres.
  double U = scene.get_double("flow.speed");
  if (!(U > 0)) {
    for_each_cell(S.geom.domain, [&](const IntVect<D>& i) {
      for (int c = 0; c < D; ++c) U = std::max(U, std::abs(u0(S.geom.center(i), c, t0)));
    });
    if (!(U > 0) && !(scene.get_double("time.dt") > 0))
      throw InputError(fmt::format(
          "{}: the initial velocity is zero and flow.speed is not set, so time.cfl cannot set the time "
          "step; set flow.speed (the velocity scale of the flow) or time.dt",
          scene.is_set("time.dt") ? scene.where("time.dt") : scene.where("scene")));
  }
  // A fluid at rest with a given time.dt: no Courant number to check before the first step (the step
  // loop checks max|u| as the flow starts).
  const double dt0 = U > 0 ? fluid_time_step(scene, S.finest_dx, U) : scene.get_double("time.dt");
  double dt = dt0;  // advance_fluid refits it to end at time.end
  std::int64_t step = 0;
  double t = 0;
  // The immersed structure joins before the levels are made (its tags make them, its state restarts).
  FluidExtras extras =
      merge_extras(has_structure(scene) ? attach_structure<D>(scene, ctx, *ins, S.finest_dx) : FluidExtras{},
                   merge_extras(merge_extras(flux_planes<D>(scene, *ins), pressure_planes<D>(scene, *ins)),
                                model_records<D>(bc, *ins)));
  extras = merge_extras(std::move(extras), passive_markers<D>(scene, ctx, *ins, S.finest_dx));
  const std::vector<std::string> modules = diagnostics(scene);
  const auto wants = [&](const char* m) {
    return std::find(modules.begin(), modules.end(), m) != modules.end();
  };
  // The fluid's momentum ∫ρu dV over the uncovered cells, per row of the time series: in a periodic
  // box it changes only by the body forces (the structures' force records integrate to it).
  if (wants("momentum")) {
    FluidExtras m;
    for (int c = 0; c < D; ++c) m.columns.push_back(fmt::format("momentum_{}", "xyz"[c]));
    const INSHierarchyIntegrator<D>* p = ins.get();
    m.values = [p] {
      std::vector<double> v;
      for (int c = 0; c < D; ++c)
        v.push_back(p->density() *
                    composite_integral<D>(p->hierarchy(), p->fields(), p->velocity_field(), c,
                                          [](double x, const std::array<double, D>&) { return x; }));
      return v;
    };
    extras = merge_extras(std::move(extras), std::move(m));
  }
  // The valve's records read the structures' stretch columns (drivers/ValveRecords.h).
  if (has_valve(scene)) extras = valve_records<D>(scene, ctx, *ins, std::move(extras));
  // A Courant-chosen Δt is lowered to the structures' stable estimate (a time.dt above it was
  // refused by validate_structure, unless structure.dt_check = "allow").
  if (dt > extras.dt_max) {
    ctx.log()("time step {:.4g} lowered to {:.4g}, the immersed structures' stable Δt estimate", dt,
              extras.dt_max);
    dt = extras.dt_max;
  }
  const double change =
      advance_fluid<D>(scene, ctx, *ins, dt, scene.get_double("flow.steady_tol"), step, t, extras);
  if (extras.at_end) extras.at_end();
  if (wants("errors")) {
    // p is p^{n+½}: compared at t − Δt/2 (both means removed); without flow.exact_p only u.
    const double tp = t - 0.5 * dt;
    const auto u_exact = [&](const std::array<double, D>& x, int c) { return exact.u(x, c, t); };
    if (exact.p) {
      exact_errors<D>(ctx, *ins, u_exact, [&](const std::array<double, D>& x) { return exact.p(x, tp); });
    } else {
      const FlowErrors e =
          flow_errors<D>(ins->hierarchy(), ins->fields(), ins->velocity_field(), ins->pressure_field(),
                         u_exact, [](const std::array<double, D>&) { return 0.0; });
      ctx.summary().set_error("u", {e.u.L1, e.u.L2, e.u.max});
    }
  }
  for (const auto& [name, value] : exact.instruments) ctx.summary().set_instrument(name, value);
  if (wants("flux"))
    // The volume flux through every non-periodic side, along +axis (fluid/BoundaryFlux.h).
    for (int a = 0; a < D; ++a)
      for (int side = 0; side < 2 && !S.geom.periodic[a]; ++side)
        ctx.summary().set_instrument("flux_" + face_name(a, side), ins->boundary_flux(a, side));
  if constexpr (D == 2)
    if (wants("ghia")) ghia_comparison(ctx, *ins, reynolds(scene), t);
  if (wants("centre_lines")) {
    const CentreLines cl = centre_lines<D>(ctx, *ins, t);
    ctx.summary().set_instrument("centerline_u_min", *std::min_element(cl.uc.begin(), cl.uc.end()));
  }
  if constexpr (D == 3)
    if (wants("z_mirror")) ctx.summary().set_instrument("z_mirror_asymmetry", z_mirror_asymmetry(*ins));
  if (wants("kinetic_energy")) ctx.summary().set_instrument("kinetic_energy", kinetic_energy<D>(*ins));
  if (scene.get_double("flow.steady_tol") > 0)
    ctx.summary().set_instrument("steady", change < scene.get_double("flow.steady_tol") ? 1.0 : 0.0);
}

class FluidRunner : public SceneRunner {
 public:
  void run(const Scene& scene, RunContext& ctx) override {
    if (scene.dim() == 2)
      run_fluid<2>(scene, ctx);
    else
      run_fluid<3>(scene, ctx);
  }
};

// Every formula parses, with the scene's constants, before any step (`valveflow check` too).
void validate_fluid(const Scene& scene) {
  if (!(scene.get_double("time.end") > scene.get_double("time.start")))
    throw InputError(fmt::format("{}: time.end = {} is not after time.start = {} ({})",
                                 scene.where("time.end"), scene.get_double("time.end"),
                                 scene.get_double("time.start"), scene.where("time.start")));
  validate_fluid_scene(scene);
  // The structures are built only once level 0 and the refine regions are known to fit; then the
  // levels their tags make are counted too.
  if (const double tagged = validate_structure(scene); tagged > 0) check_fluid_memory(scene, tagged);
  validate_flux_planes(scene);
  validate_valve(scene);
  validate_markers(scene);
  auto check = [&](auto dim) {
    constexpr int D = decltype(dim)::value;
    vector_expression<D>(scene, "flow.u");
    if (!scene.get_string("flow.p").empty()) scalar_expression<D>(scene, "flow.p");
    if (!scene.get_strings("flow.force").empty()) vector_expression<D>(scene, "flow.force");
    if (!scene.get_strings("flow.exact_u").empty()) vector_expression<D>(scene, "flow.exact_u");
    if (!scene.get_string("flow.exact_p").empty()) scalar_expression<D>(scene, "flow.exact_p");
  };
  if (scene.dim() == 2)
    check(std::integral_constant<int, 2>{});
  else
    check(std::integral_constant<int, 3>{});
  if (!scene.get_string("flow.exact").empty()) validate_closed_form(scene);
  if (scene.get_bool("flow.exact_boundary") && !has_exact(scene))
    throw InputError(
        fmt::format("{}: flow.exact_boundary = true takes the boundary velocity from flow.exact_u or "
                    "flow.exact, neither of which is given",
                    scene.where("flow.exact_boundary")));
  if (!scene.get_string("flow.exact_p").empty() && scene.get_strings("flow.exact_u").empty())
    throw InputError(fmt::format("{}: flow.exact_p needs flow.exact_u (the errors are of u and p)",
                                 scene.where("flow.exact_p")));
  for (const std::string& m : diagnostics(scene)) {
    const std::string where = scene.where("flow.diagnostics");
    if (std::find(kDiagnostics.begin(), kDiagnostics.end(), m) == kDiagnostics.end()) {
      const std::string near = suggest(m, kDiagnostics);
      throw InputError(fmt::format("{}: flow.diagnostics names '{}', which is no diagnostic{}; they are: {}",
                                   where, m, near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near),
                                   fmt::join(kDiagnostics, ", ")));
    }
    if (m == "errors" && !has_exact(scene))
      throw InputError(fmt::format(
          "{}: flow.diagnostics asks for \"errors\", which need the exact solution flow.exact_u or "
          "flow.exact",
          where));
    const auto per = scene.get_bools("domain.periodic");
    const bool walled = std::none_of(per.begin(), per.end(), [](auto p) { return p != 0; });
    if (m == "centre_lines" && !walled)
      throw InputError(fmt::format(
          "{}: \"centre_lines\" samples the centre lines of a box with no periodic axis; this domain has one",
          where));
    if (m == "z_mirror" && scene.dim() != 3)
      throw InputError(fmt::format(
          "{}: \"z_mirror\" measures the symmetry about z = ½ of a 3D flow; dim is {}", where, scene.dim()));
    if (m == "ghia") {
      const auto lo = scene.get_doubles("domain.lo"), hi = scene.get_doubles("domain.hi");
      if (scene.dim() != 2 || !walled ||
          std::abs((hi[0] - lo[0]) - (hi[1] - lo[1])) > 1e-12 * (hi[0] - lo[0]))
        throw InputError(fmt::format(
            "{}: \"ghia\" compares a 2D square cavity (no periodic axis) with Ghia et al.'s tables; this "
            "domain is not one",
            where));
      const double Re = reynolds(scene);
      if (ghia_column(Re) < 0)
        throw InputError(fmt::format(
            "{}: \"ghia\" needs Reynolds number ρ·flow.speed·side/μ = 100, 400 or 1000 (the tables of Ghia "
            "et al.); this scene has {:.6g}",
            where, Re));
    }
  }
  if (scene.get_bool("flow.exact_boundary")) {
    for (int a = 0; a < scene.dim(); ++a)
      for (int s = 0; s < 2; ++s) {
        const std::string k = "boundary." + face_name(a, s) + ".kind";
        if (scene.is_set(k) && scene.get_string(k) != "wall")
          throw InputError(
              fmt::format("{}: key '{}': flow.exact_boundary = true sets every side's velocity; "
                          "drop the boundary.* regions or set flow.exact_boundary = false",
                          scene.where(k), k));
      }
  }
}

std::unique_ptr<SceneRunner> make_fluid_runner() { return std::make_unique<FluidRunner>(); }

}  // namespace

RunnerInfo fluid_runner() {
  RunnerInfo r;
  r.name = "fluid";
  r.doc =
      "A flow composed in the scene file: the initial velocity `flow.u` (and pressure `flow.p`), a body "
      "force `flow.force` and an exact solution `flow.exact_u`, `flow.exact_p` are formulas in x, y, z and "
      "t with the constants of the [constants] table (see *Formulas*), or the exact solution is a closed "
      "form written in C++ named by `flow.exact` (see *Closed forms*). Periodic axes as domain.periodic "
      "says; "
      "on the other sides the boundary.* regions (walls elsewhere), or with `flow.exact_boundary = true` the "
      "exact velocity. With an exact solution summary.json has the errors of u at time.end and of p at "
      "time.end − Δt/2 (means removed). The time series has max|Δu|/Δt, max|D·u|, the kinetic energy and "
      "the step's solver iterations (`iterations`, all stages), one row per step.";
  r.keys = {
      strings_key("flow.u", {"0", "0", "0"}, "initial velocity: dim formulas in x, y, z (cm/s)").axis(),
      string_key("flow.p", "",
                 "initial pressure formula (dyn/cm^2); empty: found by the first step's iterations"),
      strings_key("flow.force", {},
                  "body force per volume: dim formulas in x, y, z, t (dyn/cm^3); empty: none"),
      strings_key("flow.exact_u", {}, "exact velocity: dim formulas in x, y, z, t; empty: no errors"),
      string_key("flow.exact_p", "", "exact pressure formula in x, y, z, t; empty: no pressure error"),
      string_key("flow.exact", "",
                 "an exact solution written in C++ by name, in place of flow.exact_u and flow.exact_p "
                 "(see *Closed forms*): duct; empty: none"),
      bool_key("flow.exact_boundary", false,
               "the velocity on every non-periodic side is flow.exact_u (instead of the boundary.* regions)"),
      double_key(
          "flow.speed", 0.0, "cm/s",
          "velocity scale of the time step from time.cfl; 0: max|flow.u| at t = 0 over the level-0 cells")
          .in(Range::at_least(0)),
      strings_key(
          "flow.diagnostics", {},
          "what summary.json reports: errors (against flow.exact_u, flow.exact_p), flux (through "
          "every non-periodic side: flux_x_lo, ...), ghia (2D square lid cavity at Re 100, 400 or "
          "1000: ghia_max_dev_u, ...), centre_lines (u along y and v along x through the middle of a walled "
          "box: probe_u_vertical.csv, probe_v_horizontal.csv, centerline_u_min), kinetic_energy, "
          "divergence (max_div_u, always reported), z_mirror (3D: z_mirror_asymmetry, the largest "
          "departure from mirror symmetry about z = ½ relative to max|u|), momentum (columns momentum_x, … "
          "of the time series: ∫ρu dV over the domain); "
          "empty: errors when flow.exact_u is given"),
      double_key("flow.steady_tol", 0.0, "cm/s^2",
                 "stop when max|Δu|/Δt falls below this (0: run to time.end)")
          .in(Range::at_least(0)),
  };
  r.keys.push_back(flux_planes_key());
  r.keys.push_back(pressure_planes_key());
  for (KeyDecl& k : structure_keys()) r.keys.push_back(std::move(k));
  for (KeyDecl& k : valve_keys()) r.keys.push_back(std::move(k));
  for (KeyDecl& k : marker_keys()) r.keys.push_back(std::move(k));
  r.validate = validate_fluid;
  r.probe_fields = fluid_probe_fields();
  r.boundary_keys = true;
  r.make = make_fluid_runner;
  return r;
}

}  // namespace valveflow::driver
