// The Navier–Stokes step on a locally refined hierarchy (INSHierarchyIntegrator) against the exact 2D
// Taylor–Green vortex: on one level it keeps the errors recorded when the retired one-level integrator agreed
// with it; on 2 and 3 levels (ratios 4 and 2) the composite errors converge as the whole hierarchy is
// refined; a regrid followed by the re-projection.
#include <gtest/gtest.h>

#include <cstdio>

#include "hypre_env.h"
#include "ins_hierarchy_setup.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

namespace {

// Level 1 over [1/4, 3/4]^2 with ratio R.
Config<2> two_levels(int R) {
  Config<2> c;
  c.n0 = 8;
  c.ratios = {R};
  c.boxes = {{Box<2>({2, 2}, {5, 5})}};
  return c;
}

double fit(double a, double c, double ratio) { return std::log(a / c) / std::log(ratio); }

void expect_second_order(const Config<2>& c) {
  // Coarsest grids of 16, 32 and 64 cells. On 8, 16, 32 (4 cells per wavelength of p on the coarsest)
  // the pressure was pre-asymptotic: local orders 1.09 then 1.78, fitted 1.43–1.53.
  const double T = 0.25;
  const TGErrors a = tg_run(c, 2, AdvectionScheme::centered, T),
                 b = tg_run(c, 4, AdvectionScheme::centered, T),
                 d = tg_run(c, 8, AdvectionScheme::centered, T);
  std::printf(
      "u L1 %.3e %.3e %.3e  L2 %.3e %.3e %.3e | p L1 %.3e %.3e %.3e  L2 %.3e %.3e %.3e | div %.3e %.3e "
      "%.3e\n",
      a.u.L1, b.u.L1, d.u.L1, a.u.L2, b.u.L2, d.u.L2, a.p.L1, b.p.L1, d.p.L1, a.p.L2, b.p.L2, d.p.L2, a.div,
      b.div, d.div);
  std::printf(
      "fitted orders: u L1 %.2f L2 %.2f max %.2f | p L1 %.2f L2 %.2f | div %.2f; finest pair: p L1 %.2f L2 "
      "%.2f\n",
      fit(a.u.L1, d.u.L1, 4), fit(a.u.L2, d.u.L2, 4), fit(a.u.max, d.u.max, 4), fit(a.p.L1, d.p.L1, 4),
      fit(a.p.L2, d.p.L2, 4), fit(a.div, d.div, 4), fit(b.p.L1, d.p.L1, 2), fit(b.p.L2, d.p.L2, 2));
  // Measured: u L1 1.97 / 1.96, L2 1.99 / 1.98, max 2.02 / 2.01, p L1 1.86 / 1.88, L2 1.86 / 1.87 on
  // two levels (ratio 4) / three levels (ratio 2); the finest pair of p 1.95 on both.
  EXPECT_GE(fit(a.u.L1, d.u.L1, 4), 1.9);
  EXPECT_GE(fit(a.u.L2, d.u.L2, 4), 1.9);
  EXPECT_GE(fit(a.u.max, d.u.max, 4), 1.8);
  EXPECT_GE(fit(a.p.L1, d.p.L1, 4), 1.8);
  EXPECT_GE(fit(a.p.L2, d.p.L2, 4), 1.8);
  EXPECT_GE(fit(b.p.L1, d.p.L1, 2), 1.9);
  EXPECT_GE(fit(b.p.L2, d.p.L2, 2), 1.9);
  // max|D·u| is bounded by the composite divergence's truncation error, which the exact field shows
  // on the same grids: second order where the interface lies on the vortex's separatrices (x, y = 1/4,
  // 3/4, where the normal velocity vanishes: the two-level grids), first order where the flow crosses
  // it (level 2's edges at 3/8, 5/8: the exact field's 2.93e-2, 1.53e-2, 7.78e-3 at t = T, on the
  // interface's coarse side). The computed field is less divergent than the exact one and falls at the
  // same order (1.10e-2, 5.33e-3, 3.00e-3).
  std::printf("max|D.u| exact field: %.3e %.3e %.3e (order %.2f)\n", a.exact_div, b.exact_div, d.exact_div,
              fit(a.exact_div, d.exact_div, 4));
  for (const TGErrors* e : {&a, &b, &d}) EXPECT_LT(e->div, e->exact_div);
  EXPECT_GE(fit(a.div, d.div, 4), fit(a.exact_div, d.exact_div, 4) - 0.1);
  EXPECT_LT(b.div, a.div);
  EXPECT_LT(d.div, b.div);
}

}  // namespace

// The one-level step's errors on the periodic vortex (32², t = 0.1, CFL 0.5), recorded when the
// retired one-level integrator (a separate implementation of the same step) agreed with this one to
// 1e-8 in u and 1e-7 in p: a change of the step that moves them by more than the solvers' tolerance
// fails here, beside the convergence tests that catch a change of order. Re-recorded when the
// Helmholtz solves of a nearly diagonal operator on one level became the Jacobi iteration (it stops at
// the tolerance, where PCG went past it): u moved by 1.0e-6 and 9.5e-8 relative, p by 1.9e-9 and 6.1e-9;
// and again when the Crank–Nicolson solves began from the explicit step instead of from u^n (each still
// stopping at the relative residual 1e-10): u by 3.4e-6 and 2.7e-7, p by 1.7e-8 and 1.8e-8.
TEST(INSHierarchy, OneLevelStepKeepsItsRecordedErrors) {
  struct Recorded {
    AdvectionScheme scheme;
    double u2, p2, div;
  };
  for (const Recorded& rec :
       {Recorded{AdvectionScheme::centered, 1.566491753960e-04, 6.003570526253e-03, 5.590007e-04},
        Recorded{AdvectionScheme::godunov_xsppm7, 2.528383036621e-04, 3.967288363658e-03, 3.510753e-03}}) {
    Config<2> c;
    c.n0 = 32;
    TGRun r = tg_setup(c, 1, rec.scheme, 0.1);
    for (int s = 0; s < r.steps; ++s) r.ins->step(s * r.dt, r.dt);
    const TGErrors e = tg_errors(*r.ins, 0.1, r.dt);
    std::printf("scheme %d: %d steps, u L2 %.12e p L2 %.12e max|D.u| %.6e\n", static_cast<int>(rec.scheme),
                r.steps, e.u.L2, e.p.L2, e.div);
    EXPECT_NEAR(e.u.L2, rec.u2, 1e-6 * rec.u2);
    EXPECT_NEAR(e.p.L2, rec.p2, 1e-6 * rec.p2);
    EXPECT_NEAR(e.div, rec.div, 1e-3 * rec.div + 1e-12);
  }
}

TEST(INSHierarchy, TaylorGreenSecondOrderOnTwoLevelsRatio4) { expect_second_order(two_levels(4)); }

TEST(INSHierarchy, TaylorGreenSecondOrderOnThreeLevelsRatio2) { expect_second_order(three_levels()); }

TEST(INSHierarchy, RegridThenReprojectionKeepsTheDivergence) {
  // Two levels (32² cells, ratio 2 over [1/4, 3/4]²); after a few steps the fine level grows
  // downwards by 1/8 of the box.
  TGRun r = tg_setup(two_levels(2), 4, AdvectionScheme::centered, 0.1);
  for (int s = 0; s < 5; ++s) r.ins->step(s * r.dt, r.dt);
  const double before = r.ins->max_divergence();
  r.ins->set_tagger([](int l, const FieldSet<2>& f, std::vector<IntVect<2>>& tags) {
    const auto& u = f(0, l);
    for (int li = 0; li < u.num_local(); ++li)
      for_each_cell(u.patch(li).box(), [&](const IntVect<2>& i) {
        if (i[0] >= 12 && i[0] <= 19 && i[1] >= 8 && i[1] <= 19) tags.push_back(i);
      });
  });
  const std::uint64_t old_id = r.h->level(1).layout.id();
  // The hooks alone (no re-projection) ...
  r.h->regrid(*r.ins, 0, 5 * r.dt);
  ASSERT_NE(r.h->level(1).layout.id(), old_id);
  const double interpolated = r.ins->max_divergence();
  // ... then the re-projection that INSHierarchyIntegrator::regrid adds.
  r.ins->project_velocity(5 * r.dt);
  const double after = r.ins->max_divergence();
  std::vector<LevelData<2>> keep;
  std::printf("max|D.u| before regrid %.3e, interpolated %.3e, re-projected %.3e\n", before, interpolated,
              after);
  EXPECT_GT(interpolated, 2 * before);
  // Measured: 4.63e-3 before, 8.05e-2 interpolated (quadratic refinement of the new fine cells;
  // 1.27e-1 with linear), 1.91e-2 re-projected. What the approximate projection can promise is the
  // divergence that the exact field has on the new grids after the same projection (1.59e-2, the
  // O(h) truncation of D· at the new interface, which no gradient removes), not zero.
  for (int l = 0; l < r.h->num_levels(); ++l) {
    LevelData<2>& u = r.ins->fields()(r.ins->velocity_field(), l);
    keep.emplace_back(u.layout(), u.owners(), 2, 0, u.comm());
    keep.back().copy_from(u, 0, 0, 2);
    u.set(r.h->level(l).geom, [&](const auto& x, int comp) { return tg_u(x, comp, 5 * r.dt); });
  }
  r.ins->fields().average_down(r.ins->velocity_field());
  r.ins->project_velocity(5 * r.dt);
  const double exact = r.ins->max_divergence();
  for (int l = 0; l < r.h->num_levels(); ++l)
    r.ins->fields()(r.ins->velocity_field(), l).copy_from(keep[l], 0, 0, 2);
  std::printf("exact field on the new grids, projected: max|D.u| %.3e\n", exact);
  EXPECT_LT(after, 0.3 * interpolated);
  EXPECT_LT(after, 1.5 * exact);
  for (int s = 5; s < 10; ++s) r.ins->step(s * r.dt, r.dt);
  const double later = r.ins->max_divergence();
  std::printf("five steps on: max|D.u| %.3e\n", later);
  EXPECT_LT(later, 4 * before);
}
