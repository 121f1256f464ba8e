// The structure builders' registry (models/StructureBuilders.h) and the aortic valve's builders
// (models/AorticValve.h): the three-arc root's shape (a circle without sinuses, the commissures at
// r_c, the sinus apex at r_c + δ, widest at ζ H_s, continuous from sector to sector); the root's
// nodes on that surface and its layers, its end rings anchored on the faces, its springs at rest and
// no longer than the spacing; the leaflets attached on the root's surface, neighbouring free edges a
// gap apart, and the springs' stiffness the membrane's: Σ k ℓ² over a family is S × the area, the
// radial family 20 % of the commissural; bad parameters refused naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <string>

#include "amr/Error.h"
#include "models/AorticValve.h"
#include "models/StructureBuilders.h"

namespace {

using valveflow::InputError;
using namespace valveflow::models;
using valveflow::ib::Structure;
using valveflow::ib::Vec;

// A [[structure]] table from a map, the defaults being the builders' own.
class MapInput : public StructureInput {
 public:
  MapInput(const std::string& kind, std::map<std::string, double> nums, double h = 0.1) : h_(h) {
    StructureBuilderInfo b;
    if (!find_structure_builder(kind, b)) throw std::runtime_error("no builder " + kind);
    for (const auto& k : b.keys) {
      if (k.type == BuilderKey::Type::Text)
        texts_[k.leaf] = k.text;
      else
        lists_[k.leaf] = k.value;
    }
    lists_["center"] = {0.0, 0.0, 4.0};
    lists_["width"] = {0.1};
    lists_["layers"] = {3};
    lists_["stretch_stiffness"] = {1e5};
    for (const auto& [k, v] : nums) lists_[k] = {v};
  }
  void set_text(const std::string& leaf, const std::string& v) { texts_[leaf] = v; }
  const std::string& name() const override { return name_; }
  double number(const char* leaf) const override { return lists_.at(leaf).at(0); }
  std::int64_t integer(const char* leaf) const override { return static_cast<std::int64_t>(number(leaf)); }
  const std::vector<double>& numbers(const char* leaf) const override { return lists_.at(leaf); }
  const std::string& text(const char* leaf) const override { return texts_.at(leaf); }
  std::function<double(double)> curve(const char*) const override { return {}; }
  std::filesystem::path file(const char* leaf) const override { return texts_.at(leaf); }
  std::string where(const char*) const override { return "test.toml:1"; }
  std::string key(const char* leaf) const override { return std::string("structure.") + leaf; }
  double finest_spacing() const override { return h_; }
  std::vector<double> lo() const override { return {-5, -5, 0}; }
  std::vector<double> hi() const override { return {5, 5, 15}; }

 private:
  std::string name_ = "valve";
  double h_;
  std::map<std::string, std::vector<double>> lists_;
  std::map<std::string, std::string> texts_;
};

double dist(const Vec<3>& a, const Vec<3>& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

}  // namespace

TEST(AorticRootShape, ThreeArcsThroughTheCommissuresAndTheSinusApex) {
  AorticRootShape g;
  // Without sinuses: the circle of the commissural radius.
  AorticRootShape flat = g;
  flat.depth = 0;
  for (double th = 0; th < 6.3; th += 0.1)
    EXPECT_NEAR(flat.radius(th, 0.9), flat.commissure_radius(0.9), 1e-14);
  for (double z : {0.2, 0.712, 1.3}) {
    const double rc = g.commissure_radius(z), d = g.sinus_depth(z);
    ASSERT_GT(d, 0);
    for (int c = 0; c < 3; ++c) {
      const double th = g.rotation + c * 2 * M_PI / 3;
      EXPECT_NEAR(g.radius(th, z), rc, 1e-12) << "commissure " << c << " z " << z;
      EXPECT_NEAR(g.radius(th + M_PI / 3, z), rc + d, 1e-12) << "apex " << c;
      // Continuous across the commissure, and outward everywhere between.
      EXPECT_NEAR(g.radius(th - 1e-9, z), g.radius(th + 1e-9, z), 1e-8);
      for (double t = 0.05; t < 2 * M_PI / 3; t += 0.05) EXPECT_GE(g.radius(th + t, z), rc - 1e-12);
    }
  }
  // Widest at ζ H_s, nothing outside the sinus height.
  EXPECT_NEAR(g.sinus_depth(g.widest * g.Hs), g.depth, 1e-12);
  EXPECT_LT(g.sinus_depth(0.3 * g.Hs), g.depth);
  EXPECT_LT(g.sinus_depth(0.5 * g.Hs), g.depth);
  EXPECT_EQ(g.sinus_depth(-0.1), 0);
  EXPECT_EQ(g.sinus_depth(g.Hs + 0.1), 0);
  g.r_stj = 1.5;
  EXPECT_EQ(g.commissure_radius(-1), g.rb);
  EXPECT_EQ(g.commissure_radius(g.Hs), 1.5);
  EXPECT_NEAR(g.commissure_radius(0.5 * g.Hs), 0.5 * (g.rb + 1.5), 1e-12);
}

TEST(AorticRoot, NodesOnTheSurfaceTheEndsAnchoredTheSpringsAtRest) {
  const double h = 0.1, ds = 0.5 * h;
  const MapInput in("aortic_root", {}, h);
  const Structure<3> s = build_structure<3>("aortic_root", in);
  ASSERT_NO_THROW(s.check());
  AorticRootShape g;
  // Two layers 0.1 apart outward of the surface (a finest cell: as close as they may be; three were
  // asked), and on a spacing of 0.25 the wall of width 0.1 is one layer.
  const Structure<3> coarse = build_structure<3>("aortic_root", MapInput("aortic_root", {}, 0.25));
  for (const auto& X : coarse.X)
    ASSERT_NEAR(std::hypot(X[0], X[1]), g.radius(std::atan2(X[1], X[0]), X[2] - 4), 1e-9);
  int on[2] = {0, 0};
  for (const auto& X : s.X) {
    const double z = X[2] - 4, th = std::atan2(X[1], X[0]), r = std::hypot(X[0], X[1]);
    for (int l = 0; l < 2; ++l)
      if (std::abs(r - g.radius(th, z) - 0.1 * l) < 1e-9) ++on[l];
  }
  for (int l = 0; l < 2; ++l) EXPECT_EQ(on[l], s.size() / 2) << "layer " << l;
  // The end rings on the faces z = 0 and 15 are the anchors, and they alone.
  std::set<int> anchors(s.anchors.begin(), s.anchors.end());
  for (int q = 0; q < s.size(); ++q) {
    const bool face = s.X[q][2] == 0.0 || s.X[q][2] == 15.0;
    EXPECT_EQ(face, anchors.count(q) == 1) << q;
  }
  EXPECT_DOUBLE_EQ(s.energy(s.X), 0.0);
  double longest = 0;  // along the rings and the axis (the springs across are the layers' 0.1 apart)
  for (const auto& sp : s.springs) {
    if (std::abs(sp.rest - 0.1) > 1e-9) longest = std::max(longest, sp.rest);
    EXPECT_GT(sp.rest, 0.0);
    EXPECT_NEAR(sp.k * sp.rest, 1e5, 1e-6);
  }
  EXPECT_LE(longest, 1.02 * ds);
  EXPECT_GT(longest, 0.9 * ds);
  EXPECT_EQ(s.families, std::vector<std::string>{"root"});
}

TEST(AorticLeaflets, AttachedOnTheRootGapApartWithTheMembranesStiffness) {
  const double h = 0.1, gap = 0.08;
  const MapInput in("aortic_leaflets", {{"gap", gap}}, h);
  const Structure<3> s = build_structure<3>("aortic_leaflets", in);
  ASSERT_NO_THROW(s.check());
  ASSERT_EQ(s.size() % 3, 0);
  const int per = s.size() / 3;
  AorticRootShape g;
  // The anchors (attachment row, commissures) lie on the root's inner surface.
  for (int a : s.anchors) {
    const auto& X = s.X[a];
    EXPECT_NEAR(std::hypot(X[0], X[1]), g.radius(std::atan2(X[1], X[0]), X[2] - 4), 1e-9) << a;
  }
  // Neighbouring leaflets come no nearer than the gap, and are that near along the free edge.
  for (int L = 0; L < 3; ++L) {
    const int M = (L + 1) % 3;
    double nearest = 1e9;
    int at = 0;
    for (int p = L * per; p < (L + 1) * per; ++p)
      for (int q = M * per; q < (M + 1) * per; ++q) {
        const double d = dist(s.X[p], s.X[q]);
        if (d < nearest - 1e-12) nearest = d, at = 0;
        if (d < nearest + 1e-9) ++at;
      }
    EXPECT_NEAR(nearest, gap, 1e-9) << "leaflets " << L << ", " << M;
    EXPECT_GT(at, 5);  // along the free edge, not at one point
  }
  // Every node inside the root, no node below the basal ring, the free edges' middle at H_s − c.
  double lowest = 1e9, highest = -1e9;
  for (const auto& X : s.X) {
    EXPECT_LE(std::hypot(X[0], X[1]), g.radius(std::atan2(X[1], X[0]), X[2] - 4) + 1e-9);
    lowest = std::min(lowest, X[2] - 4);
    highest = std::max(highest, X[2] - 4);
  }
  EXPECT_NEAR(lowest, 0.0, 1e-12);
  EXPECT_NEAR(highest, g.Hs, 1e-12);
  // Σ k ℓ² over a family is S times the membrane's area (the energy of a uniform strain ε is
  // ½ ε² Σ k ℓ²): the area from the quads of the columns and rows, measured against the springs.
  double sum[2] = {0, 0};
  for (const auto& sp : s.springs) sum[sp.family] += sp.k * sp.rest * sp.rest;
  // The area of the quads between neighbouring columns and the triangles at the commissures, in
  // the builder's layout (models/AorticValve.cpp): per leaflet the two commissures, then columns
  // j = 1 … J−1 of K+1 nodes from the attachment up, with (J−1)K radial springs.
  int radial = 0;
  for (const auto& sp : s.springs) radial += sp.family == 1;
  radial /= 3;
  const int J = per - 2 - radial + 1, K = radial / (J - 1);
  ASSERT_EQ(per, 2 + (J - 1) * (K + 1));
  const auto triangle = [&](int a, int b, int c) {
    const auto &A = s.X[a], &B = s.X[b], &C = s.X[c];
    const Vec<3> u{B[0] - A[0], B[1] - A[1], B[2] - A[2]}, v{C[0] - A[0], C[1] - A[1], C[2] - A[2]};
    return 0.5 * std::hypot(u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]);
  };
  double area = 0;
  for (int L = 0; L < 3; ++L) {
    const auto node = [&](int j, int k) {
      return L * per + (j == 0 ? 0 : j == J ? 1 : 2 + (j - 1) * (K + 1) + k);
    };
    for (int j = 0; j < J; ++j)
      for (int k = 0; k < K; ++k) {
        const int a = node(j, k), b = node(j + 1, k), c = node(j + 1, k + 1), d = node(j, k + 1);
        if (j > 0) area += triangle(a, b, d);
        if (j + 1 < J) area += triangle(b, c, d);
        if (j == 0 || j + 1 == J) area += 0;  // the commissure's side: the one triangle above
      }
  }
  ASSERT_GT(area, 3 * 2.0);  // three leaflets of a few cm² each
  // Measured: 0.986 and 1.000. The commissural fibers carry all but the lower half of the strip between
  // the anchored attachment row and the first row (1/(2K) of the area, K ≈ 18 rows here).
  EXPECT_NEAR(sum[0] / (1.4e6 * area), 1.0, 0.03);
  EXPECT_NEAR(sum[1] / (0.2 * 1.4e6 * area), 1.0, 0.005);
  EXPECT_EQ(s.families, (std::vector<std::string>{"circumferential", "radial"}));
}

TEST(StructureBuilders, BadParametersAreRefusedNamingTheKey) {
  const auto refused = [](const std::string& kind, std::map<std::string, double> nums,
                          const std::string& what) {
    try {
      build_structure<3>(kind, MapInput(kind, nums));
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused("aortic_leaflets", {{"coaptation_height", 2.0}},
          "key 'structure.coaptation_height' = 2 must be below");
  refused("aortic_leaflets", {{"gap", 0.7}}, "key 'structure.gap' = 0.7 must be below half");
  refused("aortic_root", {{"radius", 4.95}}, "key 'structure.center': the root's wall reaches");
  refused("aortic_root", {{"sinus_widest", 1.0}}, "key 'structure.sinus_widest' must be below 1");
  refused("aortic_root", {{"sinus_height", 12.0}}, "must lie between the domain's faces");
  try {
    build_structure<2>("aortic_root", MapInput("aortic_root", {}));
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a structure of kind 'aortic_root' is 3D; this scene is 2D"),
              std::string::npos)
        << e.what();
  }
}

TEST(StructureBuilders, EveryBuilderBuildsInItsDimensionsAndOneOfOnesOwnCanBeAdded) {
  for (const auto& b : structure_builders()) {
    for (int d : b.dims)
      EXPECT_TRUE(d == 2 ? static_cast<bool>(b.build2) : static_cast<bool>(b.build3)) << b.name;
    EXPECT_FALSE(b.doc.empty()) << b.name;
  }
  StructureBuilderInfo mine;
  mine.name = "two_nodes";
  mine.doc = "two nodes and a spring";
  mine.dims = {3};
  mine.keys = {number_key("length", 1.0, "cm", "two_nodes: the spring's length", 0.0, true)};
  mine.build3 = [](const StructureInput& in) {
    Structure<3> s;
    s.name = in.name();
    s.X = {{0, 0, 0}, {in.number("length"), 0, 0}};
    s.springs.push_back({0, 1, 1.0, in.number("length")});
    return s;
  };
  register_structure_builder(mine);
  StructureBuilderInfo found;
  ASSERT_TRUE(find_structure_builder("two_nodes", found));
  EXPECT_TRUE(found.reads_key("length"));
  EXPECT_FALSE(found.reads_key("nodes"));
  const Structure<3> s = build_structure<3>("two_nodes", MapInput("two_nodes", {{"length", 2.5}}));
  EXPECT_EQ(s.X[1][0], 2.5);
}

TEST(MitralLeaflets, TwoLeafletsOnTheAnnulusAndFourteenChordaeToTwoPapillaryPoints) {
  // The defaults of the builder (models/MitralValve.h) in the frame of MapInput: axis z, annulus at
  // z = 4, radius 1.25 (the scene gives 1.3), rotation 0 (the anterior leaflet's middle along +x).
  const double h = 0.1, gap = 0.1, R = 1.25;
  const MapInput in("mitral_leaflets", {{"gap", gap}}, h);
  const Structure<3> s = build_structure<3>("mitral_leaflets", in);
  ASSERT_NO_THROW(s.check());
  EXPECT_EQ(s.families, (std::vector<std::string>{"circumferential", "radial", "chordae"}));
  // The CAPs are nodes 0 and 1, the only targets, at ±0.65 across and 2.25 downstream.
  ASSERT_EQ(s.targets.size(), 2u);
  EXPECT_NEAR(s.X[0][1], -0.65, 1e-12);  // s = +0.65 along l = (sin φ, −cos φ) = (0, −1)
  EXPECT_NEAR(s.X[1][1], 0.65, 1e-12);
  EXPECT_NEAR(s.X[0][2], 4 + 2.25, 1e-12);
  // Fourteen chords: seven free cables end at each CAP, every chord link a cable of E·A/ℓ; the
  // membrane's fibers are cables too (a fabric).
  int at_cap[2] = {0, 0};
  for (const auto& sp : s.springs) {
    EXPECT_EQ(sp.law, 2);
    if (sp.family == 2) {
      EXPECT_NEAR(sp.k * sp.rest, 1.2e6, 1e-6);
      if (sp.b < 2) ++at_cap[sp.b];
    }
  }
  EXPECT_EQ(at_cap[0], 7);
  EXPECT_EQ(at_cap[1], 7);
  // The free edges' rest lengths are at least their attachment arcs (1/3 and 2/3 of the annulus):
  // an open leaflet lies along the wall unstretched. The free-edge rows: the commissural links whose
  // both nodes lie 1 cm downstream.
  double free_rest = 0, free_built = 0;
  for (const auto& sp : s.springs)
    if (sp.family == 0 && std::abs(s.X[sp.a][2] - 5) < 1e-12 && std::abs(s.X[sp.b][2] - 5) < 1e-12) {
      free_rest += sp.rest;
      free_built += dist(s.X[sp.a], s.X[sp.b]);
    }
  // (Both closed free edges are the same coaptation curve, half of free_built each.)
  EXPECT_NEAR(free_rest,
              std::max(2 * M_PI * R / 3, 0.5 * free_built) + std::max(4 * M_PI * R / 3, 0.5 * free_built),
              0.02 * free_rest);
  EXPECT_GT(free_rest, 1.3 * free_built);
  // Every node inside the pipe; the anchors on its wall, from the annulus to 1 cm downstream (the
  // commissural posts), the annulus ring at z = 4 among them.
  int on_annulus = 0;
  for (const auto& X : s.X) EXPECT_LE(std::hypot(X[0], X[1]), R + 1e-9);
  for (int a : s.anchors) {
    EXPECT_NEAR(std::hypot(s.X[a][0], s.X[a][1]), R, 1e-9) << a;
    EXPECT_GE(s.X[a][2], 4 - 1e-12);
    EXPECT_LE(s.X[a][2], 5 + 1e-12);
    on_annulus += std::abs(s.X[a][2] - 4) < 1e-12;
  }
  EXPECT_GT(on_annulus, static_cast<int>(2 * M_PI * R / (0.5 * h)) - 4);
  // The closed leaflets' free edges cross the axis's plane x = 0 a gap apart, 0.39 towards the
  // posterior wall (−x), 1 cm downstream.
  std::vector<double> at_middle;
  for (const auto& X : s.X)
    if (std::abs(X[1]) < 1e-9 && std::abs(X[2] - 5) < 1e-12) at_middle.push_back(X[0]);
  ASSERT_EQ(at_middle.size(), 2u);
  std::sort(at_middle.begin(), at_middle.end());
  EXPECT_NEAR(at_middle[1] - at_middle[0], gap, 1e-9);
  EXPECT_NEAR(0.5 * (at_middle[0] + at_middle[1]), -0.39, 1e-9);
}

TEST(MitralLeaflets, BadGeometryIsRefusedNamingTheKey) {
  const auto refused = [](std::map<std::string, double> nums, const std::string& what) {
    try {
      build_structure<3>("mitral_leaflets", MapInput("mitral_leaflets", nums));
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused({{"papillary_distance", 0.8}}, "key 'structure.papillary_distance' = 0.8 must lie downstream");
  refused({{"coaptation_offset", 1.2}}, "key 'structure.coaptation_offset' = 1.2 puts the coaptation");
  refused({{"papillary_offset", 1.3}}, "key 'structure.papillary_offset' = 1.3 puts the papillary points");
  refused({{"commissure_angle", 95}}, "key 'structure.commissure_angle' must lie in");
  refused({{"papillary_distance", 10.95}}, "must lie two finest cells inside the domain's faces");
}

TEST(StructureBuilders, TheValveBuildersNameTheirNodeSets) {
  const double h = 0.1;
  const auto as_set = [](const std::vector<int>& v) { return std::set<int>(v.begin(), v.end()); };
  // The root: its anchored end rings, the one at z = 0 and the one at z = 15.
  const Structure<3> root = build_structure<3>("aortic_root", MapInput("aortic_root", {}, h));
  std::set<int> ends = as_set(root.set("ring_lo"));
  for (int q : root.set("ring_lo")) EXPECT_EQ(root.X[q][2], 0.0);
  for (int q : root.set("ring_hi")) {
    EXPECT_EQ(root.X[q][2], 15.0);
    ends.insert(q);
  }
  EXPECT_EQ(ends, as_set(root.anchors));
  // The leaflets: each of the three, their free edges, and their attachment (the anchors).
  const Structure<3> s = build_structure<3>("aortic_leaflets", MapInput("aortic_leaflets", {}, h));
  std::set<int> all;
  for (const char* L : {"leaflet_1", "leaflet_2", "leaflet_3"}) {
    EXPECT_EQ(static_cast<int>(s.set(L).size()), s.size() / 3) << L;
    for (int q : s.set(L)) EXPECT_TRUE(all.insert(q).second) << "node " << q << " in two leaflets";
  }
  EXPECT_EQ(static_cast<int>(all.size()), s.size());
  EXPECT_EQ(as_set(s.set("attachment")), as_set(s.anchors));
  // The free edges run to the commissures (the leaflets' single end nodes, anchored) and lie above
  // the attachment's lowest point; none of their inner nodes is anchored.
  int inner = 0;
  for (int q : s.set("free_edge"))
    if (!as_set(s.anchors).count(q)) ++inner;
  EXPECT_EQ(inner, static_cast<int>(s.set("free_edge").size()) - 6);
  // The mitral valve: the two papillary points (its targets), 14 chord tips on the free edges, the
  // chords' free nodes, and the two leaflets.
  const Structure<3> m = build_structure<3>("mitral_leaflets", MapInput("mitral_leaflets", {{"gap", h}}, h));
  EXPECT_EQ(m.set("papillary"), (std::vector<int>{0, 1}));
  EXPECT_EQ(m.set("chordae_tips").size(), 14u);
  for (int q : m.set("chordae_tips")) EXPECT_TRUE(as_set(m.set("free_edge")).count(q)) << q;
  EXPECT_EQ(m.set("anterior").size() + m.set("posterior").size() + m.set("chordae").size() + 2,
            static_cast<std::size_t>(m.size()));
  EXPECT_NO_THROW(m.check());
}

TEST(AorticLeaflets, LoadedFibersAreTheEquilibriumUnderTheDesignPressureStretchedByTheDesignStrain) {
  // fibers = loaded on the finest spacing of the default scene (0.156): the net moved to its
  // equilibrium under 80 mmHg (models/LeafletEquilibrium.h), each link at rest 1/(1 + ε) of its
  // loaded length. The attachment and the free edge stay where the loft put them.
  const double h = 0.15625;
  MapInput lofted_in("aortic_leaflets", {}, h), loaded_in("aortic_leaflets", {}, h);
  loaded_in.set_text("fibers", "loaded");
  const Structure<3> lofted = build_structure<3>("aortic_leaflets", lofted_in);
  const Structure<3> s = build_structure<3>("aortic_leaflets", loaded_in);
  ASSERT_NO_THROW(s.check());
  ASSERT_EQ(s.size(), lofted.size());
  for (const auto& sp : s.springs) {
    const double stretch = dist(s.X[sp.a], s.X[sp.b]) / sp.rest;
    EXPECT_NEAR(stretch, sp.family == 0 ? 1.10 : 1.5, 1e-12);
    EXPECT_GT(sp.k, 0.0);
  }
  std::set<int> held(s.set("attachment").begin(), s.set("attachment").end());
  held.insert(s.set("free_edge").begin(), s.set("free_edge").end());
  double moved = 0;
  for (int q = 0; q < s.size(); ++q) {
    if (held.count(q)) {
      EXPECT_EQ(s.X[q], lofted.X[q]) << q;
      continue;
    }
    moved = std::max(moved, dist(s.X[q], lofted.X[q]));
  }
  // The fibers' tension straightens the rows towards the commissures' chord against the load: the
  // net moves up to 0.33 cm from the loft (docs/valves.md).
  EXPECT_GT(moved, 0.1);
  EXPECT_LT(moved, 0.5);
  // Fibers too weak for the load have no equilibrium: the error names the key to raise.
  MapInput weak("aortic_leaflets", {{"design_tension", 0.3}}, h);
  weak.set_text("fibers", "loaded");
  try {
    build_structure<3>("aortic_leaflets", weak);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("raise structure.design_tension"), std::string::npos) << e.what();
  }
}
