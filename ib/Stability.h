// The time-step restriction of the explicit IB coupling (paper §2.5: the structure's forces are
// explicit in (2.49)–(2.51), so a stiff structure limits Δt).
//
// A node of stiffness κ (force per displacement) moves the fluid under its kernel: a force F spread
// and interpolated back gives the node an acceleration F c_K /(ρ h^D), with c_K = (Σ_i φ(r_i)²)^D the
// kernel's self-weight (3/8 per axis for Peskin4 away from walls, the sum of squares (2.24)). The node
// is an oscillator of frequency ω² = κ c_K /(ρ h^D), and the estimate is
//     Δt_IB = C_IB · sqrt(ρ h^D / (c_K κ_max)),
// κ_max the largest Gershgorin bound of the structure's stiffness matrix over the nodes: 2 dT/dℓ
// per spring at each end (the tension law's slope at the current length, at least T/ℓ for the
// transverse part), 4k, 8k, 4k per beam at prev, mid, next, and k per target. C_IB (3 in 2D, 1.4 in
// 3D) is measured
// (bench/bench_ib_stability.cpp, docs/verification.md): the largest stable Δt found by bisection,
// divided by the estimate with C_IB = 1, over a membrane and a stiff fiber at several stiffnesses and h.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>
#include <vector>

#include "ib/Kernel.h"
#include "ib/Structure.h"

namespace valveflow::ib {

// C_IB per dimension: below the least measured ratio of the largest stable Δt to the estimate with
// C_IB = 1 (2D 4.15, membranes and fibers, μ = 0.1 and 0.01; 3D 2.08, ellipsoidal membranes).
template <int D>
constexpr double stability_constant() {
  return D == 2 ? 3.0 : 1.4;
}

// Σ_i φ(r_i)² of kernel K for a point at offset r from a cell centre, averaged over r ∈ [0, 1).
template <class K>
double kernel_self_weight() {
  double s = 0;
  constexpr int samples = 64;
  for (int j = 0; j < samples; ++j) {
    const double r = (j + 0.5) / samples;
    for (int i = -K::support; i <= K::support; ++i) s += K::phi(i + r) * K::phi(i + r);
  }
  return s / samples;
}

// Per node, the row sum of |stiffness| of s in configuration Y.
template <int D>
std::vector<double> stiffness_rows(const Structure<D>& s,
                                   const std::vector<std::type_identity_t<Vec<D>>>& Y) {
  std::vector<double> row(Y.size(), 0.0);
  for (const Spring& sp : s.springs) {
    const double len = Structure<D>::length(Y, sp);
    double k = sp.k;  // the slope of T, and T/ℓ for the transverse stiffness
    if (sp.law != 0) {
      const SpringLaw& law = spring_law(sp.law);
      const double e = 1e-6 * std::max(len, 1e-12);
      const double slope = (law.tension(len + e, sp.k, sp.rest, sp.p.data()) -
                            law.tension(std::max(0.0, len - e), sp.k, sp.rest, sp.p.data())) /
                           (len + e - std::max(0.0, len - e));
      const double transverse = len > 0 ? std::abs(law.tension(len, sp.k, sp.rest, sp.p.data())) / len : 0.0;
      k = std::max(std::abs(slope), transverse);
    }
    row[sp.a] += 2 * k;
    row[sp.b] += 2 * k;
  }
  for (const Beam<D>& b : s.beams) {
    row[b.prev] += 4 * b.k;
    row[b.mid] += 8 * b.k;
    row[b.next] += 4 * b.k;
  }
  for (const Target<D>& t : s.targets) row[t.node] += t.k;
  return row;
}

// The largest row sum of |stiffness| over the nodes of s in configuration Y (anchored nodes included:
// they pull on their neighbours).
template <int D>
double stiffness_bound(const Structure<D>& s, const std::vector<std::type_identity_t<Vec<D>>>& Y) {
  double m = 0;
  for (double r : stiffness_rows(s, Y)) m = std::max(m, r);
  return m;
}

// The sides of the grid a structure stands in: per axis the domain's lower and upper side, its
// number of cells at the spacing h of the estimate, and whether it is periodic.
template <int D>
struct GridSides {
  std::array<double, D> lo{}, hi{};
  std::array<int, D> n{};
  std::array<bool, D> periodic{};
};

// Δt_IB of structure s on spacing h with kernel K in a fluid of density ρ (infinite without forces).
template <int D, class K>
double stable_dt_estimate(const Structure<D>& s, double h, double rho) {
  const double kappa = stiffness_bound(s, s.X);
  if (!(kappa > 0)) return INFINITY;
  const double cK = std::pow(kernel_self_weight<K>(), D);
  return stability_constant<D>() * std::sqrt(rho * std::pow(h, D) / (cK * kappa));
}

// Δt_IB with the walls of the grid: each node's own self-weight c_K and stiffness row, the largest
// product over the nodes that move (anchors neither spread nor move). Within 1.5 cells of a wall the
// boundary-modified Peskin4 puts more weight on fewer cells, Σw² = 0.81 half a cell from the wall
// and 1.25 on it against 3/8 inside, so a node there oscillates faster: a Δt the uniform estimate
// allows diverged next to a wall (a pipe's rings half a cell from its inflow face at Δt = 2.75e-4,
// stable at 1.8e-4; docs/verification.md). Elsewhere c_K is the kernel's mean self-weight, as above.
template <int D, class K>
double stable_dt_estimate(const Structure<D>& s, double h, double rho, const GridSides<D>& sides) {
  const std::vector<double> row = stiffness_rows(s, s.X);
  std::vector<char> anchored(s.X.size(), 0);
  for (int a : s.anchors) anchored[static_cast<std::size_t>(a)] = 1;
  const double mean = kernel_self_weight<K>();
  double worst = 0;
  for (std::size_t q = 0; q < s.X.size(); ++q) {
    if (anchored[q] || !(row[q] > 0)) continue;
    double c = 1;
    for (int d = 0; d < D; ++d) {
      double w = mean;
      if constexpr (std::is_same_v<K, Peskin4>) {
        const double xi = (s.X[q][d] - sides.lo[d]) / h;
        if (!sides.periodic[d] && xi >= 0 && xi <= sides.n[d] && (xi < 1.5 || sides.n[d] - xi < 1.5)) {
          const auto a = axis_weights<K>(s.X[q][d], sides.lo[d], h, sides.n[d], false);
          double sq = 0;
          for (double v : a.w) sq += v * v;
          w = std::max(mean, sq);
        }
      }
      c *= w;
    }
    worst = std::max(worst, c * row[q]);
  }
  if (!(worst > 0)) return INFINITY;
  return stability_constant<D>() * std::sqrt(rho * std::pow(h, D) / worst);
}

}  // namespace valveflow::ib
