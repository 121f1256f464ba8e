// The composite divergence where a fine box touches a periodic side, so that the coarse–fine
// interface runs on both sides of the periodic seam: on a smooth divergence-free periodic field it is
// as small as with the same fine box away from the sides (O(h) at interface cells, docs/numerics.md §8.2,
// O(h²) elsewhere), and Σ (D·u)·V over the composite grid vanishes to round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "amr/Composite.h"
#include "tests/fluid/composite_setup.h"
#include "tests/fluid/hypre_env.h"
#include "tests/fluid/ins_hierarchy_setup.h"

using namespace valveflow;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;
using amr::Box;
using amr::IntVect;

namespace {

// A 16² base grid, one fine box of 4×8 coarse cells shifted along x by `x0` (x0 = 12: touching the
// high x side; x0 = 0: the low side; x0 = 6: away from the sides).
Config<2> strip(int R, int x0) {
  Config<2> c;
  c.n0 = 16;
  c.ratios = {R};
  c.boxes = {{Box<2>({x0, 4}, {x0 + 3, 11})}};
  c.periodic = {true, true};
  return c;
}

// Taylor–Green velocity shifted off the grid's symmetry lines: smooth, periodic, divergence-free.
double tg(const std::array<double, 2>& x, int c) {
  const double a = 2 * M_PI * x[0] + 0.4, b = 2 * M_PI * x[1] + 0.9;
  return c == 0 ? -std::cos(a) * std::sin(b) : std::sin(a) * std::cos(b);
}

struct DivResult {
  double interface = 0, elsewhere = 0, sum = 0;
};

DivResult divergence(const Config<2>& c, int scale,
                     const std::function<double(const std::array<double, 2>&, int)>& u0) {
  auto h = make_hierarchy(c, scale);
  amr::FieldSet<2> fs(*h);
  const int fu = fs.add({"u", 2, 1, amr::RefineLimiter::none, {}});
  const int fd = fs.add({"div", 1, 0, amr::RefineLimiter::none, {}});
  for (int l = 0; l < h->num_levels(); ++l) fs.make_level(l, h->level(l));
  for (int l = 0; l < h->num_levels(); ++l) fs(fu, l).set(h->level(l).geom, u0);
  composite_divergence<2>(*h, level_fields(fs, fu), 0, level_fields(fs, fd), 0, {}, 0.0);
  DivResult r;
  r.sum = amr::composite_integral(*h, fs, fd, 0);
  for (int l = 0; l < h->num_levels(); ++l) {
    amr::BoxList<2> cov;
    if (l < h->finest_level()) cov = amr::coarsen(h->level(l + 1).layout.boxes(), h->ratio(l + 1));
    const auto& d = fs(fd, l);
    for (int li = 0; li < d.num_local(); ++li)
      amr::for_each_cell(d.patch(li).box(), [&](const IntVect<2>& i) {
        if (amr::contains(cov, i)) return;
        double& slot = at_interface(*h, l, i) ? r.interface : r.elsewhere;
        slot = std::max(slot, std::abs(d.patch(li)(i)));
      });
  }
  return r;
}

void expect_like_interior(int R) {
  std::vector<double> hs;
  for (int x0 : {12, 0, 6}) {
    std::vector<double> ecf, ein;
    hs.clear();
    for (int s : {1, 2, 4}) {
      const DivResult r = divergence(strip(R, x0), s, tg);
      hs.push_back(1.0 / s);
      ecf.push_back(r.interface);
      ein.push_back(r.elsewhere);
      EXPECT_NEAR(r.sum, 0.0, 1e-13) << "x0 " << x0 << " scale " << s;
    }
    const double pcf = amr::testing::fitted_order(hs, ecf), pin = amr::testing::fitted_order(hs, ein);
    std::printf(
        "R=%d fine box at x0=%2d: max|D.u| interface %.3e %.3e %.3e (order %.2f), elsewhere %.3e %.3e %.3e "
        "(order %.2f)\n",
        R, x0, ecf[0], ecf[1], ecf[2], pcf, ein[0], ein[1], ein[2], pin);
    EXPECT_GT(pcf, 0.9) << "x0 " << x0;
    // Away from the interface the face-average divergence of this separable field vanishes exactly.
    EXPECT_LT(ein[2], 1e-11) << "x0 " << x0;
    (void)pin;
    // The first-order interface term is (H² − h²)/(8H)·|∂²u| ≈ 0.23 at H = 1/16 for R = 2: the bound
    // leaves room for it and nothing more.
    EXPECT_LT(ecf[0], 0.3) << "x0 " << x0;
  }
}

}  // namespace

TEST(CompositeDivergence, PeriodicSeamInterfaceLikeInteriorRatio2) { expect_like_interior(2); }
TEST(CompositeDivergence, PeriodicSeamInterfaceLikeInteriorRatio4) { expect_like_interior(4); }

TEST(CompositeDivergence, ConservativeAcrossPeriodicSeamWithRandomField) {
  std::mt19937 gen(11);
  std::uniform_real_distribution<double> un(-1, 1);
  for (int R : {2, 4})
    for (int x0 : {12, 0}) {
      const DivResult r = divergence(strip(R, x0), 1, [&](const auto&, int) { return un(gen); });
      std::printf("random field R=%d x0=%d: sum (D.u)V = %.3e\n", R, x0, r.sum);
      EXPECT_NEAR(r.sum, 0.0, 1e-13) << "R " << R << " x0 " << x0;
    }
}

// The Navier–Stokes step keeps max|D·u| as small with the fine box on the periodic seam as with the
// same box in the interior (the composite divergence after a step is the approximate projection's
// O(h) residual at the interface, docs/numerics.md §8.2).
TEST(INSHierarchy, PeriodicSeamInterfaceKeepsTheDivergenceOfTheInterior) {
  double div[3];
  int k = 0;
  for (int x0 : {12, 0, 6}) {
    Config<2> c = strip(2, x0);
    TGRun r = tg_setup(c, 1, AdvectionScheme::centered, 0.05);
    for (int s = 0; s < r.steps; ++s) r.ins->step(s * r.dt, r.dt);
    div[k++] = r.ins->max_divergence();
    std::printf("fine box at x0=%2d: %d steps, max|D.u| %.3e\n", x0, r.steps, div[k - 1]);
  }
  EXPECT_LT(div[0], 1.5 * div[2]);
  EXPECT_LT(div[1], 1.5 * div[2]);
  EXPECT_LT(div[2], 0.1);
}
