// Pressure-driven channel flow through traction boundaries (docs/numerics.md §2.4): prescribed pressure and
// zero tangential velocity on the x sides, no-slip walls on the y sides, started from rest. The run
// must reach the steady Poiseuille profile; its flux converges at second order and its peak velocity
// (centre-cell mean) is exact to the steady-state residual.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "amr/Error.h"
#include "hypre_env.h"
#include "one_level_ins.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;

namespace {
constexpr double Lx = 2, H = 1, mu = 1, p_in = 2, p_out = 0;
constexpr double G = (p_in - p_out) / Lx;

struct Result {
  double flux_err, peak_err, change, div;
};

Result run(int ny, AdvectionScheme scheme) {
  const int nx = 2 * ny;
  Level<2> L;
  L.geom = Geometry<2>(Box<2>({0, 0}, {nx - 1, ny - 1}), {0, 0}, {Lx, H}, {false, false});
  BoxList<2> boxes{Box<2>({0, 0}, {nx / 2 - 1, ny - 1}), Box<2>({nx / 2, 0}, {nx - 1, ny - 1})};
  L.layout = Layout<2>(boxes);
  L.owners.assign(boxes.size(), 0);
  VelocityBoundary<2> bc(L.geom);
  for (int s = 0; s < 2; ++s) {
    BoundaryRegion<2> r;
    r.kind = BoundaryKind::traction;
    r.pressure = s == 0 ? p_in : p_out;
    r.key = s == 0 ? "inlet" : "outlet";
    bc.add(0, s, r);
  }
  INSOptions opts;
  opts.scheme = scheme;
  valveflow::fluid::testing::OneLevelINS<2> ins(L, FluidProperties{1.0, mu}, opts, bc);
  ins.initialize([](const auto&, int) { return 0.0; });
  // Δt ∝ h: Crank–Nicolson damps the stiffest modes of the impulsive start by (1 − νΔt/h²)/(1 + νΔt/h²) per
  // step only, so a fixed Δt would leave them ringing on the finer grids.
  const double dt = 0.32 / ny, t_end = 2.0;
  const int steps = static_cast<int>(std::lround(t_end / dt));
  LevelData<2> prev(L.layout, L.owners, 2, 0, L.comm);
  for (int s = 0; s < steps; ++s) {
    prev.copy_from(ins.velocity(), 0, 0, 2);
    ins.step(s * dt, dt);
  }
  const double h = H / ny;
  double flux = 0, change = 0;
  std::vector<double> centre;
  for (int li = 0; li < ins.velocity().num_local(); ++li)
    for_each_cell(ins.velocity().patch(li).box(), [&](const IntVect<2>& i) {
      const double u = ins.velocity().patch(li)(i, 0);
      flux += u * h / nx;  // the flux averaged over the x stations
      change = std::max(change, std::abs(u - prev.patch(li)(i, 0)) / dt);
      if (i[1] == ny / 2 - 1 || i[1] == ny / 2) centre.push_back(u);
    });
  double peak = 0;
  for (double c : centre) peak += c / static_cast<double>(centre.size());
  const double Q = G * H * H * H / (12 * mu), Umax = G * H * H / (8 * mu);
  return {std::abs(flux - Q) / Q, std::abs(peak - Umax) / Umax, change, ins.max_divergence()};
}
}  // namespace

TEST(Poiseuille, TractionDrivenChannelReachesSteadyStateWithSecondOrderFluxAndPeak) {
  // Stokes flow (no advection term): the predictor of the advected states is explicit in μLu and this
  // Δt is far past its νΔt/h² limit on the finer grids; N vanishes for the exact solution anyway.
  const auto none = AdvectionScheme::none;
  const Result a = run(16, none), b = run(32, none), c = run(64, none);
  std::printf("flux rel err %.3e %.3e %.3e  peak rel err %.3e %.3e %.3e  d|u|/dt %.1e %.1e %.1e  div %.1e\n",
              a.flux_err, b.flux_err, c.flux_err, a.peak_err, b.peak_err, c.peak_err, a.change, b.change,
              c.change, c.div);
  std::printf("orders flux %.2f %.2f  peak %.2f %.2f\n", std::log2(a.flux_err / b.flux_err),
              std::log2(b.flux_err / c.flux_err), std::log2(a.peak_err / b.peak_err),
              std::log2(b.peak_err / c.peak_err));
  for (const Result* r : {&a, &b, &c}) EXPECT_LT(r->change, 1e-5);  // steady: |du/dt| ~1e-5 of U_max ν/H²
  EXPECT_GE(std::log2(b.flux_err / c.flux_err), 1.9);
  // The mean of the two centre cells is U_max exactly for the discrete parabola (the wall ghost
  // −u_0 shifts the profile by Gh²/8μ, which cancels the h²/4 of the centre-cell average): at the
  // level of the steady-state residual.
  for (const Result* r : {&a, &b, &c}) EXPECT_LT(r->peak_err, 1e-7);
}

TEST(Poiseuille, GodunovAdvectionLeavesTheSteadyChannelFlowUnchanged) {
  const Result a = run(16, AdvectionScheme::none), g = run(16, AdvectionScheme::godunov_xsppm7);
  std::printf("flux rel err none %.6e xsppm7 %.6e\n", a.flux_err, g.flux_err);
  EXPECT_LT(g.change, 1e-6);
  EXPECT_NEAR(g.flux_err, a.flux_err, 1e-6);
  EXPECT_NEAR(g.peak_err, a.peak_err, 1e-6);
}
