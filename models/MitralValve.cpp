#include "models/MitralValve.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "amr/Error.h"
#include "models/BuilderGeometry.h"

namespace valveflow::models {

using namespace geometry;

namespace {

Structure<3> build_mitral(const StructureInput& in) {
  const Frame f = frame(in);
  const double R = in.number("radius"), ds = spacing(in), Lc = in.number("coaptation_length");
  const double off = in.number("coaptation_offset"), ac = in.number("commissure_angle") * M_PI / 180;
  const double gap = in.number("gap") > 0 ? in.number("gap") : in.finest_spacing();
  const double phi = in.number("rotation") * M_PI / 180, Lp = in.number("papillary_distance");
  const double ps = in.number("papillary_offset"), EA = in.number("chord_stiffness");
  const double slack = in.number("chord_slack");
  const double sc = R * std::sin(ac), tc = R * std::cos(ac);
  if (!(ac > 0 && ac < 0.5 * M_PI))
    throw InputError(fmt::format("{}: key '{}' must lie in (0°, 90°)", in.where("commissure_angle"),
                                 in.key("commissure_angle")));
  if (!(gap < 0.5 * R))
    throw InputError(
        fmt::format("{}: the leaflets' gap {} must be below half the radius {} (key '{}'; "
                    "0: one finest cell): refine the grid or set it",
                    in.where(in.number("gap") > 0 ? "gap" : "kind"), gap, R, in.key("gap")));
  if (!(off < R - gap))
    throw InputError(
        fmt::format("{}: key '{}' = {} puts the coaptation at or beyond the posterior wall (radius {}, "
                    "less half the gap {} on either side)",
                    in.where("coaptation_offset"), in.key("coaptation_offset"), off, R, gap));
  if (!(-off < tc))
    throw InputError(
        fmt::format("{}: key '{}' = {} puts the coaptation beyond the commissures' chord (t = {:.4g})",
                    in.where("coaptation_offset"), in.key("coaptation_offset"), off, tc));
  if (!(Lp > Lc))
    throw InputError(fmt::format("{}: key '{}' = {} must lie downstream of the coaptation ({} = {})",
                                 in.where("papillary_distance"), in.key("papillary_distance"), Lp,
                                 in.key("coaptation_length"), Lc));
  if (!(ps < R))
    throw InputError(fmt::format("{}: key '{}' = {} puts the papillary points outside the pipe (radius {})",
                                 in.where("papillary_offset"), in.key("papillary_offset"), ps, R));
  check_fits(in, f, R, "the annulus");
  const double w_hi = in.hi()[static_cast<std::size_t>(f.a)] - f.c[f.a] - 2 * in.finest_spacing();
  const double w_lo = in.lo()[static_cast<std::size_t>(f.a)] - f.c[f.a] + 2 * in.finest_spacing();
  if (!(Lp < w_hi && w_lo < 0))
    throw InputError(
        fmt::format("{}: key '{}': the valve (its annulus at the centre, the papillary points {} "
                    "downstream) must lie two finest cells inside the domain's faces along {}",
                    in.where("center"), in.key("center"), Lp, "xyz"[f.a]));
  // X = centre + s l + t a + w e_axis, a at angle φ, l = a turned by −90°.
  const double au = std::cos(phi), av = std::sin(phi), lu = std::sin(phi), lv = -std::cos(phi);
  const auto point = [&](double s, double t, double w) { return f.at(s * lu + t * au, s * lv + t * av, w); };
  const auto on_wall = [&](double psi, double w) { return point(R * std::sin(psi), R * std::cos(psi), w); };
  const auto coapt = [&](double s) { return -off + (tc + off) * (s / sc) * (s / sc); };
  const auto taper = [](double x) { return std::min(1.0, 3 * std::sin(M_PI * x)); };
  Structure<3> st;
  st.name = in.name();
  st.families = {"circumferential", "radial", "chordae"};
  const double S = in.number("leaflet_stiffness");
  // The CAPs first: node 0 at s = +p_s, node 1 at −p_s.
  st.X.push_back(point(ps, 0, Lp));
  st.X.push_back(point(-ps, 0, Lp));
  for (int q = 0; q < 2; ++q) st.targets.push_back({q, in.number("cap_stiffness"), 0.0, st.X[q]});
  st.add_to_set("papillary", {0, 1});
  for (int side = 0; side < 2; ++side) {  // 0 anterior, 1 posterior
    const double sign = side == 0 ? 1 : -1;
    const auto attach = [&, side](double x) {
      return on_wall(side == 0 ? ac * (1 - 2 * x) : ac + (2 * M_PI - 2 * ac) * x, 0.0);
    };
    const auto free_edge = [&, sign](double x) {
      const double s = sc * (1 - 2 * x);
      return point(s, coapt(s) + sign * 0.5 * gap * taper(x), Lc);
    };
    const auto [J, K] = loft_counts(attach, free_edge, ds, true);  // even: a middle column
    const std::size_t from = st.springs.size();
    const Loft g = loft(st, f, attach, free_edge, J, K, S, S, 0, 1, false, 0.0);
    g.add_sets(st, side == 0 ? "anterior" : "posterior");
    // A fabric: the membrane's fibers are cables (no compression: it wrinkles). The closed free edge
    // is shorter than the attachment arc (the posterior's by 1.8×: 5.4 cm of annulus, 3.1 cm of
    // coaptation curve), and an open leaflet lies along the wall: the commissural fibers' rest
    // lengths grow from the built length at the annulus to the attachment's share of it at the free
    // edge, so that the leaflet opens without stretching (slack while closed).
    const double ratio = std::max(1.0, arc_length(attach) / arc_length(free_edge));
    for (std::size_t q = from; q < st.springs.size(); ++q) {
      Spring& sp = st.springs[q];
      sp.law = 2;
      if (sp.family != 0) continue;
      const double v = (static_cast<double>((sp.a - g.first) % (K + 1))) / K;  // the row of the link
      const double grow = 1 + v * (ratio - 1);
      sp.rest *= grow;
      sp.k /= grow;  // the same membrane stiffness: k L₀ = S Δ
      sp.ref = sp.rest;
    }
    // The chords: evenly in arc length along the free edge, the end ones 0.2 cm from the commissures.
    const int n = static_cast<int>(in.integer(side == 0 ? "anterior_chords" : "posterior_chords"));
    std::vector<double> arc{0.0};
    for (int j = 1; j <= J; ++j)
      arc.push_back(arc.back() + distance(st.X[g.node(j - 1, K)], st.X[g.node(j, K)]));
    for (int i = 0; i < n; ++i) {
      const double want = n == 1 ? 0.5 * arc.back() : 0.2 + (arc.back() - 0.4) * i / (n - 1);
      int j = 1;
      for (int q = 1; q < J; ++q)
        if (std::abs(arc[q] - want) < std::abs(arc[j] - want)) j = q;
      // Up the column, then free to the CAP on its side of the free edge.
      for (int k = 0; k < K; ++k)
        st.springs.push_back(at_rest(st.X, g.node(j, k), g.node(j, k + 1), 0, 2, 2));
      const int tip = g.node(j, K), cap = j <= J / 2 ? 0 : 1;  // s > 0 on the first half
      st.add_to_set("chordae_tips", {tip});
      const Vec<3> A = st.X[tip], B = st.X[cap];
      const int links = std::max(1, static_cast<int>(std::ceil(distance(A, B) / ds)));
      int prev = tip;
      for (int q = 1; q <= links; ++q) {
        int next = cap;
        if (q < links) {
          Vec<3> X{};
          for (int d = 0; d < 3; ++d) X[d] = A[d] + (B[d] - A[d]) * q / links;
          st.X.push_back(X);
          next = st.size() - 1;
          st.add_to_set("chordae", {next});
        }
        st.springs.push_back(at_rest(st.X, prev, next, 0, 2, 2));
        st.springs.back().rest *= slack;  // the free part's slack
        st.springs.back().ref = st.springs.back().rest;
        prev = next;
      }
    }
  }
  // A chord of cross-section A and modulus E: its links are cables of stiffness E A/ℓ.
  for (auto& sp : st.springs)
    if (sp.family == 2) sp.k = EA / sp.rest;
  return st;
}

}  // namespace

StructureBuilderInfo mitral_leaflets_info() {
  StructureBuilderInfo b;
  b.name = "mitral_leaflets";
  b.doc =
      "3D: the chorded prosthetic mitral valve of §4.1, two closed leaflets on the annulus of a pipe of "
      "`radius` "
      "and their chordae to two papillary points held by targets (models/MitralValve.h)";
  b.dims = {3};
  b.reads = {"center"};
  b.keys = placement_keys();
  b.keys.push_back(gap_key());
  const char* m = "mitral_leaflets: ";
  const auto add = [&](const char* leaf, double def, const char* unit, const std::string& doc,
                       bool positive) {
    b.keys.push_back(number_key(leaf, def, unit, m + doc, 0.0, positive));
  };
  add("coaptation_length", 1.0, "cm", "how far downstream of the annulus the closed leaflets meet", true);
  add("coaptation_offset", 0.39, "cm",
      "how far towards the posterior wall the coaptation curve's middle lies "
      "(0.15 of the diameter)",
      false);
  add("commissure_angle", 60.0, "deg", "the commissures' angle from the anterior leaflet's middle", true);
  add("leaflet_stiffness", 6.75e5, "dyn/cm",
      "E·t of the leaflets' membrane (polyurethane, 0.125 mm, 5.4 MPa), "
      "both fiber families",
      true);
  add("chord_stiffness", 1.2e6, "dyn", "E·A of a chord (0.4 mm², 30 MPa): its links are cables of E·A/ℓ",
      true);
  add("chord_slack", 1.0, "-",
      "the free part of each chord (free edge to CAP): its rest length over its length as built (1: taut "
      "in the closed valve; above 1: slack until the leaflet has moved that far)",
      true);
  add("papillary_distance", 2.25, "cm",
      "how far downstream of the annulus the two papillary points (CAPs) are", true);
  add("papillary_offset", 0.65, "cm",
      "the CAPs' distance from the axis, across (one on each commissure's side)", false);
  add("cap_stiffness", 1.0e6, "dyn/cm",
      "the target stiffness that holds each CAP (structure.target_motion moves "
      "them)",
      true);
  b.keys.push_back(
      number_key("anterior_chords", 6, "-", std::string(m) + "chordae on the anterior leaflet", 0.0));
  b.keys.back().type = BuilderKey::Type::Integer;
  b.keys.push_back(
      number_key("posterior_chords", 8, "-", std::string(m) + "chordae on the posterior leaflet", 0.0));
  b.keys.back().type = BuilderKey::Type::Integer;
  b.build3 = build_mitral;
  return b;
}

}  // namespace valveflow::models
