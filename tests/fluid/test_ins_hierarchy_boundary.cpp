// The Navier–Stokes step on hierarchies with physical boundaries (INSHierarchyIntegrator with a
// VelocityBoundary): on one level it keeps the numbers recorded when it agreed with the retired
// one-level integrator (walls, an inflow region, a traction side); the exact Taylor–Green vortex with its
// velocity on every side of [0,1]² converges at second order on 2 levels, with the fine box at a corner
// (touching two walls) and in the interior, ratio 2 and 4.
#include <gtest/gtest.h>

#include <cstdio>

#include "hypre_env.h"
#include "ins_boundary_setup.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

namespace {

double fit(double a, double c, double ratio) { return std::log(a / c) / std::log(ratio); }

// Level 1 over [0, 1/2]² (touching the walls x = 0 and y = 0) or over [1/4, 3/4]² (away from them).
Config<2> two_levels(int R, bool at_wall) {
  Config<2> c;
  c.n0 = 16;
  c.ratios = {R};
  c.boxes = {{at_wall ? Box<2>({0, 0}, {7, 7}) : Box<2>({4, 4}, {11, 11})}};
  return c;
}

// The uniform grid of n cells: the reference the AMR errors are set against.
TGDErrors uniform_errors(int n, double t_end) {
  Config<2> c;
  c.n0 = n;
  auto h = make_hierarchy(c, 1);
  INSHierarchyIntegrator<2> ins(*h, FluidProperties{1.0, tg_walls_nu}, tgd_options(),
                                tg_walls_boundary(h->geometry(0)));
  ins.initialize([](const auto& x, int comp) { return tg_walls_u(x, comp, 0.0); });
  const int steps = static_cast<int>(std::ceil(t_end / (0.5 / n) - 1e-9));
  const double dt = t_end / steps;
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  TGDErrors e = tgd_errors(ins, t_end, dt);
  e.div = ins.max_divergence();
  return e;
}

void expect_second_order(const Config<2>& c, double t_end) {
  const TGDErrors a = tgd_run(c, 1, t_end), b = tgd_run(c, 2, t_end);
  std::printf("u L1 %.3e %.3e  L2 %.3e %.3e  max %.3e %.3e | p L1 %.3e %.3e L2 %.3e %.3e | div %.3e %.3e\n",
              a.u.L1, b.u.L1, a.u.L2, b.u.L2, a.u.max, b.u.max, a.p.L1, b.p.L1, a.p.L2, b.p.L2, a.div, b.div);
  std::printf("orders: u L1 %.2f L2 %.2f max %.2f | p L1 %.2f L2 %.2f\n", fit(a.u.L1, b.u.L1, 2),
              fit(a.u.L2, b.u.L2, 2), fit(a.u.max, b.u.max, 2), fit(a.p.L1, b.p.L1, 2),
              fit(a.p.L2, b.p.L2, 2));
  // The same resolution without refinement: the coarse and the fine spacing of the finer hierarchy.
  const TGDErrors uc = uniform_errors(2 * c.n0, t_end), uf = uniform_errors(2 * c.n0 * c.ratios[0], t_end);
  std::printf(
      "uniform %d cells: u L1 %.3e L2 %.3e | uniform %d cells: u L1 %.3e L2 %.3e | AMR/coarse %.2f "
      "AMR/fine %.2f\n",
      2 * c.n0, uc.u.L1, uc.u.L2, 2 * c.n0 * c.ratios[0], uf.u.L1, uf.u.L2, b.u.L1 / uc.u.L1,
      b.u.L1 / uf.u.L1);
  EXPECT_LT(b.u.L1, uc.u.L1);
  EXPECT_GT(b.u.L1, uf.u.L1);
  EXPECT_GE(fit(a.u.L1, b.u.L1, 2), 1.9);
  EXPECT_GE(fit(a.u.L2, b.u.L2, 2), 1.9);
  EXPECT_LT(b.div, a.div);
}

}  // namespace

// Walls, an inflow region and a traction side on 32², 8 steps: max|u|, max|p| and the sums of |u| and
// |p| over the cells, recorded when the retired one-level integrator agreed with this step to 1e-7
// (u) and 1e-6 (p) of their maxima.
TEST(INSHierarchyBoundary, OneLevelStepWithWallsInflowAndTractionKeepsItsRecordedState) {
  Config<2> c;
  c.n0 = 32;
  auto h = make_hierarchy(c, 1);
  const double dt = 0.25 / 32;
  INSHierarchyIntegrator<2> H(*h, FluidProperties{1.0, 0.02}, tgd_options(), mixed_boundary(h->geometry(0)));
  H.initialize(
      [](const std::array<double, 2>& x, int comp) { return comp == 0 ? 4 * x[1] * (1 - x[1]) * 0.5 : 0.0; });
  for (int s = 0; s < 8; ++s) H.step(s * dt, dt);
  const LevelData<2>& u = H.fields()(H.velocity_field(), 0);
  const LevelData<2>& p = H.fields()(H.pressure_field(), 0);
  double umax = 0, pmax = 0, usum = 0, psum = 0;
  for (int li = 0; li < u.num_local(); ++li)
    for_each_cell(u.patch(li).box(), [&](const IntVect<2>& i) {
      for (int k = 0; k < 2; ++k) {
        umax = std::max(umax, std::abs(u.patch(li)(i, k)));
        usum += std::abs(u.patch(li)(i, k));
      }
      pmax = std::max(pmax, std::abs(p.patch(li)(i)));
      psum += std::abs(p.patch(li)(i));
    });
  std::printf("max|u| %.12e max|p| %.12e  sum|u| %.12e sum|p| %.12e  div %.3e\n", umax, pmax, usum, psum,
              H.max_divergence());
  EXPECT_NEAR(umax, 9.932253605005e-01, 1e-7 * umax);
  EXPECT_NEAR(pmax, 2.533934243078e-01, 1e-6 * pmax);
  EXPECT_NEAR(usum, 3.748438184830e+02, 1e-7 * usum);
  EXPECT_NEAR(psum, 3.471544512600e+01, 1e-6 * psum);
}

TEST(INSHierarchyBoundary, TaylorGreenDirichletSecondOrderFineBoxAtTheWallsRatio2) {
  expect_second_order(two_levels(2, true), 0.125);
}

TEST(INSHierarchyBoundary, TaylorGreenDirichletSecondOrderFineBoxInsideRatio2) {
  expect_second_order(two_levels(2, false), 0.125);
}

TEST(INSHierarchyBoundary, TaylorGreenDirichletSecondOrderFineBoxAtTheWallsRatio4) {
  expect_second_order(two_levels(4, true), 0.0625);
}

namespace {
// Poiseuille flow (docs/numerics.md §2.4) in [0,2]×[0,1] driven through traction sides, Stokes (no advection:
// N vanishes for the exact solution), with a fine level over [1/2, 3/2]×[0, 1/2] on the wall y = 0.
// Relative flux error Q = ∫u dA / L_x against G H³/12μ after the start-up has decayed.
double poiseuille_flux_error(int ny) {
  constexpr double Lx = 2, mu = 1, dp = 2, G = dp / Lx;
  const int nx = 2 * ny;
  amr::HierarchyParams<2> p;
  p.max_levels = 2;
  p.ratios = {2};
  const Geometry<2> g(Box<2>({0, 0}, {nx - 1, ny - 1}), {0, 0}, {Lx, 1.0}, {false, false});
  Hierarchy<2> h(g, p, Comm());
  h.set_level(0, BoxList<2>{Box<2>({0, 0}, {nx / 2 - 1, ny - 1}), Box<2>({nx / 2, 0}, {nx - 1, ny - 1})});
  h.set_level(1, BoxList<2>{Box<2>({nx / 2, 0}, {3 * nx / 2 - 1, ny - 1})});  // [1/2, 3/2] x [0, 1/2]
  VelocityBoundary<2> bc(g);
  for (int s = 0; s < 2; ++s) {
    BoundaryRegion<2> r;
    r.kind = BoundaryKind::traction;
    r.pressure = s == 0 ? dp : 0.0;
    r.key = s == 0 ? "inlet" : "outlet";
    bc.add(0, s, r);
  }
  INSHierarchyIntegrator<2> ins(h, FluidProperties{1.0, mu}, tgd_options(AdvectionScheme::none), bc);
  ins.initialize([](const auto&, int) { return 0.0; });
  const double dt = 0.32 / ny, t_end = 2.0;
  const int steps = static_cast<int>(std::lround(t_end / dt));
  for (int s = 0; s < steps; ++s) ins.step(s * dt, dt);
  const double Q = G / (12 * mu);
  const double flux = amr::composite_integral<2>(h, ins.fields(), ins.velocity_field(), 0) / Lx;
  return std::abs(flux - Q) / Q;
}
}  // namespace

TEST(INSHierarchyBoundary, PoiseuilleChannelOnTwoLevelsHasSecondOrderFlux) {
  const double a = poiseuille_flux_error(8), b = poiseuille_flux_error(16), c = poiseuille_flux_error(32);
  std::printf("flux rel err %.3e %.3e %.3e  orders %.2f %.2f\n", a, b, c, std::log2(a / b), std::log2(b / c));
  EXPECT_GE(std::log2(b / c), 1.9);
}

TEST(INSHierarchyBoundary, AGivenInitialPressureIsAlsoTheFirstLaggedPhiOnEveryLevel) {
  // As on one level (test_taylor_green_dirichlet.cpp): initialize(u0, p0) makes p0 the
  // first lagged φ̃ of the tangential correction on every level, covered cells averaged like p.
  // Two levels (fine box at the walls x, y = 0), one step from the exact state. Measured at scale 2:
  // p^{½} L1 8.75e-3 with φ̃ = p0, 1.09e-2 with φ̃ = 0, 8.92e-3 from the iterated start.
  const Config<2> c = two_levels(2, true);
  for (int scale : {1, 2}) {
    auto h = make_hierarchy(c, scale);
    const double dt = 0.5 / (c.n0 * scale * c.ratios[0]);
    TGDErrors e[2];
    for (int given = 0; given < 2; ++given) {
      INSHierarchyIntegrator<2> ins(*h, FluidProperties{1.0, tg_walls_nu}, tgd_options(),
                                    tg_walls_boundary(h->geometry(0)));
      const auto u0 = [](const auto& x, int comp) { return tg_walls_u(x, comp, 0.0); };
      if (given)
        ins.initialize(u0, [dt](const auto& x) { return tg_walls_p(x, -0.5 * dt); });
      else
        ins.initialize(u0);
      ins.step(0.0, dt);
      e[given] = tgd_errors(ins, dt, dt);
    }
    std::printf("scale %d: p^1/2 L1 %.3e (iterated start) %.3e (exact p0); u L2 %.3e %.3e\n", scale,
                e[0].p.L1, e[1].p.L1, e[0].u.L2, e[1].u.L2);
    EXPECT_LT(e[1].p.L1, e[0].p.L1);
    EXPECT_LT(e[1].u.L2, 1.1 * e[0].u.L2);
  }
}
