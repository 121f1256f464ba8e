#include "models/AorticValve.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>

#include "amr/Error.h"
#include "models/BuilderGeometry.h"
#include "models/LeafletEquilibrium.h"

namespace valveflow::models {

using namespace geometry;

double AorticRootShape::commissure_radius(double z) const {
  if (z <= 0) return rb;
  if (z >= Hs) return r_stj;
  return rb + (r_stj - rb) * 0.5 * (1 - std::cos(M_PI * z / Hs));
}

double AorticRootShape::sinus_depth(double z) const {
  if (z <= 0 || z >= Hs || depth <= 0) return 0;
  const double gamma = std::log(0.5) / std::log(widest);
  return depth * std::sin(M_PI * std::pow(z / Hs, gamma));
}

double AorticRootShape::radius(double theta, double z) const {
  const double rc = commissure_radius(z), delta = sinus_depth(z);
  if (delta <= 0) return rc;
  // The angle from the bisector of the sector that holds θ.
  const double sector = 2 * M_PI / 3;
  double rel = std::fmod(theta - rotation, 2 * M_PI);
  if (rel < 0) rel += 2 * M_PI;
  const double psi = rel - (std::floor(rel / sector) + 0.5) * sector;
  const double Ra = rc + delta, a = 0.5 * std::sqrt(3.0) * rc, s = Ra - 0.5 * rc;
  const double rho = (a * a + s * s) / (2 * s), e = Ra - rho;
  return e * std::cos(psi) + std::sqrt(rho * rho - e * e * std::sin(psi) * std::sin(psi));
}

namespace {

// The keys of the root's shape, the same for the root and its leaflets.
std::vector<BuilderKey> shape_keys() {
  const char* both = "aortic_root, aortic_leaflets: ";
  std::vector<BuilderKey> k = placement_keys();
  for (auto& extra : std::vector<BuilderKey>{
           number_key("sinus_height", 1.78, "cm",
                      std::string(both) +
                          "H_s, from the basal ring (z = 0) to the sinotubular junction and the commissures",
                      0.0, true),
           number_key("stj_radius", 1.25, "cm", std::string(both) + "radius of the sinotubular junction", 0.0,
                      true),
           number_key(
               "sinus_depth", 0.55, "cm",
               std::string(both) + "δ_max, how far the sinuses bulge out beyond the commissural radius", 0.0),
           number_key("sinus_widest", 0.4, "-",
                      std::string(both) + "ζ in (0, 1): the sinuses are widest at z = ζ H_s", 0.0, true),
       })
    k.push_back(std::move(extra));
  return k;
}

AorticRootShape shape(const StructureInput& in) {
  AorticRootShape g;
  g.rb = in.number("radius");
  g.Hs = in.number("sinus_height");
  g.r_stj = in.number("stj_radius");
  g.depth = in.number("sinus_depth");
  g.widest = in.number("sinus_widest");
  g.rotation = in.number("rotation") * M_PI / 180;
  if (!(g.widest < 1))
    throw InputError(
        fmt::format("{}: key '{}' must be below 1 (the sinus is widest at ζ H_s, below the junction)",
                    in.where("sinus_widest"), in.key("sinus_widest")));
  return g;
}

// The largest radius of the root's wall over its height (the sinuses' apex), for the domain check.
double widest_radius(const AorticRootShape& g) {
  double r = std::max(g.rb, g.r_stj);
  for (int i = 0; i <= 200; ++i) {
    const double z = g.Hs * i / 200;
    r = std::max(r, g.commissure_radius(z) + g.sinus_depth(z));
  }
  return r;
}

// The domain's faces along the axis, as heights from the centre (a vessel runs face to face).
std::pair<double, double> face_to_face(const StructureInput& in, const Frame& f) {
  return {in.lo()[static_cast<std::size_t>(f.a)] - f.c[f.a],
          in.hi()[static_cast<std::size_t>(f.a)] - f.c[f.a]};
}

// The root: `layers` surfaces r(θ, z) + l·width/(layers − 1), from the domain's face to the face along
// the axis, rings of N nodes, springs along the rings, the axis and across the layers at rest in
// their shape (stiffness K_s/ℓ, K_s = structure.stretch_stiffness), the end rings anchored to the
// faces. structure.target_stiffness holds the other nodes (the semi-rigid wall of §4.2).
Structure<3> build_root(const StructureInput& in) {
  const AorticRootShape g = shape(in);
  const Frame f = frame(in);
  const double width = in.number("width");
  check_fits(in, f, widest_radius(g) + width, "the root's wall");
  const auto [z0, z1] = face_to_face(in, f);
  if (!(z0 < 0 && z1 > g.Hs))
    throw InputError(
        fmt::format("{}: key '{}': the root's sinuses (from its basal ring at the centre to "
                    "H_s = {} above it) must lie between the domain's faces along {}",
                    in.where("center"), in.key("center"), g.Hs, "xyz"[f.a]));
  return tube(
      in, f, [&](double theta, double z) { return g.radius(theta, z); }, g.rotation + M_PI / 3, z0, z1,
      widest_radius(g) + width, "root");
}

// The pipe: the root without sinuses, of one radius.
Structure<3> build_pipe(const StructureInput& in) {
  const Frame f = frame(in);
  const double R = in.number("radius"), width = in.number("width");
  check_fits(in, f, R + width, "the pipe's wall");
  const auto [z0, z1] = face_to_face(in, f);
  return tube(
      in, f, [R](double, double) { return R; }, in.number("rotation") * M_PI / 180, z0, z1, R + width,
      "pipe");
}

// The three leaflets, each lofted between its attachment curve on the root and a Y-shaped free edge
// (docs/valves.md): leaflet L spans the commissures at θ_L = θ₀ + 120° L and θ_L + 120°; with x in
// [0, 1] across it, its attachment is at angle θ_L + α + (120° − 2α) x, height z_a = H_s |2x − 1|^p,
// on the wall, and its free edge runs straight from the commissure (z = H_s) to the point of
// coaptation on the bisector (z = H_s − c) and on to the other commissure, each half in the plane of
// symmetry with the neighbouring leaflet moved gap/2 into the leaflet's own sector (α the angle of
// that offset at the junction), so that neighbouring free edges start gap apart rather than glued.
// Across the leaflet (x) run the commissural fibers, one per row of nodes, all meeting at the two
// commissure nodes; from the attachment to the free edge (v) the radial fibers. Every link is a
// linear spring at rest in this (closed, unloaded) shape with stiffness S Δ/ℓ: S the membrane
// stiffness of its family (S_c, and S_r = radial_fraction · S_c), Δ the width of the strip of
// membrane it carries, ℓ its length. The attachment row and the commissure nodes are anchors.
// The loaded fiber architecture (docs/valves.md, "The leaflets' loaded fibers"): the leaflet's net
// moved to its equilibrium under the diastolic design pressure (models/LeafletEquilibrium.h), its
// fibers carrying tensions T₀ per link (circumferential: p r Δ_r times design_tension, r the
// junction's radius and Δ_r the mean radial link; radial: radial_tension of the circumferential per
// width), and every link a linear spring that carries its loaded tension T at its loaded length ℓ
// with the design strain ε of its family: rest length ℓ/(1 + ε), stiffness T (1 + ε)/(ℓ ε). Loaded to
// the design pressure, the closed leaflet is in that shape, stretched 1 + ε.
void load(const StructureInput& in, Structure<3>& s, const Loft& g, std::size_t from, double r) {
  LeafletNet net;
  net.J = g.J;
  net.K = g.K;
  for (int j = 0; j <= g.J; ++j)
    for (int k = 0; k <= g.K; ++k) {
      net.X.push_back(s.X[static_cast<std::size_t>(g.node(j, k))]);
      net.held.push_back(j == 0 || j == g.J || k == 0 || k == g.K);
    }
  double rows = 0, cols = 0;  // the mean radial and circumferential link lengths
  for (int j = 1; j < g.J; ++j)
    for (int k = 0; k < g.K; ++k)
      rows += distance(s.X[g.node(j, k)], s.X[g.node(j, k + 1)]) / ((g.J - 1) * g.K);
  for (int j = 0; j < g.J; ++j)
    for (int k = 1; k <= g.K; ++k) cols += distance(s.X[g.node(j, k)], s.X[g.node(j + 1, k)]) / (g.J * g.K);
  EquilibriumOptions o;
  const double p = in.number("design_pressure");
  // The regulariser c of both families: a link's tension T₀ ℓ²/(ℓ² + (c ℓ₀)²) grows like a spring's
  // up to several times its first length, which keeps the net's nodes from sliding along the fibers
  // (with c = 0.5 the rows crowded 0.8 cm towards the free edge, whatever the tension). T₀ is set so
  // that a link of its first length carries design_tension · p r Δ.
  o.cc = o.cr = 3.64;
  o.Tc = in.number("design_tension") * p * r * rows * (1 + o.cc * o.cc);
  o.Tr = in.number("radial_tension") * o.Tc * cols / rows;
  // The load pushes the leaflet towards the ventricle (−axis): the sign that makes the pressure's
  // force at the middle node point that way.
  const int jm = g.J / 2, km = g.K / 2;
  Vec<3> a{}, b{};
  for (int d = 0; d < 3; ++d) {
    a[d] = s.X[g.node(jm + 1, km)][d] - s.X[g.node(jm - 1, km)][d];
    b[d] = s.X[g.node(jm, km + 1)][d] - s.X[g.node(jm, km - 1)][d];
  }
  const Vec<3> n{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  o.pressure = n[frame(in).a] > 0 ? -p : p;
  const EquilibriumResult e = solve_leaflet_equilibrium(net, o);
  if (!e.converged)
    throw InputError(fmt::format(
        "{}: the leaflets' loaded equilibrium was not found ({}): raise {} (the fibers' tension over p r Δ) "
        "or lower {}",
        in.where("design_pressure"), e.why, in.key("design_tension"), in.key("design_pressure")));
  for (int j = 0; j <= g.J; ++j)
    for (int k = 0; k <= g.K; ++k)
      s.X[static_cast<std::size_t>(g.node(j, k))] = e.net.X[static_cast<std::size_t>(net.at(j, k))];
  // The links' loaded tensions, by their node pair.
  std::map<std::pair<int, int>, double> tension;
  for (int j = 0; j < g.J; ++j)
    for (int k = 0; k <= g.K; ++k)
      tension[std::minmax(g.node(j, k), g.node(j + 1, k))] =
          e.circ_tension[static_cast<std::size_t>(j * (g.K + 1) + k)];
  for (int j = 0; j <= g.J; ++j)
    for (int k = 0; k < g.K; ++k)
      tension[std::minmax(g.node(j, k), g.node(j, k + 1))] =
          e.rad_tension[static_cast<std::size_t>(j * g.K + k)];
  const double eps[2] = {in.number("circumferential_strain"), in.number("radial_strain")};
  for (std::size_t q = from; q < s.springs.size(); ++q) {
    Spring& sp = s.springs[q];
    const double l = distance(s.X[static_cast<std::size_t>(sp.a)], s.X[static_cast<std::size_t>(sp.b)]);
    const double T = tension.at(std::minmax(sp.a, sp.b)), ep = eps[sp.family == 0 ? 0 : 1];
    sp.rest = l / (1 + ep);
    sp.k = T * (1 + ep) / (l * ep);
    sp.ref = sp.rest;
  }
}

Structure<3> build_leaflets(const StructureInput& in) {
  const AorticRootShape g = shape(in);
  const Frame f = frame(in);
  const double ds = spacing(in), c = in.number("coaptation_height"), p = in.number("attachment_power");
  const double gap = in.number("gap") > 0 ? in.number("gap") : in.finest_spacing();
  const double belly = in.number("belly");
  if (!(c < g.Hs))
    throw InputError(
        fmt::format("{}: key '{}' = {} must be below the sinus height {} (the free edge's middle "
                    "would lie below the basal ring)",
                    in.where("coaptation_height"), in.key("coaptation_height"), c, g.Hs));
  if (!(gap < 0.5 * g.r_stj))
    throw InputError(
        in.number("gap") > 0
            ? fmt::format("{}: key '{}' = {} must be below half the junction's radius {}", in.where("gap"),
                          in.key("gap"), gap, g.r_stj)
            : fmt::format("{}: the leaflets' gap, by default a finest cell ({}), must be below half "
                          "the junction's radius {}: refine the grid or set {}",
                          in.where("kind"), gap, g.r_stj, in.key("gap")));
  check_fits(in, f, widest_radius(g), "the leaflets' attachment");
  const double half = 0.5 * gap, alpha = std::asin(half / g.r_stj), sector = 2 * M_PI / 3;
  const double Sc = in.number("circumferential_stiffness"), Sr = in.number("radial_fraction") * Sc;
  Structure<3> s;
  s.name = in.name();
  s.families = {"circumferential", "radial"};
  for (int L = 0; L < 3; ++L) {
    const double t0 = g.rotation + L * sector, bis = t0 + 0.5 * sector;
    const auto attach = [&, t0](double x) {
      const double theta = t0 + alpha + (sector - 2 * alpha) * x;
      const double z = g.Hs * std::pow(std::abs(2 * x - 1), p);
      return f.polar(g.radius(theta, z), theta, z);
    };
    const Vec<3> C0 = attach(0), C1 = attach(1);
    const Vec<3> Mid = f.polar(half / std::sin(sector / 2), bis, g.Hs - c);
    const auto free_edge = [C0, C1, Mid](double x) {
      Vec<3> X{};
      const double u = x < 0.5 ? 2 * x : 2 * x - 1;
      for (int d = 0; d < 3; ++d)
        X[d] = x < 0.5 ? C0[d] + u * (Mid[d] - C0[d]) : Mid[d] + u * (C1[d] - Mid[d]);
      return X;
    };
    // Columns j = 0 … J (J even: the middle column through the point of coaptation), rows k = 0 … K.
    const auto [J, K] = loft_counts(attach, free_edge, ds, true);
    const std::size_t from = s.springs.size();
    const Loft net = loft(s, f, attach, free_edge, J, K, Sc, Sr, 0, 1, true, belly);
    net.add_sets(s, fmt::format("leaflet_{}", L + 1));
    if (in.text("fibers") == "loaded") load(in, s, net, from, g.r_stj);
  }
  return s;
}

}  // namespace

StructureBuilderInfo aortic_root_info() {
  StructureBuilderInfo b;
  b.name = "aortic_root";
  b.doc =
      "3D: the aortic root of §4.2, a three-sinus wall of `layers` surfaces across `width`, face to face "
      "along "
      "`axis`, its end rings anchored (models/AorticValve.h); hold it with target_stiffness";
  b.dims = {3};
  b.reads = {"center", "width", "layers", "stretch_stiffness"};
  b.keys = shape_keys();
  b.build3 = build_root;
  return b;
}

StructureBuilderInfo aortic_leaflets_info() {
  StructureBuilderInfo b;
  b.name = "aortic_leaflets";
  b.doc =
      "3D: the three leaflets of the aortic root of the same shape keys, closed, with commissural and radial "
      "fiber families (models/AorticValve.h)";
  b.dims = {3};
  b.reads = {"center"};
  b.keys = shape_keys();
  b.keys.push_back(
      number_key("coaptation_height", 0.43, "cm",
                 "aortic_leaflets: c, how far below the commissures the free edges meet on the axis", 0.0));
  b.keys.push_back(number_key(
      "attachment_power", 3.0, "-",
      "aortic_leaflets: p of the attachment curve z = H_s |2x − 1|^p across a leaflet", 0.0, true));
  b.keys.push_back(gap_key());
  // The keys whose values must be positive, each documented as the leaflets'.
  const auto positive = [&b](const char* leaf, double def, const char* unit, const std::string& doc) {
    b.keys.push_back(number_key(leaf, def, unit, "aortic_leaflets: " + doc, 0.0, true));
  };
  positive("circumferential_stiffness", 1.4e6, "dyn/cm",
           "S_c, the commissural fibers' membrane stiffness (force per width per strain)");
  positive("radial_fraction", 0.2, "-",
           "the radial fibers' stiffness over the commissural ones' (§4.2: 20 %)");
  b.keys.push_back(text_key("fibers", "lofted",
                            "aortic_leaflets: lofted (springs at rest in the lofted closed shape, "
                            "circumferential_stiffness and radial_fraction) or loaded (the shape and the "
                            "springs of the fibers' equilibrium under design_pressure, docs/valves.md)",
                            {"lofted", "loaded"}));
  positive("design_pressure", 1.0666e5, "dyn/cm^2",
           "fibers = loaded: the diastolic load of the equilibrium (80 mmHg)");
  positive("design_tension", 2.0, "-",
           "fibers = loaded: the circumferential links' tension T₀ over p r Δ (r the junction's radius, Δ "
           "the mean radial link)");
  positive("radial_tension", 0.2, "-",
           "fibers = loaded: the radial fibers' tension per width over the circumferential ones'");
  positive("circumferential_strain", 0.10, "-",
           "fibers = loaded: the commissural fibers' strain at the design load (the paper's largest "
           "commissural stretch 1.10)");
  positive("radial_strain", 0.5, "-", "fibers = loaded: the radial fibers' strain at the design load");
  b.keys.push_back(
      number_key("belly", 0.0, "cm",
                 "aortic_leaflets: how far each leaflet's middle sags towards the ventricle as built", 0.0));
  b.build3 = build_leaflets;
  return b;
}

StructureBuilderInfo pipe_info() {
  StructureBuilderInfo b;
  b.name = "pipe";
  b.doc =
      "3D: a straight pipe of `radius`, a wall of `layers` surfaces across `width`, face to face along "
      "`axis` "
      "through `center`, its end rings anchored (models/AorticValve.h); hold it with target_stiffness";
  b.dims = {3};
  b.reads = {"center", "width", "layers", "stretch_stiffness"};
  b.keys = placement_keys();
  b.build3 = build_pipe;
  return b;
}

}  // namespace valveflow::models
