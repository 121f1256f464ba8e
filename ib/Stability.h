// The time-step restriction of the explicit IB coupling (paper §2.5: the structure's forces are
// explicit in (2.49)–(2.51), so a stiff structure limits Δt; docs/ib.md, "Time step").
//
// A node of stiffness κ (force per displacement) moves the fluid under its kernel: a force F spread
// and interpolated back gives the node an acceleration F c_K /(ρ h^D), with c_K = (Σ_i φ(r_i)²)^D the
// kernel's self-weight (3/8 per axis for Peskin4 away from walls, the sum of squares (2.24)). The node
// is an oscillator of frequency ω² = κ c_K /(ρ h^D), and the estimate is
//     Δt_IB = sqrt(ρ h^D / max_q (c_K,q κ_q / C_IB² + τ_q / C_T²)),
// κ_q the node's Gershgorin row of the springs and beams: 2 dT/dℓ per spring at each end (the tension
// law's slope at the current length, at least T/ℓ for the transverse part), 4k, 8k, 4k per beam at
// prev, mid, next; τ_q its targets' row (target_rows: the targets of the nodes whose supports overlap
// q's, weighted by the overlap). C_IB (3 in 2D, 1.4 in 3D) and C_T (1.1 in 2D, 1.4 in 3D) are
// measured (bench/bench_ib_stability.cpp, docs/verification.md): the largest stable Δt found by
// bisection, divided by the estimate with both constants 1, over membranes, fibers and target-held
// lines and shells at several stiffnesses and h.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include "ib/Kernel.h"
#include "ib/Structure.h"

namespace valveflow::ib {

// C_IB per dimension: below the least measured ratio of the largest stable Δt to the estimate with
// the constants 1 (2D 4.15, membranes and fibers, μ = 0.1 and 0.01; 3D 2.08, ellipsoidal membranes).
template <int D>
constexpr double stability_constant() {
  return D == 2 ? 3.0 : 1.4;
}

// C_T, the same for the targets' rows (target_rows): below the least measured ratio with target-held
// lines (2D 2.03) and shells (3D 2.11), with margins of at least 1.85 and 1.5 (docs/verification.md,
// "Stability map"; 2D is kept at 1.1, as the valve scenes' walls were verified with it).
template <int D>
constexpr double target_stability_constant() {
  return D == 2 ? 1.1 : 1.4;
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

// Per node, the row sum of |stiffness| of s in configuration Y (without its targets' stiffness when
// with_targets is false).
template <int D>
std::vector<double> stiffness_rows(const Structure<D>& s, const std::vector<std::type_identity_t<Vec<D>>>& Y,
                                   bool with_targets = true) {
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
  if (with_targets)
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

// The sides of an unbounded grid around s (no wall within reach of any node), for the estimate
// without walls.
template <int D>
GridSides<D> open_sides(const Structure<D>& s, double h) {
  GridSides<D> g;
  for (int d = 0; d < D; ++d) {
    double lo = 0, hi = 0;
    for (std::size_t q = 0; q < s.X.size(); ++q) {
      lo = q == 0 ? s.X[q][d] : std::min(lo, s.X[q][d]);
      hi = q == 0 ? s.X[q][d] : std::max(hi, s.X[q][d]);
    }
    g.lo[d] = h * (std::floor(lo / h) - 16);
    g.n[d] = static_cast<int>(std::ceil((hi - g.lo[d]) / h)) + 16;
    g.hi[d] = g.lo[d] + h * g.n[d];
    g.periodic[d] = false;
  }
  return g;
}

// Per target node q (0 for the other nodes), Σ_j S_qj k_j over the target points j whose kernel
// supports overlap node q's (the row sums of K_t^½ S K_t^½, whose eigenvalues are those of the
// targets' part S K_t of the coupling: the nodes without a target do not enter them; a Gershgorin
// bound where every S_qj ≥ 0, which the wall-modified weights can break within 1.5 cells of a wall,
// so there the row is an estimate whose constant C_T the measurements set), with
// S_qj = Π_d Σ_i w_q,d(i) w_j,d(i) the weight that a force spread from j has in the velocity
// interpolated at q (S_qq is the node's self-weight; the weights those of the grid's sides, the
// boundary-modified Peskin4 within 1.5 cells of a wall). A target holds its node to a point that does
// not move with it, so neighbouring targets pushed the same way do not cancel as springs do: the
// coherent motion of a patch of targets h/2 apart moves the fluid under all of them, and the patch
// oscillates as if each target had the stiffness of its neighbours' too. Measured (docs/verification.md,
// "Stability map"): with c_K k_target in place of this row, target-held walls diverged at 0.85
// (2D) and 1.0 (3D) of the estimate. The cells are a dense box up to dense_limit of them (32 MB at
// the default), a hash map beyond.
template <int D, class K>
std::vector<double> target_rows(const Structure<D>& s, double h, const GridSides<D>& sides,
                                long long dense_limit = 1LL << 22) {
  std::vector<double> rows(s.X.size(), 0.0);
  if (s.targets.empty()) return rows;
  // Anchors neither spread nor interpolate: a target on one (structure files allow it) moves no fluid.
  std::vector<double> k(s.X.size(), 0.0);
  for (const Target<D>& t : s.targets) k[static_cast<std::size_t>(t.node)] += t.k;
  for (int a : s.anchors) k[static_cast<std::size_t>(a)] = 0;
  std::vector<int> nodes;
  for (std::size_t q = 0; q < k.size(); ++q)
    if (k[q] > 0) nodes.push_back(static_cast<int>(q));
  if (nodes.empty()) return rows;  // targets of stiffness 0 only
  // S_qj = Σ over the cells of w_q w_j (the weights are products over the axes), so the row of every
  // node is the interpolation, with its own weights, of the targets' stiffnesses spread with theirs:
  // τ = J S k. Two passes over the nodes' supports on a box of cells around them (a periodic axis
  // whole, its cells wrapped), dense unless it would be large.
  constexpr int S = K::support;
  std::vector<std::array<AxisWeights<K>, D>> w(nodes.size());
  std::array<long long, D> lo{}, ext{};
  for (int d = 0; d < D; ++d) lo[d] = std::numeric_limits<long long>::max(), ext[d] = 0;
  for (std::size_t m = 0; m < nodes.size(); ++m)
    for (int d = 0; d < D; ++d) {
      w[m][d] = axis_weights<K>(s.X[static_cast<std::size_t>(nodes[m])][d], sides.lo[d], h, sides.n[d],
                                sides.periodic[d]);
      lo[d] = std::min<long long>(lo[d], w[m][d].first);
      ext[d] = std::max<long long>(ext[d], w[m][d].first + S);  // the end, for now
    }
  long long cells = 1;
  for (int d = 0; d < D; ++d) {
    if (sides.periodic[d])
      lo[d] = 0, ext[d] = sides.n[d];
    else
      ext[d] -= lo[d];
    cells *= ext[d];
  }
  const bool dense = cells <= dense_limit;
  std::vector<double> box(dense ? static_cast<std::size_t>(cells) : 0, 0.0);
  std::unordered_map<long long, double> sparse;
  // f(index, weight) over the cells of node m's support.
  const auto for_support = [&](std::size_t m, auto&& f) {
    std::array<int, D> a{};
    while (true) {
      long long at = 0;
      double wt = 1;
      for (int d = D - 1; d >= 0; --d) {
        long long c = w[m][d].first + a[d] - lo[d];
        if (sides.periodic[d]) c = ((c % sides.n[d]) + sides.n[d]) % sides.n[d];
        at = at * ext[d] + c;
        wt *= w[m][d].w[static_cast<std::size_t>(a[d])];
      }
      f(at, wt);
      int d = 0;
      while (d < D && ++a[d] == S) a[d] = 0, ++d;
      if (d == D) break;
    }
  };
  for (std::size_t m = 0; m < nodes.size(); ++m) {
    const double km = k[static_cast<std::size_t>(nodes[m])];
    for_support(m, [&](long long at, double wt) {
      (dense ? box[static_cast<std::size_t>(at)] : sparse[at]) += wt * km;
    });
  }
  for (std::size_t m = 0; m < nodes.size(); ++m) {
    double row = 0;
    for_support(m, [&](long long at, double wt) {
      row += wt * (dense ? box[static_cast<std::size_t>(at)] : sparse[at]);
    });
    rows[static_cast<std::size_t>(nodes[m])] = row;
  }
  return rows;
}

// Δt_IB with the walls of the grid: per node that moves (anchors neither spread nor move), its springs'
// and beams' stiffness row times its own self-weight c_K, plus its targets' row (target_rows); the
// estimate takes the largest over the nodes. Within 1.5 cells of a wall the boundary-modified Peskin4
// puts more weight on fewer cells, Σw² = 0.81 half a cell from the wall and 1.25 on it against 3/8
// inside, so a node there oscillates faster: a Δt the uniform estimate allows diverged next to a wall
// (a pipe's rings half a cell from its inflow face at Δt = 2.75e-4, stable at 1.8e-4;
// docs/verification.md). Elsewhere c_K is the kernel's mean self-weight.
template <int D, class K>
double stable_dt_estimate(const Structure<D>& s, double h, double rho, const GridSides<D>& sides);

// The same with the constants given: Δt = sqrt(ρ h^D / max_q (c_q row_q / C² + held_q / C_T²)) with
// C for the springs and beams and C_T for the targets (bench_ib_stability measures both with 1).
template <int D, class K>
double stable_dt_estimate(const Structure<D>& s, double h, double rho, const GridSides<D>& sides, double C,
                          double C_t);

// Δt_IB of structure s on spacing h with kernel K in a fluid of density ρ (infinite without forces),
// away from any wall.
template <int D, class K>
double stable_dt_estimate(const Structure<D>& s, double h, double rho) {
  return stable_dt_estimate<D, K>(s, h, rho, open_sides(s, h));
}

template <int D, class K>
double stable_dt_estimate(const Structure<D>& s, double h, double rho, const GridSides<D>& sides) {
  return stable_dt_estimate<D, K>(s, h, rho, sides, stability_constant<D>(), target_stability_constant<D>());
}

template <int D, class K>
double stable_dt_estimate(const Structure<D>& s, double h, double rho, const GridSides<D>& sides, double C,
                          double C_t) {
  const std::vector<double> row = stiffness_rows(s, s.X, false);
  const std::vector<double> held = target_rows<D, K>(s, h, sides);
  std::vector<char> anchored(s.X.size(), 0);
  for (int a : s.anchors) anchored[static_cast<std::size_t>(a)] = 1;
  const double mean = kernel_self_weight<K>();
  double worst = 0;
  for (std::size_t q = 0; q < s.X.size(); ++q) {
    if (anchored[q] || !(row[q] > 0 || held[q] > 0)) continue;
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
    worst = std::max(worst, c * row[q] / (C * C) + held[q] / (C_t * C_t));
  }
  if (!(worst > 0)) return INFINITY;
  return std::sqrt(rho * std::pow(h, D) / worst);
}

}  // namespace valveflow::ib
