// The stable Δt estimate of ib/Stability.h and the instability stop of ib/IBMethod.h: the kernel's
// self-weight is the sum of squares (2.24) (3/8 for Peskin4, for every offset); the stiffness bound
// of a chain is what the Gershgorin rows give; a membrane at the estimate relaxes, and at 3× the
// measured limit the step halts naming the structure and the growth of its energy.
#include <gtest/gtest.h>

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
  // The estimate: C sqrt(ρ h² / (c_K κ)).
  const double est = stable_dt_estimate<2, Peskin4>(s, 0.05, 2.0);
  EXPECT_NEAR(est, stability_constant<2>() * std::sqrt(2.0 * 0.0025 / (9.0 / 64 * 109)), 1e-12);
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
  const double row0 = 5 + 2 * 1.0;
  EXPECT_NEAR(with_walls(walls), stability_constant<2>() * std::sqrt(h * h / (0.375 * 0.8125 * row0)), 1e-12);
}

namespace {
// IBAMR's ex1 membrane, T = 10, on 32² (μ = 0.1): n steps of dt; the verdict's message if it halts.
std::string membrane_steps(double dt, int n, double* energy_ratio = nullptr) {
  HierarchyParams<2> p;
  Hierarchy<2> h(Geometry<2>(Box<2>({0, 0}, {31, 31}), {0, 0}, {1, 1}, {true, true}), p);
  INSOptions o;
  o.max_cfl = 1e30;
  INSHierarchyIntegrator<2> ins(h, FluidProperties{1.0, 0.1}, o);
  ins.initialize([](const std::array<double, 2>&, int) { return 0.0; });
  ins.init_from_scratch(0.0);
  auto ib = IBMethod<2>::attach(ins, ellipse("membrane", {0.5, 0.5}, 0.35, 0.178571, 101, 10.0));
  const double e0 = ib->structure().energy(ib->positions());
  try {
    for (int s = 0; s < n; ++s) ins.step(s * dt, dt);
  } catch (const StepHalted& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("other: ") + e.what();
  }
  std::printf("dt %g: energy %g -> %g\n", dt, e0, ib->structure().energy(ib->positions()));
  if (energy_ratio) *energy_ratio = ib->structure().energy(ib->positions()) / e0;
  return "";
}
}  // namespace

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
