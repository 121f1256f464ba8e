// The coupled step (ib/IBMethod.h; paper (2.49)–(2.57)) on the one integrator: an elliptical
// membrane (semi-axes 0.35 and 0.178571, IBAMR's ex1) in a periodic unit square relaxes towards the
// circle of the same area, radius √(ab) = 0.25: it keeps its area, the total momentum stays zero (the
// forces of a closed structure sum to zero), the energy falls, and on two levels it does the same.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "amr/Composite.h"
#include "amr/Hierarchy.h"
#include "fluid/INSHierarchyIntegrator.h"
#include "ib/IBMethod.h"
#include "tests/fluid/hypre_env.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::ib;

namespace {

struct Result {
  double area0 = 0, area = 0, aspect0 = 0, aspect = 0, momentum = 0, energy0 = 0, energy = 0;
  // The energy of the zero-rest-length membrane as the circle of area A: ½ T P²/(2π√(ab)), P = 2√(πA).
  double circle_energy(double A) const { return 0.5 * 4 * M_PI * A / (2 * M_PI * 0.25); }
  // The energy above the circle's (of the current area), as a fraction of the start's.
  double excess() const { return (energy - circle_energy(area)) / (energy0 - circle_energy(area)); }
};

// Width over height of the node cloud.
double aspect(const std::vector<Vec<2>>& X) {
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const auto& p : X)
    x0 = std::min(x0, p[0]), x1 = std::max(x1, p[0]), y0 = std::min(y0, p[1]), y1 = std::max(y1, p[1]);
  return (x1 - x0) / (y1 - y0);
}

Result relax(int n, bool two_levels, double t_end, double dt, double mu) {
  HierarchyParams<2> p;
  p.max_levels = two_levels ? 2 : 1;
  p.ratios = {2};
  if (two_levels) p.fixed_boxes = {{}, {Box<2>({n / 8, n / 8}, {15 * n / 8 - 1, 15 * n / 8 - 1})}};
  Hierarchy<2> h(Geometry<2>(Box<2>({0, 0}, {n - 1, n - 1}), {0, 0}, {1, 1}, {true, true}), p);
  INSOptions o;
  o.scheme = AdvectionScheme::godunov_xsppm7;
  INSHierarchyIntegrator<2> ins(h, FluidProperties{1.0, mu}, o);
  ins.initialize([](const std::array<double, 2>&, int) { return 0.0; });
  ins.init_from_scratch(0.0);
  const double hf = 1.0 / (n * (two_levels ? 2 : 1));
  const int nodes = static_cast<int>(std::ceil(2 * M_PI * 0.25 / (0.5 * hf)));
  auto ib = IBMethod<2>::attach(ins, ellipse("membrane", {0.5, 0.5}, 0.35, 0.178571, nodes, 1.0));
  Result r;
  r.area0 = enclosed_area(ib->positions());
  r.aspect0 = aspect(ib->positions());
  r.energy0 = ib->structure().energy(ib->positions());
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  r.area = enclosed_area(ib->positions());
  r.aspect = aspect(ib->positions());
  // Every node spreads and interpolates on the finest level (its support is inside it).
  const Transfer<2, Peskin4> T(h);
  for (const auto& X : ib->positions()) EXPECT_EQ(T.level_of(X), h.num_levels() - 1);
  double ke = 0;
  for (int c = 0; c < 2; ++c) {
    r.momentum = std::max(r.momentum, std::abs(composite_integral(h, ins.fields(), ins.velocity_field(), c)));
    ke += 0.5 * composite_integral<2>(h, ins.fields(), ins.velocity_field(), c,
                                      [](double v, const std::array<double, 2>&) { return v * v; });
  }
  r.energy = ib->structure().energy(ib->positions()) + ke;
  std::printf(
      "n %d levels %d nodes %d: area %.6f -> %.6f (%.2e), aspect %.3f -> %.3f, |momentum| %.2e, "
      "energy %.4e -> %.4e\n",
      n, two_levels ? 2 : 1, nodes, r.area0, r.area, std::abs(r.area - r.area0) / r.area0, r.aspect0,
      r.aspect, r.momentum, r.energy0, r.energy);
  return r;
}

}  // namespace

// Measured (μ = 0.1, T = 1, Δt = 1e-3, t = 0.5): area 0.196317 → 0.193932 (−1.2 %), aspect 1.960 →
// 0.947 (the membrane overshoots the circle once; it is underdamped), |momentum| 6e-15, the energy
// above the circle's 1 % of the start's. On two levels (32² and [1/16, 15/16]² at ratio 2: the same
// finest spacing) the same to 1e-5.
void expect_relaxed(const Result& r) {
  EXPECT_GT(r.aspect0, 1.9);
  EXPECT_LT(std::abs(r.area - r.area0) / r.area0, 0.02);
  EXPECT_LT(std::abs(r.aspect - 1), 0.1);
  EXPECT_LT(r.momentum, 1e-10);
  EXPECT_LT(r.excess(), 0.05);
  EXPECT_GT(r.excess(), -0.05);
}

TEST(IBMembrane, AnEllipseRelaxesTowardsTheCircleOfItsArea) {
  expect_relaxed(relax(64, false, 0.5, 1e-3, 0.1));
}

TEST(IBMembrane, OnTwoLevelsToo) { expect_relaxed(relax(32, true, 0.5, 1e-3, 0.1)); }

TEST(IBMembrane, APressurizedCircleHoldsTheLaplacePressureJumpAtRest) {
  // The circle R = 0.25 with tension T = 1 is at rest: u = 0 and p jumps by T/R = 4 across it.
  // Measured after 20 steps (μ = 0.1, Δt = 1e-3): spurious max|u| and the jump at 32² and 64².
  double jump[2] = {}, umax[2] = {};
  int k = 0;
  for (int n : {32, 64}) {
    HierarchyParams<2> p;
    Hierarchy<2> h(Geometry<2>(Box<2>({0, 0}, {n - 1, n - 1}), {0, 0}, {1, 1}, {true, true}), p);
    INSOptions o;
    o.scheme = AdvectionScheme::godunov_xsppm7;
    INSHierarchyIntegrator<2> ins(h, FluidProperties{1.0, 0.1}, o);
    ins.initialize([](const std::array<double, 2>&, int) { return 0.0; });
    ins.init_from_scratch(0.0);
    const int nodes = static_cast<int>(std::ceil(2 * M_PI * 0.25 / (0.5 / n)));
    IBMethod<2>::attach(ins, ellipse("circle", {0.5, 0.5}, 0.25, 0.25, nodes, 1.0));
    for (int s = 0; s < 20; ++s) ins.step(s * 1e-3, 1e-3);
    const LevelData<2>& P = ins.fields()(ins.pressure_field(), 0);
    const LevelData<2>& U = ins.fields()(ins.velocity_field(), 0);
    double inside = 0, outside = 0;
    int ni = 0, no = 0;
    for (int li = 0; li < P.num_local(); ++li)
      for_each_cell(P.patch(li).box(), [&](const IntVect<2>& i) {
        const auto x = h.geometry(0).center(i);
        const double r = std::hypot(x[0] - 0.5, x[1] - 0.5);
        if (r < 0.15) inside += P.patch(li)(i), ++ni;
        if (r > 0.35 && std::abs(x[0] - 0.5) < 0.45 && std::abs(x[1] - 0.5) < 0.45)
          outside += P.patch(li)(i), ++no;
        umax[k] = std::max({umax[k], std::abs(U.patch(li)(i, 0)), std::abs(U.patch(li)(i, 1))});
      });
    jump[k] = inside / ni - outside / no;
    std::printf("circle %d²: pressure jump %.4f (exact 4), max|u| %.3e\n", n, jump[k], umax[k]);
    ++k;
  }
  EXPECT_NEAR(jump[1], 4.0, 0.01);  // measured 3.9961 at 32², 3.9998 at 64²
  EXPECT_LT(std::abs(jump[1] - 4.0), std::abs(jump[0] - 4.0) + 1e-3);
  EXPECT_LT(umax[1], 0.05);
}

TEST(IBMembrane, TheFinestLevelFollowsTheStructureAndARestartIsBitForBit) {
  // The membrane carried across the periodic square by a uniform flow u = (1, ½), on two levels made by
  // its own tags only; a regrid whenever a node has moved half the buffer. Every node stays on level 1.
  auto make = [](std::unique_ptr<Hierarchy<2>>& h) {
    HierarchyParams<2> p;
    p.max_levels = 2;
    p.ratios = {2};
    h = std::make_unique<Hierarchy<2>>(Geometry<2>(Box<2>({0, 0}, {31, 31}), {0, 0}, {1, 1}, {true, true}),
                                       p);
    INSOptions o;
    o.scheme = AdvectionScheme::godunov_xsppm7;
    auto ins = std::make_unique<INSHierarchyIntegrator<2>>(*h, FluidProperties{1.0, 0.1}, o);
    ins->initialize([](const std::array<double, 2>&, int c) { return c == 0 ? 1.0 : 0.5; });
    auto ib = IBMethod<2>::attach(*ins, ellipse("membrane", {0.5, 0.5}, 0.2, 0.12, 120, 0.2), 2);
    ins->init_from_scratch(0.0);
    return std::make_pair(std::move(ins), ib);
  };
  std::unique_ptr<Hierarchy<2>> ha, hb, hc;
  auto [a, ib_a] = make(ha);
  ASSERT_EQ(ha->num_levels(), 2);
  EXPECT_LT(ha->level(1).layout.num_cells(), 64 * 64 / 2);  // level 1 is around the membrane only
  const double dt = 2e-3;
  int regrids = 0;
  auto run = [&](INSHierarchyIntegrator<2>& ins, IBMethod<2>& ib, Hierarchy<2>& h, int from, int to) {
    for (int s = from; s < to; ++s) {
      if (ib.needs_regrid(h)) {
        ins.regrid(0, s * dt);
        ++regrids;
      }
      ins.step(s * dt, dt);
      const Transfer<2, Peskin4> T(h);
      for (const auto& X : ib.positions()) ASSERT_EQ(T.level_of(X), 1) << "step " << s;
    }
  };
  run(*a, *ib_a, *ha, 0, 60);  // carried 0.12 in x: across many fine cells
  EXPECT_GE(regrids, 3);
  EXPECT_NEAR(ib_a->positions()[0][0], 0.5 + 0.2 + 60 * dt, 0.02);

  // 30 steps, a checkpoint, 30 more: the positions and the digest of the uninterrupted run.
  auto [b, ib_b] = make(hb);
  run(*b, *ib_b, *hb, 0, 30);
  const std::string path = "ib_membrane_restart.h5";
  {
    CheckpointWriter<2> out(path, hb->geometry(0), hb->comm());
    CheckpointMeta meta;
    b->save(out, meta);
    out.set_meta(meta);
    out.commit();
  }
  auto [c, ib_c] = make(hc);
  c->restore(CheckpointReader<2>(path, Comm()));
  run(*c, *ib_c, *hc, 30, 60);
  EXPECT_EQ(ib_c->positions(), ib_a->positions());
  EXPECT_EQ(c->state_digest(), a->state_digest());
  std::filesystem::remove(path);
}

TEST(IBMembrane, AnAnchoredNodeStaysWhereItIs) {
  // A membrane in the uniform flow u = (1, 0), node 0 anchored: it stays put, the others are carried.
  HierarchyParams<2> p;
  Hierarchy<2> h(Geometry<2>(Box<2>({0, 0}, {31, 31}), {0, 0}, {1, 1}, {true, true}), p);
  INSOptions o;
  INSHierarchyIntegrator<2> ins(h, FluidProperties{1.0, 0.1}, o);
  ins.initialize([](const std::array<double, 2>&, int c) { return c == 0 ? 1.0 : 0.0; });
  ins.init_from_scratch(0.0);
  Structure<2> s = ellipse("m", {0.5, 0.5}, 0.2, 0.2, 80, 0.01);
  s.anchors = {0};
  const Vec<2> x0 = s.X[0], x40 = s.X[40];
  auto ib = IBMethod<2>::attach(ins, s);
  for (int k = 0; k < 10; ++k) ins.step(k * 2e-3, 2e-3);
  EXPECT_EQ(ib->positions()[0], x0);
  EXPECT_GT(ib->positions()[40][0] - x40[0], 0.01);  // carried about 0.02 in x
}

TEST(IBMembrane, AnEllipsoidInThreeDimensionsRelaxesTowardsASphere) {
  // The 3D path of spreading, interpolation and the coupled step: an ellipsoid (0.3, 0.2, 0.2) of 1500
  // nodes and zero-rest-length springs (T = 0.1) in a periodic 32³ box becomes round (x/y extent
  // 1.50 → 0.98 in 100 steps, measured). Stokes flow, so that the fluid's momentum is exactly what
  // the (balanced) forces give it, 1e-17: with advection it drifts to 4e-6, since the advective form
  // of N does not conserve momentum (in the symmetric 2D ellipse symmetry keeps it at 0). The node
  // centroid moves by 2e-5 as the irregular lattice of nodes redistributes itself.
  HierarchyParams<3> p;
  Hierarchy<3> h(Geometry<3>(Box<3>({0, 0, 0}, {31, 31, 31}), {0, 0, 0}, {1, 1, 1}, {true, true, true}), p);
  INSOptions o;
  o.scheme = AdvectionScheme::none;
  INSHierarchyIntegrator<3> ins(h, FluidProperties{1.0, 0.1}, o);
  ins.initialize([](const std::array<double, 3>&, int) { return 0.0; });
  ins.init_from_scratch(0.0);
  auto ib = IBMethod<3>::attach(ins, ellipsoid("shell", {0.5, 0.5, 0.5}, {0.3, 0.2, 0.2}, 1500, 0.1));
  auto extent = [&](int d) {
    double lo = 1e9, hi = -1e9;
    for (const auto& X : ib->positions()) lo = std::min(lo, X[d]), hi = std::max(hi, X[d]);
    return hi - lo;
  };
  const double a0 = extent(0) / extent(1);
  for (int s = 0; s < 100; ++s) ins.step(s * 2e-3, 2e-3);
  const double a1 = extent(0) / extent(1);
  Vec<3> c{};
  for (const auto& X : ib->positions())
    for (int d = 0; d < 3; ++d) c[d] += X[d] / static_cast<double>(ib->positions().size());
  double m = 0;
  for (int d = 0; d < 3; ++d)
    m = std::max(m, std::abs(composite_integral(h, ins.fields(), ins.velocity_field(), d)));
  std::printf("ellipsoid: x/y extent %.3f -> %.3f, centroid (%.6f, %.6f, %.6f), |momentum| %.2e\n", a0, a1,
              c[0], c[1], c[2], m);
  EXPECT_NEAR(a0, 1.5, 0.01);
  EXPECT_LT(a1, 0.9 * a0);
  for (int d = 0; d < 3; ++d) EXPECT_NEAR(c[d], 0.5, 1e-4);
  EXPECT_LT(m, 1e-12);
}

TEST(IBMembrane, AStructureThatOutrunsTheFinestLevelStopsTheRun) {
  // The membrane carried by u = (1, ½) on two levels made by its tags, never regridded: once a node's
  // support leaves level 1 the step halts, naming the node, its level and the key to raise.
  HierarchyParams<2> p;
  p.max_levels = 2;
  p.ratios = {2};
  Hierarchy<2> h(Geometry<2>(Box<2>({0, 0}, {31, 31}), {0, 0}, {1, 1}, {true, true}), p);
  INSOptions o;
  o.scheme = AdvectionScheme::godunov_xsppm7;
  INSHierarchyIntegrator<2> ins(h, FluidProperties{1.0, 0.1}, o);
  ins.initialize([](const std::array<double, 2>&, int c) { return c == 0 ? 1.0 : 0.5; });
  IBMethod<2>::attach(ins, ellipse("membrane", {0.5, 0.5}, 0.2, 0.12, 120, 0.2), 1);
  ins.init_from_scratch(0.0);
  std::string why;
  int s = 0;
  try {
    for (; s < 200; ++s) ins.step(s * 2e-3, 2e-3);
  } catch (const StepHalted& e) {
    why = e.what();
  }
  EXPECT_LT(s, 200) << "never halted";
  EXPECT_GT(s, 2);  // it starts inside
  EXPECT_NE(why.find("of structure 'membrane' is on level 0, not on the finest level 1"), std::string::npos)
      << why;
  EXPECT_NE(why.find("raise structure.buffer"), std::string::npos) << why;
}

TEST(IBMembrane, TheLoadBalanceWeighsTheNodesOfEachBoxOnTheFinestLevel) {
  // Two levels of 32² (ratio 2: the finest 64², h = 1/64), nodes by hand: two in cell (10, 20), one
  // in (40, 41), one beyond the periodic side x = 1 (at x = 1 + 5.5 h: cell (5, 0)), and an anchor
  // (no work). A box's extra work is kNodeWork per node inside it; the coarse level has none.
  HierarchyParams<2> p;
  p.max_levels = 2;
  p.ratios = {2};
  Hierarchy<2> h(Geometry<2>(Box<2>({0, 0}, {31, 31}), {0, 0}, {1, 1}, {true, true}), p);
  const double dx = 1.0 / 64;
  Structure<2> s;
  s.name = "points";
  s.X = {{10.5 * dx, 20.5 * dx},
         {10.2 * dx, 20.9 * dx},
         {40.5 * dx, 41.5 * dx},
         {1 + 5.5 * dx, 0.5 * dx},
         {30.5 * dx, 30.5 * dx}};
  s.anchors = {4};
  IBMethod<2> ib(s);
  const double w = IBMethod<2>::kNodeWork;
  EXPECT_DOUBLE_EQ(ib.extra_work(h, 1, Box<2>({0, 0}, {63, 63})), 4 * w);
  EXPECT_DOUBLE_EQ(ib.extra_work(h, 1, Box<2>({10, 20}, {10, 20})), 2 * w);
  EXPECT_DOUBLE_EQ(ib.extra_work(h, 1, Box<2>({8, 16}, {47, 47})), 3 * w);
  EXPECT_DOUBLE_EQ(ib.extra_work(h, 1, Box<2>({0, 0}, {7, 7})), 1 * w);  // the wrapped node
  EXPECT_DOUBLE_EQ(ib.extra_work(h, 1, Box<2>({11, 0}, {39, 63})), 0.0);
  EXPECT_DOUBLE_EQ(ib.extra_work(h, 1, Box<2>({30, 30}, {30, 30})), 0.0);  // the anchor's cell
  EXPECT_DOUBLE_EQ(ib.extra_work(h, 0, Box<2>({0, 0}, {31, 31})), 0.0);
}
