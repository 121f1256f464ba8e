// The stable Δt estimate of ib/Stability.h and the instability stop of ib/IBMethod.h: the kernel's
// self-weight is the sum of squares (2.24) (3/8 for Peskin4, for every offset); the stiffness bound
// of a chain is what the Gershgorin rows give; a membrane at the estimate relaxes, and at 3× the
// measured limit the step halts naming the structure and the growth of its energy.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "amr/Hierarchy.h"
#include "fluid/INSHierarchyIntegrator.h"
#include "ib/IBMethod.h"
#include "ib/Stability.h"
#include "tests/fluid/hypre_env.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::ib;

TEST(IBStability, TheKernelSelfWeightIsItsSumOfSquares) {
  EXPECT_NEAR(kernel_self_weight<Peskin4>(), 3.0 / 8, 1e-12);             // (2.24) holds for every offset
  EXPECT_NEAR(kernel_self_weight<PiecewiseLinear>(), 2.0 / 3, 1e-3);      // ∫(1 − 2r + 2r²) = 2/3
  EXPECT_GT(kernel_self_weight<Roma3>(), kernel_self_weight<Peskin4>());  // narrower, more weight
  EXPECT_LT(kernel_self_weight<BaoKayePeskin6>(), kernel_self_weight<Peskin4>());
}

TEST(IBStability, TheStiffnessBoundIsTheLargestGershgorinRow) {
  Structure<2> s = fiber<2>("f", {0.1, 0.5}, {0.5, 0.5}, 5, 2.0, 0.0, false, false);  // Δs = 0.1
  // Springs of k = 20: an inner node has two, 2k each.
  EXPECT_NEAR(stiffness_bound(s, s.X), 4 * 20.0, 1e-12);
  s.beams.push_back({1, 2, 3, 3.0, {0, 0}});
  s.targets.push_back({2, 5.0, 0.0, s.X[2]});
  EXPECT_NEAR(stiffness_bound(s, s.X), 80 + 24 + 5, 1e-12);  // node 2: springs, beam middle, target
  // The estimate: sqrt(ρ h² / (c_K κ / C² + τ / C_T²)), κ = 104 of the springs and the beam, τ = c_K · 5
  // of the one target (Peskin4's Σφ² is 3/8 at every offset, (2.24)).
  const double est = stable_dt_estimate<2, Peskin4>(s, 0.05, 2.0);
  const double C = stability_constant<2>(), Ct = target_stability_constant<2>();
  EXPECT_NEAR(est, std::sqrt(2.0 * 0.0025 / (9.0 / 64 * (104 / (C * C) + 5 / (Ct * Ct)))), 1e-12);
}

TEST(IBStability, NextToAWallTheEstimateTakesTheModifiedKernelsWeightAndAnchorsDoNotCount) {
  // One target node of k = 5 on a walled unit square of 32 cells (h = 1/32): inside, the uniform
  // estimate; half a cell from the wall y = 0 the boundary-modified Peskin4's Σw² = 0.8125 on that
  // axis instead of 3/8; on the wall (an anchor there) nothing.
  const double h = 1.0 / 32;
  GridSides<2> walls;
  walls.lo = {0, 0};
  walls.hi = {1, 1};
  walls.n = {32, 32};
  walls.periodic = {false, false};
  Structure<2> s;
  s.name = "dot";
  s.X = {{0.5, 0.5}};
  s.targets.push_back({0, 5.0, 0.0, s.X[0]});
  const auto with_walls = [&](const GridSides<2>& g) { return stable_dt_estimate<2, Peskin4>(s, h, 1.0, g); };
  const double inside = stable_dt_estimate<2, Peskin4>(s, h, 1.0);
  EXPECT_NEAR(with_walls(walls), inside, 1e-15);
  s.X[0] = {0.5, 0.5 * h};
  s.targets[0].X0 = s.X[0];
  EXPECT_NEAR(with_walls(walls), inside * std::sqrt(0.375 / 0.8125), 1e-12);
  // Periodic: no wall there.
  GridSides<2> periodic = walls;
  periodic.periodic = {true, true};
  EXPECT_NEAR(with_walls(periodic), inside, 1e-15);
  // A node on the wall that is anchored does not move: its row does not count.
  s.X.push_back({0.5, 0.0});
  s.anchors.push_back(1);
  s.springs.push_back({0, 1, 1.0, 0.0});
  const double C = stability_constant<2>(), Ct = target_stability_constant<2>();
  EXPECT_NEAR(with_walls(walls), std::sqrt(h * h / (0.375 * 0.8125 * (2 * 1.0 / (C * C) + 5 / (Ct * Ct)))),
              1e-12);
}

namespace {
// IBAMR's ex1 membrane, T = 10, on 32² (μ = 0.1): n steps of dt; the verdict's message if it halts.
std::string structure_steps(Structure<2> s, double dt, int n, double* energy_ratio = nullptr) {
  HierarchyParams<2> p;
  Hierarchy<2> h(Geometry<2>(Box<2>({0, 0}, {31, 31}), {0, 0}, {1, 1}, {true, true}), p);
  INSOptions o;
  o.max_cfl = 1e30;
  INSHierarchyIntegrator<2> ins(h, FluidProperties{1.0, 0.1}, o);
  ins.initialize([](const std::array<double, 2>&, int) { return 0.0; });
  ins.init_from_scratch(0.0);
  auto ib = IBMethod<2>::attach(ins, std::move(s));
  const double e0 = ib->structure().energy(ib->positions());
  try {
    for (int k = 0; k < n; ++k) ins.step(k * dt, dt);
  } catch (const StepHalted& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("other: ") + e.what();
  }
  std::printf("dt %g: energy %g -> %g\n", dt, e0, ib->structure().energy(ib->positions()));
  if (energy_ratio) *energy_ratio = ib->structure().energy(ib->positions()) / e0;
  return "";
}
std::string membrane_steps(double dt, int n, double* energy_ratio = nullptr) {
  return structure_steps(ellipse("membrane", {0.5, 0.5}, 0.35, 0.178571, 101, 10.0), dt, n, energy_ratio);
}
// bench_ib_stability's `targets` case: 40 nodes h/2 apart on 32², each a target of k = 1000 on the
// line y = 0.5, started arched by 0.05 (the bench starts it at 0.005; its limit is the same, 2.39e-3).
Structure<2> line_of_targets() {
  Structure<2> s;
  s.name = "targets";
  const int nodes = 40;
  for (int q = 0; q < nodes; ++q) {
    s.X.push_back({0.2 + 0.6 * q / (nodes - 1), 0.5});
    s.targets.push_back({q, 1000.0, 0.0, s.X.back()});
    s.X.back()[1] += 0.05 * std::sin(M_PI * q / (nodes - 1));
  }
  return s;
}
}  // namespace

TEST(IBStability, ALineOfTargetsRelaxesAtTheEstimateThatCountsItsNeighbours) {
  // Counted as single nodes (c_K k, C = 3) the line's estimate was 7.9e-3, 3.3 times the limit
  // bench_ib_stability measures (2.39e-3); with the targets' row it is 1.25e-3.
  const Structure<2> s = line_of_targets();
  const double est = stable_dt_estimate<2, Peskin4>(s, 1.0 / 32, 1.0);
  EXPECT_NEAR(est, 1.246e-3, 1e-6);
  double ratio = 0;
  EXPECT_EQ(structure_steps(s, est, 300, &ratio), "");
  EXPECT_LT(ratio, 0.5);  // it relaxes onto its targets
  const double single = stability_constant<2>() * std::sqrt(1.0 / 1024 / (0.375 * 0.375 * 1000));
  EXPECT_NE(structure_steps(s, single, 300).find("structure 'targets'"), std::string::npos);
}

TEST(IBStability, AtTheEstimateAMembraneRelaxesAndFarAboveItTheRunStops) {
  const Structure<2> s = ellipse("membrane", {0.5, 0.5}, 0.35, 0.178571, 101, 10.0);
  const double est = stable_dt_estimate<2, Peskin4>(s, 1.0 / 32, 1.0);
  double ratio = 0;
  EXPECT_EQ(membrane_steps(est, 100, &ratio), "");
  EXPECT_LT(ratio, 0.9);  // it relaxes
  // bench_ib_stability measured the limit at 8.25e-3 for this membrane: 3× that grows without bound.
  const std::string halted = membrane_steps(3 * 8.25e-3, 100);
  EXPECT_NE(halted.find("structure 'membrane'"), std::string::npos) << halted;
  EXPECT_NE(halted.find("grew from"), std::string::npos) << halted;
}

TEST(IBStability, TheTargetsRowIsExactNextToWallsWhereTheWeightsChangeSign) {
  // Targets scattered over a walled square, half of them within 0.6 cells of the wall y = 0, where the
  // boundary-modified kernel's weights change sign: each row against Σ over the cells of w_q · (Σ_j
  // k_j w_j) from the kernel's own weights. (A per-axis product that stopped at a negative factor was
  // off by up to 7 times here.)
  const int n = 32;
  const double h = 1.0 / n;
  GridSides<2> box;
  box.lo = {0, 0};
  box.hi = {1, 1};
  box.n = {n, n};
  box.periodic = {false, false};
  Structure<2> s;
  s.name = "scatter";
  std::uint32_t seed = 12345;
  const auto uniform = [&] {
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 8) / 16777216.0;
  };
  for (int q = 0; q < 200; ++q) {
    s.X.push_back({uniform(), q < 100 ? 0.6 * h * uniform() : uniform()});
    s.targets.push_back({q, 1.0 + uniform(), 0.0, s.X.back()});
  }
  const std::vector<double> rows = target_rows<2, Peskin4>(s, h, box);
  std::vector<double> spread(n * n, 0.0);
  const auto weights = [&](int q, int d) { return axis_weights<Peskin4>(s.X[q][d], 0.0, h, n, false); };
  bool negative = false;
  for (int q = 0; q < 200; ++q) {
    const auto wx = weights(q, 0), wy = weights(q, 1);
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        spread[(wy.first + j) * n + wx.first + i] += wx.w[i] * wy.w[j] * s.targets[q].k;
        negative = negative || wy.w[j] < 0;
      }
  }
  ASSERT_TRUE(negative);  // the case this test is about
  // The hash-map path gives the same rows as the dense box.
  const std::vector<double> sparse = target_rows<2, Peskin4>(s, h, box, 0);
  for (int q = 0; q < 200; ++q) {
    const auto wx = weights(q, 0), wy = weights(q, 1);
    double direct = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) direct += wx.w[i] * wy.w[j] * spread[(wy.first + j) * n + wx.first + i];
    EXPECT_NEAR(rows[q], direct, 1e-12 * (std::abs(direct) + 1)) << "node " << q;
    EXPECT_NEAR(sparse[q], rows[q], 1e-12 * (std::abs(direct) + 1)) << "node " << q;
  }
  // And pair by pair, S_qj as the product over the axes of the 1D overlaps of the two nodes' weights.
  for (int q : {0, 37, 99, 150}) {
    double pairs = 0;
    for (int m = 0; m < 200; ++m) {
      double S = 1;
      for (int d = 0; d < 2; ++d) {
        const auto a = weights(q, d), b = weights(m, d);
        double o = 0;
        for (int i = 0; i < 4; ++i)
          for (int j = 0; j < 4; ++j)
            if (a.first + i == b.first + j) o += a.w[i] * b.w[j];
        S *= o;
      }
      pairs += S * s.targets[m].k;
    }
    EXPECT_NEAR(rows[q], pairs, 1e-12 * (std::abs(pairs) + 1)) << "node " << q;
  }
  // Targets of stiffness 0 only: nothing to spread, every row 0.
  Structure<2> soft = s;
  for (auto& t : soft.targets) t.k = 0;
  for (double r : target_rows<2, Peskin4>(soft, h, box)) EXPECT_EQ(r, 0.0);
}

TEST(IBStability, TheTargetsRowSumsTheOverlapOfTheNeighboursSupports) {
  // A straight line of targets h/2 apart on 64² (h = 1/64), k = 2 each. The row of a node is
  // Σ_j S_qj k, S_qj = Σ over the cells of δ_h(x − X_q) δ_h(x − X_j) h² — computed here cell by cell
  // from the kernel itself, against target_rows.
  const int n = 64;
  const double h = 1.0 / n;
  GridSides<2> box;
  box.lo = {0, 0};
  box.hi = {1, 1};
  box.n = {n, n};
  box.periodic = {true, true};
  Structure<2> s;
  s.name = "line";
  for (int q = 0; q < 41; ++q) {
    s.X.push_back({0.3 + 0.5 * h * q + 0.013 * h, 0.5 + 0.21 * h});
    s.targets.push_back({q, 2.0, 0.0, s.X.back()});
  }
  const std::vector<double> rows = target_rows<2, Peskin4>(s, h, box);
  for (int q : {0, 20}) {
    double direct = 0;
    for (std::size_t j = 0; j < s.X.size(); ++j)
      for (int i = 0; i < n; ++i)
        for (int m = 0; m < n; ++m) {
          const double cx = (i + 0.5) * h, cy = (m + 0.5) * h;
          direct += Peskin4::phi((cx - s.X[q][0]) / h) * Peskin4::phi((cy - s.X[q][1]) / h) *
                    Peskin4::phi((cx - s.X[j][0]) / h) * Peskin4::phi((cy - s.X[j][1]) / h) * 2.0;
        }
    EXPECT_NEAR(rows[static_cast<std::size_t>(q)], direct, 1e-12) << "node " << q;
  }
  // Inside the line, 2 nodes per cell along it: Peskin4's weights of the nodes sum to 2 on every cell
  // (its partition of unity, on each of the two sub-lattices), so the row is 2 · (3/8) · k, 16/3 the
  // node's own c_K k = (3/8)² k; an end node has half its neighbours.
  EXPECT_NEAR(rows[20] / (0.375 * 0.375 * 2.0), 16.0 / 3.0, 1e-9);
  EXPECT_LT(rows[0], 0.6 * rows[20]);
  // The same line across the periodic side x = 1 has the same rows (the neighbours wrap).
  Structure<2> w = s;
  for (auto& x : w.X) x[0] += 35 * h;  // 35 cells on: 0.85 … 1.16, across x = 1
  for (std::size_t q = 0; q < w.X.size(); ++q) {
    if (w.X[q][0] >= 1) w.X[q][0] -= 1;
    w.targets[q].X0 = w.X[q];
  }
  const std::vector<double> wrapped = target_rows<2, Peskin4>(w, h, box);
  for (std::size_t q = 0; q < rows.size(); ++q) EXPECT_NEAR(wrapped[q], rows[q], 1e-9) << "node " << q;
  // Targets alone: the estimate is sqrt(ρ h² / max τ) · C_T.
  const double most = *std::max_element(rows.begin(), rows.end());
  const double est = stable_dt_estimate<2, Peskin4>(s, h, 1.0, box);
  EXPECT_NEAR(est, target_stability_constant<2>() * std::sqrt(h * h / most), 1e-12 * h);
}
