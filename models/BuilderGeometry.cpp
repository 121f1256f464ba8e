#include "models/BuilderGeometry.h"

#include <fmt/format.h>

#include <algorithm>

#include "amr/Error.h"

namespace valveflow::models::geometry {

Frame frame(const StructureInput& in) {
  Frame f;
  f.a = in.text("axis")[0] - 'x';
  for (int d = 0; d < 3; ++d) f.c[d] = in.numbers("center")[static_cast<std::size_t>(d)];
  return f;
}

double spacing(const StructureInput& in) {
  const double ds = in.number("spacing");
  return ds > 0 ? ds : 0.5 * in.finest_spacing();
}

std::vector<BuilderKey> placement_keys() {
  const char* who = "aortic_root, aortic_leaflets, pipe, mitral_leaflets: ";
  return {
      number_key("radius", 1.25, "cm", std::string(who) + "the vessel's radius (the root's basal radius r_b)",
                 0.0, true),
      text_key("axis", "z",
               std::string(who) +
                   "the axis the vessel runs along; structure.center is the centre of its basal ring "
                   "(aortic), of its annulus (mitral), a point on its axis (pipe)",
               {"x", "y", "z"}),
      number_key("rotation", 0.0, "deg",
                 std::string(who) +
                     "angle about the axis, from the axis after it in x, y, z, of the first "
                     "commissure (aortic; the others at +120°, +240°) or of the anterior leaflet's "
                     "middle (mitral)"),
      number_key("spacing", 0.0, "cm", std::string(who) + "node spacing; 0: half a finest cell", 0.0),
  };
}

BuilderKey gap_key() {
  return number_key(
      "gap", 0.0, "cm",
      "aortic_leaflets, mitral_leaflets: distance between neighbouring leaflets' free edges as built "
      "(nodes that coincide interpolate the same velocity and never part); 0: a finest cell",
      0.0);
}

void check_fits(const StructureInput& in, const Frame& f, double R, const char* what) {
  // Two finest cells (the kernel's half-width): a vessel pressed against a side of the box is not
  // what a root or a pipe is (a node of one there left the domain within 7 steps).
  const double margin = 2 * in.finest_spacing();
  for (int t : {(f.a + 1) % 3, (f.a + 2) % 3}) {
    const double lo = in.lo()[static_cast<std::size_t>(t)], hi = in.hi()[static_cast<std::size_t>(t)];
    if (f.c[t] - R - margin < lo || f.c[t] + R + margin > hi)
      throw InputError(fmt::format(
          "{}: key '{}': {} reaches {:.4g} cm from the axis, within two finest cells ({:.4g} cm) of the "
          "domain's side {} = [{}, {}] about the centre {}",
          in.where("center"), in.key("center"), what, R, margin, "xyz"[t], lo, hi, f.c[t]));
  }
}

Structure<3> tube(const StructureInput& in, const Frame& f, const std::function<double(double, double)>& r,
                  double theta_m, double z0, double z1, double R_max, const std::string& family) {
  const double ds = spacing(in), width = in.number("width");
  // Layers no closer than a finest cell: closer, their targets act on the same fluid together, and
  // the wall diverged at the stable-Δt estimate (three layers 0.05 cm apart on a finest spacing of
  // 0.31 cm from step 2, two 0.1 apart on 0.156 from step 18; one layer ran on both).
  const int asked = static_cast<int>(in.integer("layers"));
  const int layers =
      asked > 1 ? std::clamp(1 + static_cast<int>(std::floor(width / in.finest_spacing() + 1e-9)), 1, asked)
                : 1;
  // Rings at equal arc length along the meridian θ_m (a sinus rises steeply from the basal ring:
  // equal steps in z would take long steps along the wall there).
  std::vector<double> zs, meridian{0.0};
  const int m = 16 * (1 + static_cast<int>(std::ceil((z1 - z0) / ds)));
  for (int q = 0; q <= m; ++q) zs.push_back(z0 + (z1 - z0) * q / m);
  for (int q = 0; q < m; ++q)
    meridian.push_back(meridian.back() +
                       std::hypot(zs[q + 1] - zs[q], r(theta_m, zs[q + 1]) - r(theta_m, zs[q])));
  const int M = 1 + static_cast<int>(std::ceil(meridian.back() / ds));
  const int N = std::max(12, static_cast<int>(std::ceil(2 * M_PI * R_max / ds)));
  if (static_cast<double>(layers) * M * N > 1e7)
    throw InputError(fmt::format("{}: key '{}': the wall would have {:.3g} nodes (more than 10⁷)",
                                 in.where("spacing"), in.key("spacing"),
                                 static_cast<double>(layers) * M * N));
  std::vector<double> ring_z(static_cast<std::size_t>(M));
  for (int i = 0, q = 0; i < M; ++i) {
    const double target = meridian.back() * i / (M - 1);
    while (q + 2 < static_cast<int>(meridian.size()) && meridian[q + 1] < target) ++q;
    const double w = std::clamp((target - meridian[q]) / (meridian[q + 1] - meridian[q]), 0.0, 1.0);
    ring_z[static_cast<std::size_t>(i)] = i == M - 1 ? z1 : zs[q] + w * (zs[q + 1] - zs[q]);
  }
  // Each ring's nodes at equal arc length along it (three arcs meet in cusps at the commissures, where
  // equal angles would take longer steps), the layers outward at the same angles.
  std::vector<double> angles(static_cast<std::size_t>(M) * N);
  for (int i = 0; i < M; ++i) {
    const double z = ring_z[static_cast<std::size_t>(i)];
    constexpr int n = 1024;
    std::vector<double> arc(n + 1, 0.0);
    for (int q = 0; q < n; ++q) {
      const double t0 = theta_m + 2 * M_PI * q / n, t1 = theta_m + 2 * M_PI * (q + 1) / n;
      arc[q + 1] = arc[q] + distance(f.polar(r(t0, z), t0, z), f.polar(r(t1, z), t1, z));
    }
    int q = 0;
    for (int j = 0; j < N; ++j) {
      const double target = arc[n] * j / N;
      while (q + 1 < n && arc[q + 1] < target) ++q;
      const double w = arc[q + 1] > arc[q] ? (target - arc[q]) / (arc[q + 1] - arc[q]) : 0.0;
      angles[static_cast<std::size_t>(i) * N + j] = theta_m + 2 * M_PI * (q + w) / n;
    }
  }
  Structure<3> s;
  s.name = in.name();
  s.families = {family};
  const auto node = [&](int l, int i, int j) { return (l * M + i) * N + j; };
  for (int l = 0; l < layers; ++l)
    for (int i = 0; i < M; ++i)
      for (int j = 0; j < N; ++j) {
        const double theta = angles[static_cast<std::size_t>(i) * N + j],
                     z = ring_z[static_cast<std::size_t>(i)];
        s.X.push_back(f.polar(r(theta, z) + (layers > 1 ? width * l / (layers - 1) : 0.0), theta, z));
      }
  const double Ks = in.number("stretch_stiffness");
  const auto add = [&](int a, int b) {
    s.springs.push_back(at_rest(s.X, a, b, Ks / distance(s.X[a], s.X[b]), 0));
  };
  for (int l = 0; l < layers; ++l)
    for (int i = 0; i < M; ++i)
      for (int j = 0; j < N; ++j) {
        add(node(l, i, j), node(l, i, (j + 1) % N));
        if (i + 1 < M) add(node(l, i, j), node(l, i + 1, j));
        if (l + 1 < layers) add(node(l, i, j), node(l + 1, i, j));
      }
  for (int l = 0; l < layers; ++l)
    for (int j = 0; j < N; ++j) {
      s.anchors.push_back(node(l, 0, j));
      s.anchors.push_back(node(l, M - 1, j));
      s.add_to_set("ring_lo", {node(l, 0, j)});
      s.add_to_set("ring_hi", {node(l, M - 1, j)});
    }
  return s;
}

std::pair<int, int> loft_counts(const std::function<Vec<3>(double)>& A,
                                const std::function<Vec<3>(double)>& F, double ds, bool even) {
  constexpr int m = 256;
  double speed = 0, column = 0;
  for (int i = 0; i <= m; ++i) {
    const double x0 = static_cast<double>(i) / m, x1 = static_cast<double>(std::min(i + 1, m)) / m;
    const Vec<3> a0 = A(x0), f0 = F(x0), a1 = A(x1), f1 = F(x1);
    column = std::max(column, distance(a0, f0));
    if (i == m) break;
    for (int k = 0; k <= 8; ++k) {
      const double v = k / 8.0;
      Vec<3> p{}, q{};
      for (int d = 0; d < 3; ++d) {
        p[d] = (1 - v) * a0[d] + v * f0[d];
        q[d] = (1 - v) * a1[d] + v * f1[d];
      }
      speed = std::max(speed, distance(p, q) * m);
    }
  }
  int J = std::max(4, static_cast<int>(std::ceil(speed / ds)));
  if (even && J % 2) ++J;
  return {J, std::max(2, static_cast<int>(std::ceil(column / ds)))};
}

double arc_length(const std::function<Vec<3>(double)>& curve) {
  double L = 0;
  for (int i = 0; i < 256; ++i) L += distance(curve(i / 256.0), curve((i + 1) / 256.0));
  return L;
}

void Loft::add_sets(Structure<3>& s, const std::string& whole) const {
  std::vector<int> all, edge, attached;
  for (int j = 0; j <= J; ++j)
    for (int k = 0; k <= K; ++k) {
      all.push_back(node(j, k));
      if (k == K) edge.push_back(node(j, k));
      if (anchored(j, k)) attached.push_back(node(j, k));
    }
  s.add_to_set(whole, all);
  s.add_to_set("free_edge", edge);
  s.add_to_set("attachment", attached);
}

Loft loft(Structure<3>& s, const Frame& f, const std::function<Vec<3>(double)>& A,
          const std::function<Vec<3>(double)>& F, int J, int K, double Sc, double Sr, int fc, int fr,
          bool single_ends, double belly) {
  Loft g{s.size(), J, K, single_ends};
  if (single_ends) {
    s.X.push_back(A(0));
    s.X.push_back(A(1));
    s.anchors.push_back(g.first);
    s.anchors.push_back(g.first + 1);
  }
  for (int j = single_ends ? 1 : 0; j <= (single_ends ? J - 1 : J); ++j) {
    const double x = static_cast<double>(j) / J;
    const Vec<3> a = A(x), b = F(x);
    for (int k = 0; k <= K; ++k) {
      const double v = static_cast<double>(k) / K;
      Vec<3> X{};
      for (int d = 0; d < 3; ++d) X[d] = (1 - v) * a[d] + v * b[d];
      X[f.a] -= belly * 4 * v * (1 - v) * std::sin(M_PI * x);
      s.X.push_back(X);
      if (g.anchored(j, k)) s.anchors.push_back(g.node(j, k));
    }
  }
  // The strip a link carries: half the way to the neighbouring fibers on either side, measured
  // perpendicular to the link (the mesh is skewed where the columns converge).
  const auto half_way = [&](int a, int b) {
    Vec<3> w{};
    for (int d = 0; d < 3; ++d) w[d] = 0.5 * (s.X[b][d] - s.X[a][d]);
    return w;
  };
  const auto across = [&](const Vec<3>& w, int a, int b) {
    const double l = distance(s.X[a], s.X[b]);
    double dot = 0, w2 = 0;
    for (int d = 0; d < 3; ++d) {
      dot += w[d] * (s.X[b][d] - s.X[a][d]) / l;
      w2 += w[d] * w[d];
    }
    return std::sqrt(std::max(0.0, w2 - dot * dot));
  };
  // Across a row at (j, k): from the row below to the row above (half of it at the free edge); none
  // at a single end node. Across a column at (j, k): from the column before to the column after.
  const auto row_strip = [&](int j, int k, int a, int b) {
    if (single_ends && (j == 0 || j == J)) return -1.0;
    return across(half_way(g.node(j, std::max(0, k - 1)), g.node(j, std::min(K, k + 1))), a, b);
  };
  const auto column_strip = [&](int j, int k, int a, int b) {
    return across(half_way(g.node(std::max(0, j - 1), k), g.node(std::min(J, j + 1), k)), a, b);
  };
  for (int k = 1; k <= K; ++k)
    for (int j = 0; j < J; ++j) {
      const int a = g.node(j, k), b = g.node(j + 1, k);
      if (g.anchored(j, k) && g.anchored(j + 1, k)) continue;
      const double wa = row_strip(j, k, a, b), wb = row_strip(j + 1, k, a, b);
      const double w = wa < 0 ? wb : wb < 0 ? wa : 0.5 * (wa + wb);
      s.springs.push_back(at_rest(s.X, a, b, Sc * w / distance(s.X[a], s.X[b]), fc));
    }
  for (int j = 1; j < J; ++j)
    for (int k = 0; k < K; ++k) {
      const int a = g.node(j, k), b = g.node(j, k + 1);
      const double w = 0.5 * (column_strip(j, k, a, b) + column_strip(j, k + 1, a, b));
      s.springs.push_back(at_rest(s.X, a, b, Sr * w / distance(s.X[a], s.X[b]), fr));
    }
  return g;
}

}  // namespace valveflow::models::geometry
