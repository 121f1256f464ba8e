// The 3D scenes with physical boundaries, on one level or (amr.levels > 1) on a hierarchy over
// amr.refine_boxes or vorticity tags (amr.tag_vorticity) with INSHierarchyIntegrator:
//   ethier_steinman   the exact unsteady 3D flow of Ethier & Steinman (1994) on [−1,1]³ (NUMERICS §2.1,
//                     with the minus sign of the pressure) with its velocity prescribed on every face;
//                     summary.json has the u and p errors;
//   poiseuille_pipe   steady flow through a box driven by pressure regions on its x faces
//                     (boundary.* keys). With whole-face pressures and walls elsewhere it is the square
//                     duct, compared with the exact series solution; with disc regions it measures the
//                     fluxes only (a real pipe wall needs the immersed structure);
//   lid_cavity (dim 3)  the lid-driven cube, centre-line profiles as CSV.
#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "amr/Composite.h"
#include "amr/PointSampler.h"
#include "drivers/BoundaryKeys.h"
#include "drivers/ClosedForms.h"
#include "drivers/FluidOutputs.h"
#include "drivers/FluidScene.h"
#include "drivers/Runners.h"

namespace valveflow::driver {

using namespace amr;
using namespace fluid;

namespace {

// u on a hierarchy at physical points (PointSampler: the finest level containing each, multi-linear),
// components [c0, c0+nc), values[p * nc + c].
std::vector<double> sample_velocity(const INSHierarchyIntegrator<3>& ins,
                                    const std::vector<PointSampler<3>::Point>& pts, int c0, int nc) {
  const Hierarchy<3>& h = ins.hierarchy();
  std::vector<const Level<3>*> levels;
  std::vector<const LevelData<3>*> data;
  for (int l = 0; l < h.num_levels(); ++l) {
    levels.push_back(&h.level(l));
    data.push_back(&ins.fields()(ins.velocity_field(), l));
  }
  return PointSampler<3>(levels, pts).sample(data, c0, nc);
}

// ------------------------------------------------------------------ ethier_steinman
// NUMERICS §2.1 for ρ = 1 (p kinematic); the pressure with the minus sign.
struct EthierSteinman {
  double a = M_PI / 4, d = M_PI / 2, nu = 1.0;
  double u(const std::array<double, 3>& x, int c, double t) const {
    // Components are cyclic in (x, y, z).
    const double X = x[c], Y = x[(c + 1) % 3], Z = x[(c + 2) % 3];
    return -a * (std::exp(a * X) * std::sin(a * Y + d * Z) + std::exp(a * Z) * std::cos(a * X + d * Y)) *
           std::exp(-nu * d * d * t);
  }
  double p(const std::array<double, 3>& x, double t) const {
    const double X = x[0], Y = x[1], Z = x[2];
    return -0.5 * a * a * std::exp(-2 * nu * d * d * t) *
           (std::exp(2 * a * X) + std::exp(2 * a * Y) + std::exp(2 * a * Z) +
            2 * std::sin(a * X + d * Y) * std::cos(a * Z + d * X) * std::exp(a * (Y + Z)) +
            2 * std::sin(a * Y + d * Z) * std::cos(a * X + d * Y) * std::exp(a * (Z + X)) +
            2 * std::sin(a * Z + d * X) * std::cos(a * Y + d * Z) * std::exp(a * (X + Y)));
  }
};

class EthierSteinmanRunner : public SceneRunner {
 public:
  void run(const Scene& scene, RunContext& ctx) override {
    FluidSetup<3> S = make_fluid_setup<3>(scene, ctx, "ethier_steinman");
    const double rho = scene.get_double("fluid.rho"), mu = scene.get_double("fluid.mu");
    EthierSteinman es;
    es.a = scene.get_double("ethier.a");
    es.d = scene.get_double("ethier.d");
    es.nu = mu / rho;
    VelocityBoundary<3> bc(S.geom);
    for (int a = 0; a < 3; ++a)
      for (int s = 0; s < 2; ++s) {
        BoundaryRegion<3> r;
        r.velocity = [es](const std::array<double, 3>& x, int c, double t) { return es.u(x, c, t); };
        r.key = "ethier_steinman";
        bc.add(a, s, r);
      }
    const auto u0 = [&](const std::array<double, 3>& x, int c) { return es.u(x, c, 0.0); };
    // Velocity scale: the bound 2|a| e^{|a| L} of each component on the domain at t = 0.
    double L = 0;
    for (int k = 0; k < 3; ++k) L = std::max({L, std::abs(S.geom.prob_lo[k]), std::abs(S.geom.prob_hi[k])});
    const double U = 2 * std::abs(es.a) * std::exp(std::abs(es.a) * L);
    const double dt0 = fluid_time_step(scene, S.finest_dx, U);
    double dt = dt0;  // advance_fluid refits it to end at time.end
    std::int64_t step = 0;
    double t = 0;
    auto finish = [&](auto& ins) {
      advance_fluid<3>(scene, ctx, ins, dt, 0.0, step, t);
      // p^{n+½} compared at t − Δt/2; the exact p is kinematic, so times ρ.
      const double tp = t - 0.5 * dt;
      exact_errors<3>(
          ctx, ins, [&](const std::array<double, 3>& x, int c) { return es.u(x, c, t); },
          [&](const std::array<double, 3>& x) { return rho * es.p(x, tp); });
    };
    finish(*make_fluid_hierarchy<3>(S, FluidProperties{rho, mu}, fluid_options(scene), bc, u0));
  }
};

// ------------------------------------------------------------------ poiseuille_pipe
// The duct and its exact series: ClosedForms.h (the `fluid` kind names it as flow.exact = "duct").

class PoiseuillePipeRunner : public SceneRunner {
 public:
  void run(const Scene& scene, RunContext& ctx) override {
    FluidSetup<3> S = make_fluid_setup<3>(scene, ctx, "poiseuille_pipe");
    const auto& g = S.geom;
    const double rho = scene.get_double("fluid.rho"), mu = scene.get_double("fluid.mu");
    VelocityBoundary<3> bc = scene_boundary<3>(scene, g);
    const auto zero = [](const std::array<double, 3>&, int) { return 0.0; };
    const double Lx = g.prob_hi[0] - g.prob_lo[0];
    Duct duct;
    duct.G = (scene.get_double("boundary.x_lo.pressure") - scene.get_double("boundary.x_hi.pressure")) / Lx;
    duct.mu = mu;
    duct.b = g.prob_hi[1] - g.prob_lo[1];
    duct.c = g.prob_hi[2] - g.prob_lo[2];
    // Velocity scale for the time step: the duct's peak, 0.0737 G a²/μ for a square of side a, bounded
    // by the plane-channel peak G c²/8μ of the narrower side.
    const double U = std::max(1e-12, std::abs(duct.G) * std::pow(std::min(duct.b, duct.c), 2) / (8 * mu));
    double dt = fluid_time_step(scene, S.finest_dx, U);
    std::int64_t step = 0;
    double t = 0, change = 0, q_mid = 0, q_in = 0, q_out = 0;
    const double tol = scene.get_double("pipe.steady_tol");
    auto hins = make_fluid_hierarchy<3>(S, FluidProperties{rho, mu}, fluid_options(scene), bc, zero);
    change = advance_fluid<3>(scene, ctx, *hins, dt, tol, step, t);
    // The flux averaged over x: the composite integral of u over the box over its length (the same
    // as the mid cross-section's at steady state, to the divergence the projections leave); the
    // end-face fluxes over the composite faces of x = lo and x = hi.
    const Hierarchy<3>& h = hins->hierarchy();
    q_mid = composite_integral<3>(h, hins->fields(), hins->velocity_field(), 0) / Lx;
    q_in = hins->boundary_flux(0, 0);
    q_out = hins->boundary_flux(0, 1);
    ctx.summary().set_instrument("flux_mid", q_mid);
    ctx.summary().set_instrument("flux_in", q_in);
    ctx.summary().set_instrument("flux_out", q_out);
    ctx.summary().set_instrument("steady", change < tol ? 1.0 : 0.0);
    if (whole_pressure_duct(scene)) {
      const double Q = duct.flux(), p_in = scene.get_double("boundary.x_lo.pressure");
      ctx.summary().set_instrument("flux_exact", Q);
      ctx.summary().set_instrument("flux_rel_error", std::abs(q_mid - Q) / std::abs(Q));
      const double y0 = g.prob_lo[1], z0 = g.prob_lo[2], x0 = g.prob_lo[0];
      const auto ue = [&](const std::array<double, 3>& x, int c) {
        return c == 0 ? duct.u(x[1] - y0, x[2] - z0) : 0.0;
      };
      const auto pe = [&](const std::array<double, 3>& x) { return p_in - duct.G * (x[0] - x0); };
      exact_errors<3>(ctx, *hins, ue, pe);
    }
  }

 private:
  // ∫ u·e_x dA over the face x = lo (side 0) or x = hi (side 1), from the first cell layer's values
  // extrapolated to the face with the traction condition ∂u_n/∂n = 0: the cell values themselves.
};

}  // namespace

// ------------------------------------------------------------------ lid_cavity in 3D
void run_lid_cavity_3d(const Scene& scene, RunContext& ctx) {
  FluidSetup<3> S = make_fluid_setup<3>(scene, ctx, "lid_cavity");
  const auto& g = S.geom;
  const double Re = scene.get_double("cavity.reynolds"), rho = scene.get_double("fluid.rho");
  const double side = g.prob_hi[0] - g.prob_lo[0];
  VelocityBoundary<3> bc = scene_boundary<3>(scene, g);
  const FluidProperties props{rho, rho * side / Re};
  const auto zero = [](const std::array<double, 3>&, int) { return 0.0; };
  double dt = fluid_time_step(scene, S.finest_dx, 1.0);
  std::int64_t step = 0;
  double t = 0, change = 0;
  const double tol = scene.get_double("cavity.steady_tol");
  // Centre lines through the middle of the cube: u(y) on x = z = ½ and v(x) on y = z = ½, with the
  // wall and lid values at the ends. The mirror test reads level 0 (on a hierarchy its covered cells
  // hold the fine averages, so it sees the fine solution wherever the refine boxes are themselves
  // mirror-symmetric about z = ½).
  std::vector<double> ys, uc, xs, vc;
  std::vector<double> u, v, w;
  const int n0 = g.domain.size(0), n1 = g.domain.size(1), n2 = g.domain.size(2);
  const auto idx = [&](int i, int j, int k) { return static_cast<std::size_t>((k * n1 + j) * n0 + i); };
  auto hins = make_fluid_hierarchy<3>(S, props, fluid_options(scene), bc, zero);
  change = advance_fluid<3>(scene, ctx, *hins, dt, tol, step, t);
  // Sampled at the cell centres of the finest spacing (PointSampler: multi-linear, the finest level
  // there; on the centre lines that is the mean of the four cell lines around them).
  const Hierarchy<3>& h = hins->hierarchy();
  const int nf = h.geometry(h.max_levels() - 1).domain.size(0);
  std::vector<PointSampler<3>::Point> pts;
  const double mid = 0.5 * side;
  for (int k = 0; k < nf; ++k) {
    const double s = (k + 0.5) / nf * side;
    pts.push_back({g.prob_lo[0] + mid, g.prob_lo[1] + s, g.prob_lo[2] + mid});
    pts.push_back({g.prob_lo[0] + s, g.prob_lo[1] + mid, g.prob_lo[2] + mid});
  }
  const std::vector<double> val = sample_velocity(*hins, pts, 0, 2);
  for (int k = 0; k < nf; ++k) {
    ys.push_back((k + 0.5) / nf), uc.push_back(val[(2 * k) * 2 + 0]);
    xs.push_back((k + 0.5) / nf), vc.push_back(val[(2 * k + 1) * 2 + 1]);
  }
  const Level<3>* level0 = &h.level(0);
  const LevelData<3>& u0 = hins->fields()(hins->velocity_field(), 0);
  u = gather_cells<3>(u0, 0, *level0), v = gather_cells<3>(u0, 1, *level0),
  w = gather_cells<3>(u0, 2, *level0);
  const double lid = bc.velocity(
      1, 1, {0.5 * (g.prob_lo[0] + g.prob_hi[0]), g.prob_hi[1], 0.5 * (g.prob_lo[2] + g.prob_hi[2])}, 0, t);
  if (ctx.is_root()) {
    std::ofstream pu(ctx.out_dir() / "probe_u_vertical.csv"), pv(ctx.out_dir() / "probe_v_horizontal.csv");
    pu << "y,u\n" << fmt::format("{:.6f},{:.8e}\n", 0.0, 0.0);
    for (std::size_t k = 0; k < ys.size(); ++k) pu << fmt::format("{:.6f},{:.8e}\n", ys[k], uc[k]);
    pu << fmt::format("{:.6f},{:.8e}\n", 1.0, lid);
    pv << "x,v\n" << fmt::format("{:.6f},{:.8e}\n", 0.0, 0.0);
    for (std::size_t k = 0; k < xs.size(); ++k) pv << fmt::format("{:.6f},{:.8e}\n", xs[k], vc[k]);
    pv << fmt::format("{:.6f},{:.8e}\n", 1.0, 0.0);
  }
  // The lid moves in x, so the flow is mirror-symmetric about z = ½: u, v even and w odd in z.
  double asym = 0, umax = 0, umin = 0;
  for (int k = 0; k < n2; ++k)
    for (int j = 0; j < n1; ++j)
      for (int i = 0; i < n0; ++i) {
        const std::size_t a = idx(i, j, k), b = idx(i, j, n2 - 1 - k);
        asym = std::max({asym, std::abs(u[a] - u[b]), std::abs(v[a] - v[b]), std::abs(w[a] + w[b])});
        umax = std::max(umax, std::abs(u[a]));
      }
  for (double x : uc) umin = std::min(umin, x);
  ctx.summary().set_instrument("z_mirror_asymmetry", asym / std::max(umax, 1e-300));
  ctx.summary().set_instrument("centerline_u_min", umin);
  ctx.summary().set_instrument("steady", change < tol ? 1.0 : 0.0);
}

namespace {
template <class R>
std::unique_ptr<SceneRunner> make_runner() {
  return std::unique_ptr<SceneRunner>(new R);
}
}  // namespace

RunnerInfo ethier_steinman_runner() {
  RunnerInfo r;
  r.name = "ethier_steinman";
  r.validate = validate_fluid_scene;
  r.probe_fields = fluid_probe_fields();
  r.doc =
      "The exact unsteady 3D flow of Ethier & Steinman (1994) (NUMERICS §2.1, pressure with the minus sign), "
      "ν = fluid.mu/fluid.rho, on the domain (normally [−1,1]³) with its time-dependent velocity prescribed "
      "on every face; summary.json has the u and p errors at time.end (p at t − Δt/2), composite norms "
      "over uncovered cells on a hierarchy (amr.levels > 1 over amr.refine_boxes or amr.tag_vorticity).";
  r.keys = {
      double_key("ethier.a", M_PI / 4, "1/cm", "the parameter a of the exact solution"),
      double_key("ethier.d", M_PI / 2, "1/cm", "the parameter d of the exact solution"),
  };
  r.make = make_runner<EthierSteinmanRunner>;
  return r;
}

RunnerInfo poiseuille_pipe_runner() {
  RunnerInfo r;
  r.name = "poiseuille_pipe";
  r.validate = validate_fluid_scene;
  r.probe_fields = fluid_probe_fields();
  r.doc =
      "Steady 3D flow along x driven by the boundary.* pressure regions on the x faces, walls elsewhere, "
      "started from rest and run until max|Δu|/Δt < `pipe.steady_tol` or time.end. With whole-face "
      "constant pressures on both x faces and walls on the other four it is the rectangular duct: the "
      "u and p errors and `flux_rel_error` compare with the exact double sine series (G = Δp/L). With disc "
      "regions the flow enters and leaves through the discs of a closed box, which is not a pipe (the "
      "pipe wall must come from an immersed structure): the instruments then report the fluxes only. On a "
      "hierarchy (amr.levels > 1) `flux_mid` is the flux averaged over x (the composite integral of u over "
      "the length); `flux_in`/`flux_out` are the volume fluxes through the end faces x = lo and x = hi "
      "(Σ u·n A over their faces, on each level that has them).";
  r.keys = {
      double_key("pipe.steady_tol", 1e-6, "cm/s^2", "steady when max|Δu|/Δt falls below this")
          .in(Range::above(0)),
  };
  r.boundary_keys = true;
  r.make = make_runner<PoiseuillePipeRunner>;
  return r;
}

}  // namespace valveflow::driver
