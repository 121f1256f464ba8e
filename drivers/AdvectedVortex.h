// A shielded Gaussian vortex carried by a uniform flow U across a periodic box: an exact solution of
// the incompressible Navier–Stokes equations with a local feature, for the AMR comparisons.
//
// The stream function ψ(r, t) = A (σ₀²/σ²) exp(−r²/2σ²), σ² = σ₀² + 2νt, is a multiple of the 2D heat
// kernel, so ψ and its vorticity ω = −Δψ solve ψ_t = νΔψ. For an axisymmetric ω the advection u·∇ω
// vanishes, so the vorticity equation ω_t = νΔω holds; in polar form the azimuthal momentum equation
// is ∂_t u_θ = ν(u_θ'' + u_θ'/r − u_θ/r²), the r-derivative of the heat equation for ψ, and the radial
// one is the balance p_r = ρ u_θ²/r. With u = (ψ_y, −ψ_x) (counter-clockwise for A > 0):
//   u_θ = A (σ₀²/σ²)(r/σ²) exp(−r²/2σ²),   p = −ρ A² (σ₀²/σ²)² /(2σ²) · exp(−r²/σ²)   (p → 0 far away).
// The vortex has no net circulation (∫ω = 0: ψ itself decays), so its velocity decays like a Gaussian
// and the periodic images are negligible (exp(−(L/2)²/2σ²) ≈ 1e-34 for σ = 0.04, L = 1); by Galilean
// invariance u(x, t) = U + u_v(x − x₀ − Ut, t), p(x, t) = p_v(x − x₀ − Ut, t) solves the equations
// again. The swirl peaks at r = σ with W = (A/σ₀) e^{−½} at t = 0, the parameter used here. In 3D the
// vortex is a column along z and U_z carries it along its axis.
#pragma once

#include <array>
#include <cmath>

namespace valveflow::driver {

template <int D>
struct AdvectedVortex {
  double rho = 1, nu = 1e-3;
  double swirl = 1.0;  // W, the largest swirl speed at t = 0
  double core = 0.04;  // σ₀
  std::array<double, D> center{}, background{}, length{};

  double amplitude() const { return swirl * core * std::exp(0.5); }  // A
  double sigma2(double t) const { return core * core + 2 * nu * t; }
  // x − x₀ − Ut in the x-y plane, as the nearest periodic image.
  std::array<double, 2> offset(const std::array<double, D>& x, double t) const {
    std::array<double, 2> r{};
    for (int d = 0; d < 2; ++d) {
      double s = x[d] - center[d] - background[d] * t;
      s -= length[d] * std::floor(s / length[d] + 0.5);
      r[d] = s;
    }
    return r;
  }
  double u(const std::array<double, D>& x, int c, double t) const {
    if (c >= 2) return background[c];
    const auto r = offset(x, t);
    const double s2 = sigma2(t), k = core * core / s2;
    const double g = amplitude() * k / s2 * std::exp(-(r[0] * r[0] + r[1] * r[1]) / (2 * s2));
    return background[c] + (c == 0 ? -g * r[1] : g * r[0]);
  }
  double p(const std::array<double, D>& x, double t) const {
    const auto r = offset(x, t);
    const double s2 = sigma2(t), k = core * core / s2, A = amplitude();
    return -rho * A * A * k * k / (2 * s2) * std::exp(-(r[0] * r[0] + r[1] * r[1]) / s2);
  }
  // Vorticity ω_z = (A k/σ²)(2 − r²/σ²) exp(−r²/2σ²): 2Ak/σ² at the centre.
  double vorticity(const std::array<double, D>& x, double t) const {
    const auto r = offset(x, t);
    const double s2 = sigma2(t), k = core * core / s2, q = (r[0] * r[0] + r[1] * r[1]) / s2;
    return amplitude() * k / s2 * (2 - q) * std::exp(-0.5 * q);
  }
  // A bound of max|u|, which sets Δt from time.cfl.
  double speed() const {
    double b = 0;
    for (int d = 0; d < D; ++d) b += background[d] * background[d];
    return std::sqrt(b) + swirl;
  }
  bool exact() const { return true; }
};

}  // namespace valveflow::driver
