// The force kinds of ib/Structure.h. Each nodal force is −∂E/∂X of the structure's energy (checked
// against central differences of E for every kind: springs of each law, beams, targets, moving
// targets); springs and straight beams exert no net force or torque; damping is −ηU; a law registered
// by index works through IBAMR's files; the stretch records are per family.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "amr/Error.h"
#include "ib/IbamrFiles.h"
#include "ib/Structure.h"
#include "tests/drivers/TempDir.h"

using namespace valveflow;
using namespace valveflow::ib;

namespace {

// A cubic law for the registry test: T = k (ℓ − L₀)³, E = k (ℓ − L₀)⁴ / 4, with a scale p[0].
double cubic_tension(double len, double k, double rest, const double* p) {
  return p[0] * k * std::pow(len - rest, 3);
}
double cubic_energy(double len, double k, double rest, const double* p) {
  return 0.25 * p[0] * k * std::pow(len - rest, 4);
}
constexpr int kCubic = 17;
void register_cubic() {
  if (!has_spring_law(kCubic))
    register_spring_law(kCubic, SpringLaw{"cubic", 1, cubic_tension, cubic_energy, nullptr});
}

// Six nodes in a jittered chain with every kind of force between them.
template <int D>
Structure<D> every_kind() {
  register_cubic();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.05, 0.05);
  Structure<D> s;
  s.name = "chain";
  for (int q = 0; q < 6; ++q) {
    Vec<D> x{};
    x[0] = 0.2 + 0.1 * q + jitter(rng);
    for (int d = 1; d < D; ++d) x[d] = 0.5 + 0.1 * std::sin(q + d) + jitter(rng);
    s.X.push_back(x);
  }
  const int stiff = s.family("stiff");
  s.springs.push_back({0, 1, 2.0, 0.0});                         // zero rest length
  s.springs.push_back({1, 2, 3.0, 0.08});                        // linear
  s.springs.push_back({2, 3, 1.5, 0.09, 1, {4.0}, stiff});       // exponential, a = 4
  s.springs.push_back({3, 4, 5.0, 0.12, kCubic, {2.0}, stiff});  // registered
  s.springs.push_back({0, 5, 0.7, 0.3});
  s.springs.push_back({1, 4, 2.5, 0.05, 2, {}, stiff});  // cable, taut
  s.springs.push_back({2, 5, 1.0, 5.0, 2, {}, stiff});   // cable, slack
  Vec<D> C{};
  C[0] = 0.01;
  C[D - 1] = -0.02;
  s.beams.push_back({0, 1, 2, 0.4, Vec<D>{}});
  s.beams.push_back({3, 4, 5, 0.9, C});
  Vec<D> X0 = s.X[5];
  X0[0] += 0.03;
  s.targets.push_back({5, 6.0, 0.0, X0});
  s.check();
  return s;
}

template <int D>
void expect_forces_are_minus_the_energy_gradient(const Structure<D>& s, double t) {
  const auto F = s.forces(s.X, t);
  const double eps = 1e-6;
  for (int q = 0; q < s.size(); ++q)
    for (int c = 0; c < D; ++c) {
      auto Y = s.X;
      Y[q][c] += eps;
      const double ep = s.energy(Y, t);
      Y[q][c] -= 2 * eps;
      const double em = s.energy(Y, t);
      const double g = -(ep - em) / (2 * eps);
      EXPECT_NEAR(F[q][c], g, 1e-7 * (1 + std::abs(g))) << "node " << q << " component " << c;
    }
}

}  // namespace

TEST(Forces, EveryKindIsMinusTheGradientOfItsEnergy2D) {
  expect_forces_are_minus_the_energy_gradient(every_kind<2>(), 0.0);
}

TEST(Forces, EveryKindIsMinusTheGradientOfItsEnergy3D) {
  expect_forces_are_minus_the_energy_gradient(every_kind<3>(), 0.0);
}

TEST(Forces, AMovingTargetPullsTowardsWhereItIsAtTimeT) {
  Structure<2> s = every_kind<2>();
  s.target_motion = [](const Vec<2>& X0, double t) {
    return Vec<2>{X0[0] + 0.1 * std::sin(t), X0[1] - 0.05 * t};
  };
  expect_forces_are_minus_the_energy_gradient(s, 0.7);
  Structure<2> alone;
  alone.X = {{0.5, 0.5}};
  alone.targets.push_back({0, 3.0, 0.0, {0.5, 0.5}});
  alone.target_motion = s.target_motion;
  const auto F = alone.forces(alone.X, 0.7);
  EXPECT_NEAR(F[0][0], 3.0 * 0.1 * std::sin(0.7), 1e-15);
  EXPECT_NEAR(F[0][1], 3.0 * -0.05 * 0.7, 1e-15);
}

TEST(Forces, SpringsAndStraightBeamsExertNoNetForceOrTorque) {
  Structure<2> s = every_kind<2>();
  s.targets.clear();
  s.beams[1].C = {0, 0};
  const auto F = s.forces(s.X);
  double fx = 0, fy = 0, torque = 0, scale = 0;
  for (int q = 0; q < s.size(); ++q) {
    fx += F[q][0];
    fy += F[q][1];
    torque += s.X[q][0] * F[q][1] - s.X[q][1] * F[q][0];
    scale += std::abs(F[q][0]) + std::abs(F[q][1]);
  }
  ASSERT_GT(scale, 0.1);
  EXPECT_LT(std::abs(fx), 1e-15 * scale);
  EXPECT_LT(std::abs(fy), 1e-15 * scale);
  EXPECT_LT(std::abs(torque), 1e-15 * scale);
}

TEST(Forces, TheExponentialLawStartsLikeTheLinearOneAndStiffens) {
  const SpringLaw& e = spring_law(1);
  const double p[kMaxLawParams] = {5.0};
  // Slope k at the rest length: T(L₀(1 + δ)) ≈ k L₀ δ.
  EXPECT_NEAR(e.tension(1.0 + 1e-7, 2.0, 1.0, p), 2.0 * 1e-7, 1e-12);
  EXPECT_GT(e.tension(1.2, 2.0, 1.0, p), 1.5 * 2.0 * 0.2);  // stiffer than the linear law
  EXPECT_NEAR(e.tension(1.2, 2.0, 1.0, p), 2.0 * std::expm1(1.0) / 5.0, 1e-14);
  EXPECT_NEAR(e.energy(1.0, 2.0, 1.0, p), 0.0, 1e-15);
}

TEST(Forces, TheCableLawIsTheLinearOneInTensionAndSlackInCompression) {
  const SpringLaw& c = spring_law(2);
  const SpringLaw& l = spring_law(0);
  EXPECT_EQ(c.name, "cable");
  for (const double len : {1.0 + 1e-9, 1.1, 1.7}) {
    EXPECT_DOUBLE_EQ(c.tension(len, 3.0, 1.0, nullptr), l.tension(len, 3.0, 1.0, nullptr));
    EXPECT_DOUBLE_EQ(c.energy(len, 3.0, 1.0, nullptr), l.energy(len, 3.0, 1.0, nullptr));
  }
  for (const double len : {0.0, 0.5, 1.0}) {
    EXPECT_EQ(c.tension(len, 3.0, 1.0, nullptr), 0.0);
    EXPECT_EQ(c.energy(len, 3.0, 1.0, nullptr), 0.0);
  }
}

TEST(Forces, DampedTargetsResistTheNodesVelocity) {
  Structure<3> s;
  s.X = {{0.5, 0.5, 0.5}};
  s.targets.push_back({0, 2.0, 0.25, {0.5, 0.5, 0.5}});
  const std::vector<Vec<3>> U = {{1.0, -2.0, 4.0}};
  const auto F = s.forces(s.X, 0.0, &U);
  EXPECT_EQ(F[0][0], -0.25);
  EXPECT_EQ(F[0][1], 0.5);
  EXPECT_EQ(F[0][2], -1.0);
}

TEST(Forces, StretchIsRecordedPerFamily) {
  Structure<2> s = every_kind<2>();
  s.set_reference_lengths();
  auto Y = s.X;
  for (auto& y : Y) y[0] *= 1.5, y[1] *= 1.5;  // every length × 1.5
  const auto r = s.stretch_range(s.X), r15 = s.stretch_range(Y);
  ASSERT_EQ(r.size(), 2u);
  // fibers: zero-rest springs (ref = first length: stretch 1) and linear ones (ref = rest).
  EXPECT_DOUBLE_EQ(r[0].first, std::min({1.0, Structure<2>::length(s.X, s.springs[1]) / 0.08,
                                         Structure<2>::length(s.X, s.springs[4]) / 0.3}));
  EXPECT_DOUBLE_EQ(r15[1].second, 1.5 * r[1].second);
  EXPECT_DOUBLE_EQ(r15[1].first, 1.5 * r[1].first);
}

TEST(Forces, CheckNamesTheBadPart) {
  Structure<2> s = every_kind<2>();
  s.springs[2].p[0] = -1;
  EXPECT_THROW(
      {
        try {
          s.check();
        } catch (const InputError& e) {
          EXPECT_NE(
              std::string(e.what()).find("spring 2 (law exponential): the exponential law's parameter a"),
              std::string::npos)
              << e.what();
          throw;
        }
      },
      InputError);
  s = every_kind<2>();
  s.beams[0].next = 9;
  EXPECT_THROW(s.check(), InputError);
  s = every_kind<2>();
  s.springs[0].family = 4;
  EXPECT_THROW(s.check(), InputError);
  s = every_kind<2>();
  s.anchors.push_back(5);  // node 5 is target 0
  try {
    s.check();
    ADD_FAILURE() << "a node both target and anchor passed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("structure 'chain': node 5 is both target 0 and an anchor"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(register_spring_law(1, SpringLaw{"again", 0, cubic_tension, cubic_energy, nullptr}),
               InputError);
}

TEST(Forces, IbamrFilesCarryLawsBeamsAndDamping) {
  register_cubic();
  valveflow::driver::testing::TempDir dir;
  const auto base = (dir.path() / "c").string();
  std::ofstream(base + ".vertex") << "4\n0.1 0.5\n0.2 0.52\n0.3 0.5\n0.4 0.47\n";
  std::ofstream(base + ".spring") << "3\n0 1 1.0 0.1\n1 2 2.0 0.1 1 3.0 ! exponential\n2 3 4.0 0.1 17 0.5\n";
  std::ofstream(base + ".beam") << "2\n0 1 2 0.3\n1 2 3 0.2 0.0 -0.01\n";
  std::ofstream(base + ".target") << "1\n3 5.0 0.1\n";
  const Structure<2> s = read_ibamr_structure<2>(base, "c");
  ASSERT_EQ(s.springs.size(), 3u);
  EXPECT_EQ(s.springs[1].law, 1);
  EXPECT_EQ(s.springs[1].p[0], 3.0);
  EXPECT_EQ(s.springs[2].law, kCubic);
  EXPECT_EQ(s.springs[2].p[0], 0.5);
  ASSERT_EQ(s.beams.size(), 2u);
  EXPECT_EQ(s.beams[1].mid, 2);
  EXPECT_EQ(s.beams[1].C[1], -0.01);
  EXPECT_EQ(s.targets[0].damping, 0.1);
  expect_forces_are_minus_the_energy_gradient(s, 0.0);
}

TEST(Forces, ACurvedWallIsAtRestInItsShapeAndResistsLeavingIt) {
  // The wall y = 0.3 + 0.1 sin 2πx on [0, 1]: equally spaced along the arc, no force and no energy
  // in its own shape however stiff; displaced, its force is −∂E/∂X and pulls it back.
  const auto f = [](double x) { return 0.3 + 0.1 * std::sin(2 * M_PI * x); };
  const auto P = graph_points(f, 0.0, 1.0, 41);
  ASSERT_EQ(P.size(), 41u);
  EXPECT_EQ(P.front()[0], 0.0);
  EXPECT_EQ(P.back()[0], 1.0);
  std::vector<double> seg;
  for (std::size_t q = 1; q < P.size(); ++q) {
    EXPECT_NEAR(P[q][1], f(P[q][0]), 1e-15);
    seg.push_back(std::hypot(P[q][0] - P[q - 1][0], P[q][1] - P[q - 1][1]));
  }
  const auto [lo, hi] = std::minmax_element(seg.begin(), seg.end());
  EXPECT_LT(*hi / *lo - 1, 2e-3);  // equal arc length, to the resolution of the 64n-segment polyline
  const Structure<2> s = curved_fiber<2>("wall", P, 50.0, 0.5, true, true);
  s.check();
  EXPECT_EQ(s.anchors.size(), 2u);
  EXPECT_EQ(s.beams.size(), 39u);
  double fmax = 0;
  for (const auto& F : s.forces(s.X)) fmax = std::max({fmax, std::abs(F[0]), std::abs(F[1])});
  EXPECT_LT(fmax, 1e-10);
  EXPECT_LT(s.energy(s.X), 1e-20);
  Structure<2> moved = s;
  moved.X[20][1] += 0.01;
  expect_forces_are_minus_the_energy_gradient(moved, 0.0);
  EXPECT_LT(moved.forces(moved.X)[20][1], 0);  // back down
}

TEST(Forces, AMotionOfANodeSetMovesItsTargetsAndTheNetForceSumsTheSpreadingNodes) {
  // Three targets at (0, 0), (1, 0), (0, 1) of stiffness 2, node 3 anchored; the set "moved" holds
  // nodes 1 and 3 (an anchor). Its motion shifts X₀ by (t, 0); the others' structure-wide motion by
  // (0, −t).
  Structure<2> s;
  s.name = "body";
  s.X = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  for (int q = 0; q < 3; ++q) s.targets.push_back({q, 2.0, 0.0, s.X[q]});
  s.anchors = {3};
  s.springs.push_back({2, 3, 5.0, 0.5});  // pulls node 2 towards the anchor: its force goes into the wall
  s.add_to_set("moved", {3, 1});
  s.target_motion = [](const Vec<2>& X0, double t) { return Vec<2>{X0[0], X0[1] - t}; };
  s.move_set("moved", [](const Vec<2>& X0, double t) { return Vec<2>{X0[0] + t, X0[1]}; });
  ASSERT_NO_THROW(s.check());
  const double t = 0.3;
  const auto F = s.forces(s.X, t);
  EXPECT_DOUBLE_EQ(F[1][0], 2 * t);  // moved by its set's motion
  EXPECT_DOUBLE_EQ(F[1][1], 0.0);
  EXPECT_DOUBLE_EQ(F[0][1], -2 * t);  // by the structure's
  // The net force leaves out the anchor (node 3); torque about (0.5, 0.5), 2D in torque[0].
  Vec<2> f{};
  Vec<3> tq{};
  s.net_force(s.X, F, nullptr, {0.5, 0.5}, f, tq);
  double fx = 0, fy = 0, torque = 0;
  for (int q = 0; q < 3; ++q) {
    fx += F[q][0];
    fy += F[q][1];
    torque += (s.X[q][0] - 0.5) * F[q][1] - (s.X[q][1] - 0.5) * F[q][0];
  }
  EXPECT_DOUBLE_EQ(f[0], fx);
  EXPECT_DOUBLE_EQ(f[1], fy);
  EXPECT_DOUBLE_EQ(tq[0], torque);
  EXPECT_NEAR(f[0], 2 * t + 5.0 * (1 - 0.5), 1e-14);  // node 1's pull and node 2's spring towards x = 1
  const std::vector<int> one = s.set("moved");
  s.net_force(s.X, F, &one, {0, 0}, f, tq);
  EXPECT_DOUBLE_EQ(f[0], 2 * t);  // node 1 alone: node 3 is an anchor
  EXPECT_DOUBLE_EQ(tq[0], 1.0 * 0 - 0 * 2 * t);
  // A set without targets cannot be moved; an unknown set names the ones there are.
  s.add_to_set("anchored", {3});
  EXPECT_THROW(s.move_set("anchored", s.target_motion), InputError);
  EXPECT_THROW(s.move_set("nothere", s.target_motion), InputError);
}

TEST(Forces, TheNetForceAndTorqueIn3DAreTheSumsOverTheSet) {
  Structure<3> s;
  s.X = {{1, 0, 0}, {0, 1, 0}};
  s.targets.push_back({0, 1.0, 0.0, {1, 0, 1}});  // pulls node 0 along +z
  s.targets.push_back({1, 1.0, 0.0, {0, 1, 0}});
  Vec<3> f{}, tq{};
  s.net_force(s.X, s.forces(s.X, 0.0), nullptr, {0, 0, 0}, f, tq);
  EXPECT_DOUBLE_EQ(f[2], 1.0);
  // r × F = (1, 0, 0) × (0, 0, 1) = (0, −1, 0).
  EXPECT_DOUBLE_EQ(tq[0], 0.0);
  EXPECT_DOUBLE_EQ(tq[1], -1.0);
  EXPECT_DOUBLE_EQ(tq[2], 0.0);
}
