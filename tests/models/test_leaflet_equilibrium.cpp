// The loaded equilibrium of a fiber net (models/LeafletEquilibrium.h), on a net whose equilibrium is
// known: a patch of a cylinder of radius R, its circumferential fibers arcs and its radial fibers
// straight along the axis, under the pressure p that the arcs' tension holds (Laplace, discretely:
// 2 T sin(Δθ/2) = p R Δz sin Δθ). The residual vanishes there; Newton brings a perturbed net back to it
// in a few iterations (the analytic Jacobian is right); a pressure no tension holds is reported.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "models/LeafletEquilibrium.h"

using namespace valveflow::models;

namespace {

constexpr double R = 1.2, dth = 0.1, dz = 0.08;

// The patch: J + 1 columns at θ = jΔθ, K + 1 rows at z = kΔz; its border held.
LeafletNet cylinder(int J, int K) {
  LeafletNet n;
  n.J = J;
  n.K = K;
  for (int j = 0; j <= J; ++j)
    for (int k = 0; k <= K; ++k) {
      n.X.push_back({R * std::cos(j * dth), R * std::sin(j * dth), k * dz});
      n.held.push_back(j == 0 || j == J || k == 0 || k == K);
    }
  return n;
}

// The options whose equilibrium is the cylinder: the arcs' tension T(ℓ₀) = T₀/(1 + c²) holds p.
EquilibriumOptions holding(double Tc) {
  EquilibriumOptions o;
  o.Tc = Tc;
  o.Tr = 0.2 * Tc;
  o.cc = o.cr = 0.5;
  const double T = Tc / (1 + o.cc * o.cc);
  // The cross product (X_{j+1} − X_{j−1}) × (X_{k+1} − X_{k−1}) points outwards: p > 0 pushes out.
  o.pressure = 2 * T * std::sin(0.5 * dth) / (R * dz * std::sin(dth));
  o.tol = 1e-11;
  return o;
}

}  // namespace

TEST(LeafletEquilibrium, ACylindersPatchIsInEquilibriumUnderItsLaplacePressure) {
  const LeafletNet n = cylinder(12, 8);
  const EquilibriumOptions o = holding(1e4);
  std::vector<double> lc, lr;
  for (int j = 0; j < n.J; ++j)
    for (int k = 0; k <= n.K; ++k) lc.push_back(2 * R * std::sin(0.5 * dth));
  for (int j = 0; j <= n.J; ++j)
    for (int k = 0; k < n.K; ++k) lr.push_back(dz);
  const auto F = equilibrium_residual(n, lc, lr, o, o.pressure);
  double worst = 0;
  for (double f : F) worst = std::max(worst, std::abs(f));
  EXPECT_LT(worst, 1e-9 * o.Tc) << worst;
  // At another pressure it is not.
  const auto G = equilibrium_residual(n, lc, lr, o, 1.5 * o.pressure);
  worst = 0;
  for (double f : G) worst = std::max(worst, std::abs(f));
  EXPECT_GT(worst, 1e-3 * o.Tc);
}

TEST(LeafletEquilibrium, NewtonBringsAPerturbedNetBackQuadratically) {
  const LeafletNet n = cylinder(12, 8);
  EquilibriumOptions o = holding(1e4);
  o.steps = 1;
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1, 1);
  auto start = n.X;
  for (std::size_t i = 0; i < start.size(); ++i)
    if (!n.held[i])
      for (int d = 0; d < 3; ++d) start[i][d] += 0.005 * u(gen);
  const EquilibriumResult r = solve_leaflet_equilibrium(n, o, &start);
  ASSERT_TRUE(r.converged) << r.why;
  EXPECT_LE(r.newton_iterations, 8);
  double worst = 0;
  for (std::size_t i = 0; i < n.X.size(); ++i)
    for (int d = 0; d < 3; ++d) worst = std::max(worst, std::abs(r.net.X[i][d] - n.X[i][d]));
  EXPECT_LT(worst, 1e-8) << worst;
  // The arcs carry the Laplace tension, the straight fibers T₀/(1 + c²).
  for (std::size_t q = 0; q < r.circ_tension.size(); ++q) EXPECT_NEAR(r.circ_tension[q], 1e4 / 1.25, 1e-6);
  for (std::size_t q = 0; q < r.rad_tension.size(); ++q) EXPECT_NEAR(r.rad_tension[q], 0.2e4 / 1.25, 1e-6);
}

TEST(LeafletEquilibrium, AFlatNetBulgesUnderPressureWithContinuation) {
  // A flat square net (the patch unrolled: Δθ R apart along y) under p: it bulges along +z (the
  // side its cross product points to) and converges through the continuation.
  LeafletNet n;
  n.J = 16;
  n.K = 16;
  for (int j = 0; j <= n.J; ++j)
    for (int k = 0; k <= n.K; ++k) {
      n.X.push_back({0.1 * j, 0.1 * k, 0.0});
      n.held.push_back(j == 0 || j == n.J || k == 0 || k == n.K);
    }
  EquilibriumOptions o;
  o.Tc = o.Tr = 1e3;
  o.pressure = 2e3;
  const EquilibriumResult r = solve_leaflet_equilibrium(n, o);
  ASSERT_TRUE(r.converged) << r.why;
  // Small deflection: σ∇²w = −p on the square of side 1.6 with σ ≈ T(ℓ₀)/Δ = (T₀/(1 + c²))/0.1,
  // whose middle is 0.07367 p L²/σ (the Poisson problem's on the unit square) = 0.0472.
  const auto& mid = r.net.X[n.at(8, 8)];
  const double sigma = 1e3 / 1.25 / 0.1;
  EXPECT_NEAR(mid[2], 0.07367 * 2e3 * 1.6 * 1.6 / sigma, 0.03 * 0.0472) << mid[2];
  // A pressure far beyond what the tensions hold (their T ≤ T₀) has no equilibrium.
  o.pressure = 1e7;
  o.max_newton = 20;
  const EquilibriumResult bad = solve_leaflet_equilibrium(n, o);
  EXPECT_FALSE(bad.converged);
  EXPECT_NE(bad.why.find("no equilibrium beyond"), std::string::npos);
}
