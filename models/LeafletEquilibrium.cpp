#include "models/LeafletEquilibrium.h"

#include <fmt/format.h>

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>

namespace valveflow::models {

namespace {

using V3 = std::array<double, 3>;

V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const V3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// A link between nodes a and b of family f with its first length.
struct Link {
  int a, b, family;  // family 0 circumferential, 1 radial
  double first;
};

std::vector<Link> links_of(const LeafletNet& n, const std::vector<double>& lc,
                           const std::vector<double>& lr) {
  std::vector<Link> L;
  for (int j = 0; j < n.J; ++j)
    for (int k = 0; k <= n.K; ++k) L.push_back({n.at(j, k), n.at(j + 1, k), 0, lc[j * (n.K + 1) + k]});
  for (int j = 0; j <= n.J; ++j)
    for (int k = 0; k < n.K; ++k) L.push_back({n.at(j, k), n.at(j, k + 1), 1, lr[j * n.K + k]});
  return L;
}

void first_lengths(const LeafletNet& n, std::vector<double>& lc, std::vector<double>& lr) {
  lc.assign(static_cast<std::size_t>(n.J * (n.K + 1)), 0.0);
  lr.assign(static_cast<std::size_t>((n.J + 1) * n.K), 0.0);
  for (int j = 0; j < n.J; ++j)
    for (int k = 0; k <= n.K; ++k) lc[j * (n.K + 1) + k] = norm(sub(n.X[n.at(j + 1, k)], n.X[n.at(j, k)]));
  for (int j = 0; j <= n.J; ++j)
    for (int k = 0; k < n.K; ++k) lr[j * n.K + k] = norm(sub(n.X[n.at(j, k + 1)], n.X[n.at(j, k)]));
}

// T(ℓ)/ℓ and its derivative in ℓ for T = T₀ ℓ²/(ℓ² + s²).
void tension_over_length(double T0, double s, double l, double& g, double& dg) {
  const double q = l * l + s * s;
  g = T0 * l / q;
  dg = T0 * (s * s - l * l) / (q * q);
}

// The residual (and, with J non-null, its Jacobian over the free nodes' unknowns `index`).
std::vector<double> residual(const LeafletNet& n, const std::vector<Link>& links, const EquilibriumOptions& o,
                             double p, const std::vector<int>& index,
                             std::vector<Eigen::Triplet<double>>* J) {
  const int N = static_cast<int>(n.X.size());
  std::vector<double> F(static_cast<std::size_t>(3 * N), 0.0);
  const auto add_block = [&](int row_node, int col_node, const double(&B)[3][3]) {
    if (!J) return;
    const int r = index[static_cast<std::size_t>(row_node)], c = index[static_cast<std::size_t>(col_node)];
    if (r < 0 || c < 0) return;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        if (B[a][b] != 0) J->emplace_back(3 * r + a, 3 * c + b, B[a][b]);
  };
  for (const Link& l : links) {
    if (!(l.first > 0)) continue;  // the commissure's coincident nodes
    const V3 D = sub(n.X[l.b], n.X[l.a]);
    const double len = norm(D);
    if (!(len > 0)) continue;
    const double T0 = l.family == 0 ? o.Tc : o.Tr, c = l.family == 0 ? o.cc : o.cr;
    double g = 0, dg = 0;
    tension_over_length(T0, c * l.first, len, g, dg);
    for (int d = 0; d < 3; ++d) {
      F[3 * l.a + d] += g * D[d];
      F[3 * l.b + d] -= g * D[d];
    }
    if (J) {
      double B[3][3], M[3][3];  // ∂(g D)/∂X_b, and its negative
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
          B[a][b] = (a == b ? g : 0.0) + dg * D[a] * D[b] / len;
          M[a][b] = -B[a][b];
        }
      add_block(l.a, l.b, B);
      add_block(l.a, l.a, M);
      add_block(l.b, l.a, B);
      add_block(l.b, l.b, M);
    }
  }
  const double q = 0.25 * p;
  for (int j = 1; j < n.J; ++j)
    for (int k = 1; k < n.K; ++k) {
      const int i = n.at(j, k);
      if (n.held[static_cast<std::size_t>(i)]) continue;
      const V3 a = sub(n.X[n.at(j + 1, k)], n.X[n.at(j - 1, k)]);
      const V3 b = sub(n.X[n.at(j, k + 1)], n.X[n.at(j, k - 1)]);
      const V3 P = cross(a, b);
      for (int d = 0; d < 3; ++d) F[3 * i + d] += q * P[d];
      if (J) {
        // ∂(a × b)/∂a = −[b]×, ∂(a × b)/∂b = [a]×.
        const auto skew = [](const V3& v, double s, double(&B)[3][3]) {
          B[0][0] = 0, B[0][1] = -s * v[2], B[0][2] = s * v[1];
          B[1][0] = s * v[2], B[1][1] = 0, B[1][2] = -s * v[0];
          B[2][0] = -s * v[1], B[2][1] = s * v[0], B[2][2] = 0;
        };
        double B[3][3];
        skew(b, -q, B);
        add_block(i, n.at(j + 1, k), B);
        skew(b, q, B);
        add_block(i, n.at(j - 1, k), B);
        skew(a, q, B);
        add_block(i, n.at(j, k + 1), B);
        skew(a, -q, B);
        add_block(i, n.at(j, k - 1), B);
      }
    }
  for (int i = 0; i < N; ++i)
    if (n.held[static_cast<std::size_t>(i)]) F[3 * i] = F[3 * i + 1] = F[3 * i + 2] = 0;
  return F;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}
double norm2(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m += x * x;
  return std::sqrt(m);
}

}  // namespace

std::vector<double> equilibrium_residual(const LeafletNet& net, const std::vector<double>& lc,
                                         const std::vector<double>& lr, const EquilibriumOptions& o,
                                         double p) {
  return residual(net, links_of(net, lc, lr), o, p, {}, nullptr);
}

EquilibriumResult solve_leaflet_equilibrium(const LeafletNet& first, const EquilibriumOptions& o,
                                            const std::vector<std::array<double, 3>>* start) {
  EquilibriumResult r;
  r.net = first;
  if (start) r.net.X = *start;
  LeafletNet& n = r.net;
  std::vector<double> lc, lr;
  first_lengths(first, lc, lr);
  const std::vector<Link> links = links_of(first, lc, lr);
  // The pressure acts on inner nodes only (a quad on every side): the net's border must be held.
  for (int j = 0; j <= n.J; ++j)
    for (int k = 0; k <= n.K; ++k)
      if ((j == 0 || j == n.J || k == 0 || k == n.K) && !n.held[static_cast<std::size_t>(n.at(j, k))]) {
        r.why = fmt::format("node ({}, {}) on the net's border is not held", j, k);
        return r;
      }
  std::vector<int> index(n.X.size(), -1);
  int unknowns = 0;
  for (std::size_t i = 0; i < n.X.size(); ++i)
    if (!n.held[i]) index[i] = unknowns++;
  double mean = 0;
  int count = 0;
  for (const Link& l : links)
    if (l.first > 0) mean += l.first, ++count;
  mean /= std::max(1, count);
  const double scale = std::max(std::abs(o.pressure) * mean * mean, std::max(o.Tc, o.Tr) * 1e-3);
  // Continuation: p from a fraction of it to all of it, the increment halved after a failed step.
  double done = 0, step = 1.0 / std::max(1, o.steps);
  while (done < 1) {
    const double s = std::min(1.0, done + step), p = s * o.pressure;
    const LeafletNet before = n;
    bool ok = false;
    for (int it = 0; it < o.max_newton; ++it) {
      std::vector<Eigen::Triplet<double>> trip;
      std::vector<double> F = residual(n, links, o, p, index, &trip);
      const double res = max_abs(F);
      if (res < o.tol * scale) {
        ok = true;
        break;
      }
      Eigen::SparseMatrix<double> A(3 * unknowns, 3 * unknowns);
      A.setFromTriplets(trip.begin(), trip.end());
      Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
      lu.compute(A);
      if (lu.info() != Eigen::Success) break;
      Eigen::VectorXd rhs(3 * unknowns);
      for (std::size_t i = 0; i < n.X.size(); ++i)
        if (index[i] >= 0)
          for (int d = 0; d < 3; ++d) rhs[3 * index[i] + d] = -F[3 * i + d];
      const Eigen::VectorXd dx = lu.solve(rhs);
      if (lu.info() != Eigen::Success || !dx.allFinite()) break;
      // Backtracking: the step halved until |F|₂ falls.
      const double f0 = norm2(F);
      const LeafletNet here = n;
      bool fell = false;
      for (double lambda = 1; lambda > 1.0 / 256; lambda *= 0.5) {
        for (std::size_t i = 0; i < n.X.size(); ++i)
          if (index[i] >= 0)
            for (int d = 0; d < 3; ++d) n.X[i][d] = here.X[i][d] + lambda * dx[3 * index[i] + d];
        if (norm2(residual(n, links, o, p, index, nullptr)) < (1 - 1e-4 * lambda) * f0) {
          fell = true;
          break;
        }
      }
      ++r.newton_iterations;
      if (!fell) {
        n = here;
        break;
      }
    }
    if (ok) {
      done = s;
      step = std::min(2 * step, 1.0 - done > 0 ? 1.0 - done : step);
    } else {
      n = before;
      step *= 0.5;
      if (step < 1e-3) {
        r.why = fmt::format("no equilibrium beyond {:.3g} of the pressure (Newton did not converge)", done);
        r.residual = max_abs(residual(n, links, o, done * o.pressure, index, nullptr));
        return r;
      }
    }
  }
  r.converged = true;
  r.residual = max_abs(residual(n, links, o, o.pressure, index, nullptr));
  for (const Link& l : links) {
    const double len = norm(sub(n.X[l.b], n.X[l.a]));
    double g = 0, dg = 0;
    tension_over_length(l.family == 0 ? o.Tc : o.Tr, (l.family == 0 ? o.cc : o.cr) * l.first, len, g, dg);
    (l.family == 0 ? r.circ_length : r.rad_length).push_back(len);
    (l.family == 0 ? r.circ_tension : r.rad_tension).push_back(l.first > 0 ? g * len : 0.0);
  }
  return r;
}

}  // namespace valveflow::models
