// A Lagrangian structure (paper §2.2): nodes X_q and the forces between them, as nodal forces (the
// force density times the node's Lagrangian volume Δq Δr Δs, what spreading (2.12) takes):
//   springs  between nodes a and b, tension T = k(|d| − L₀) along d = X_b − X_a (L₀ = 0: a
//            zero-rest-length spring, T = k|d|);
//   targets  a node tied to a position X₀ by F = k (X₀ − X);
//   anchors  nodes that stay where they are and neither spread nor interpolate (boundary anchor
//            points: the forces on them go into the wall they are attached to).
// Positions are not wrapped into a periodic domain (a structure across a periodic side keeps its
// shape); the transfer operators wrap.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "amr/Error.h"

namespace valveflow::ib {

template <int D>
using Vec = std::array<double, D>;

struct Spring {
  int a = 0, b = 0;
  double k = 0;     // stiffness (force per length)
  double rest = 0;  // rest length L₀
};

template <int D>
struct Target {
  int node = 0;
  double k = 0;  // stiffness (force per length)
  Vec<D> X0{};
};

template <int D>
struct Structure {
  std::string name;
  std::vector<Vec<D>> X;
  std::vector<Spring> springs;
  std::vector<Target<D>> targets;
  std::vector<int> anchors;

  int size() const { return static_cast<int>(X.size()); }

  // The nodal forces of the configuration Y (Y.size() == X.size()).
  std::vector<Vec<D>> forces(const std::vector<Vec<D>>& Y) const {
    std::vector<Vec<D>> F(Y.size(), Vec<D>{});
    for (const Spring& s : springs) {
      Vec<D> d{};
      double len2 = 0;
      for (int c = 0; c < D; ++c) {
        d[c] = Y[s.b][c] - Y[s.a][c];
        len2 += d[c] * d[c];
      }
      // T d/|d| with T = k(|d| − L₀): k d − k L₀ d/|d|.
      const double len = std::sqrt(len2);
      const double f = s.rest == 0 ? s.k : (len > 0 ? s.k * (len - s.rest) / len : 0.0);
      for (int c = 0; c < D; ++c) {
        F[s.a][c] += f * d[c];
        F[s.b][c] -= f * d[c];
      }
    }
    for (const Target<D>& t : targets)
      for (int c = 0; c < D; ++c) F[t.node][c] += t.k * (t.X0[c] - Y[t.node][c]);
    return F;
  }

  // The elastic energy of Y: Σ ½k(|d| − L₀)² over the springs and ½k|X₀ − X|² over the targets.
  double energy(const std::vector<Vec<D>>& Y) const {
    double e = 0;
    for (const Spring& s : springs) {
      double len2 = 0;
      for (int c = 0; c < D; ++c) len2 += (Y[s.b][c] - Y[s.a][c]) * (Y[s.b][c] - Y[s.a][c]);
      const double stretch = std::sqrt(len2) - s.rest;
      e += 0.5 * s.k * stretch * stretch;
    }
    for (const Target<D>& t : targets) {
      double r2 = 0;
      for (int c = 0; c < D; ++c) r2 += (t.X0[c] - Y[t.node][c]) * (t.X0[c] - Y[t.node][c]);
      e += 0.5 * t.k * r2;
    }
    return e;
  }

  // Error naming the structure when a spring or target names a node it does not have.
  void check() const {
    const auto bad = [&](const std::string& what, int i) {
      throw InputError("structure '" + name + "': " + what + " names node " + std::to_string(i) + " of " +
                       std::to_string(size()));
    };
    for (std::size_t s = 0; s < springs.size(); ++s) {
      if (springs[s].a < 0 || springs[s].a >= size()) bad("spring " + std::to_string(s), springs[s].a);
      if (springs[s].b < 0 || springs[s].b >= size()) bad("spring " + std::to_string(s), springs[s].b);
    }
    for (std::size_t t = 0; t < targets.size(); ++t)
      if (targets[t].node < 0 || targets[t].node >= size())
        bad("target " + std::to_string(t), targets[t].node);
  }
};

// A closed ellipse of n nodes (2D), equally spaced in the angle, with zero-rest-length springs between
// neighbours of stiffness T/Δs₀, Δs₀ = 2π√(ab)/n: a membrane of tension T·(stretch) whose relaxed
// circle of radius √(ab) (the same area) holds the pressure jump T/√(ab) (Laplace).
inline Structure<2> ellipse(const std::string& name, Vec<2> centre, double a, double b, int n, double T) {
  Structure<2> s;
  s.name = name;
  const double ds0 = 2 * M_PI * std::sqrt(a * b) / n;
  for (int q = 0; q < n; ++q) {
    const double th = 2 * M_PI * q / n;
    s.X.push_back({centre[0] + a * std::cos(th), centre[1] + b * std::sin(th)});
    s.springs.push_back({q, (q + 1) % n, T / ds0, 0.0});
  }
  return s;
}

// The area enclosed by a closed polygon of the nodes in order (2D, the shoelace formula).
inline double enclosed_area(const std::vector<Vec<2>>& X) {
  double a = 0;
  for (std::size_t q = 0; q < X.size(); ++q) {
    const auto& p = X[q];
    const auto& r = X[(q + 1) % X.size()];
    a += p[0] * r[1] - r[0] * p[1];
  }
  return 0.5 * a;
}

}  // namespace valveflow::ib

namespace valveflow::ib {

// A closed ellipsoidal membrane of n nodes (3D): the Fibonacci points of the unit sphere scaled by
// the semi-axes, each joined to its k nearest neighbours on the sphere by zero-rest-length springs of
// stiffness T/h_s (h_s the mean spacing √(4π/n) on the sphere of the same mean radius). Like the
// ellipse, it pulls itself towards the sphere of its volume.
inline Structure<3> ellipsoid(const std::string& name, Vec<3> centre, Vec<3> semi, int n, double T,
                              int k = 6) {
  Structure<3> s;
  s.name = name;
  std::vector<Vec<3>> unit(n);
  const double golden = M_PI * (3 - std::sqrt(5.0));
  for (int q = 0; q < n; ++q) {
    const double z = 1 - 2 * (q + 0.5) / n, r = std::sqrt(1 - z * z), th = golden * q;
    unit[q] = {r * std::cos(th), r * std::sin(th), z};
    s.X.push_back({centre[0] + semi[0] * unit[q][0], centre[1] + semi[1] * unit[q][1],
                   centre[2] + semi[2] * unit[q][2]});
  }
  const double R = std::cbrt(semi[0] * semi[1] * semi[2]);
  const double hs = R * std::sqrt(4 * M_PI / n);
  std::vector<std::pair<int, int>> pairs;
  for (int q = 0; q < n; ++q) {
    std::vector<std::pair<double, int>> d;
    for (int p = 0; p < n; ++p) {
      if (p == q) continue;
      double r2 = 0;
      for (int c = 0; c < 3; ++c) r2 += (unit[p][c] - unit[q][c]) * (unit[p][c] - unit[q][c]);
      d.push_back({r2, p});
    }
    std::partial_sort(d.begin(), d.begin() + k, d.end());
    for (int j = 0; j < k; ++j) pairs.push_back(std::minmax(q, d[j].second));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  for (const auto& [a, b] : pairs) s.springs.push_back({a, b, T / hs, 0.0});
  return s;
}

}  // namespace valveflow::ib
