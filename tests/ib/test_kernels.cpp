// The regularized delta functions (ib/Kernel.h; paper §2.3, docs/numerics.md §4): the discrete moment
// conditions (2.22), (2.23) and the sum of squares (2.24) to 1e-12 for points sweeping a periodic axis;
// the boundary-modified Peskin kernel (2.25)–(2.37) for points sweeping a walled axis from one end to the
// other — the moments everywhere, the sum of squares where the paper says it holds and not below —
// continuous where the formula switches (A = 3/2 and A = 2 − √2/2); the tabulated values; and the
// refusal of a point whose support leaves a walled axis for kernels without a modification.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "amr/Error.h"
#include "ib/Kernel.h"

using namespace valveflow;
using namespace valveflow::ib;

namespace {

struct Moments {
  double sum = 0, even = 0, odd = 0, m1 = 0, m2 = 0, sq = 0;
};

// The moments of the weights of the point ξ (in meshwidths from the axis start) on an axis of n cells.
template <class K>
Moments moments(double xi, int n, bool periodic) {
  const AxisWeights<K> a = axis_weights<K>(xi, 0.0, 1.0, n, periodic);
  Moments m;
  for (int k = 0; k < K::support; ++k) {
    const int i = a.first + k;
    const double w = a.w[k], r = i + 0.5 - xi;
    m.sum += w;
    ((i % 2 + 2) % 2 == 0 ? m.even : m.odd) += w;
    m.m1 += r * w;
    m.m2 += r * r * w;
    m.sq += w * w;
  }
  return m;
}

// Points sweeping [lo, hi] in meshwidths: 2000 steps plus the points where formulas switch.
std::vector<double> sweep(double lo, double hi) {
  std::vector<double> x;
  for (int k = 0; k <= 2000; ++k) x.push_back(lo + (hi - lo) * k / 2000.0);
  for (double s : {0.5, 1.0, 1.5, 2.0 - std::sqrt(2.0) / 2, 2.0})
    for (double e : {-1e-9, 0.0, 1e-9})
      if (s + e >= lo && s + e <= hi) x.push_back(s + e);
  return x;
}

template <class K>
void expect_interior(double sq, bool even_odd) {
  for (double xi : sweep(8, 9)) {
    const Moments m = moments<K>(xi, 32, true);
    EXPECT_NEAR(m.sum, 1, 1e-12) << K::name << " at " << xi;
    EXPECT_NEAR(m.m1, 0, 1e-12) << K::name << " at " << xi;
    if (even_odd) {
      EXPECT_NEAR(m.even, 0.5, 1e-12) << K::name << " at " << xi;
      EXPECT_NEAR(m.odd, 0.5, 1e-12) << K::name << " at " << xi;
    }
    if (sq > 0) {
      EXPECT_NEAR(m.sq, sq, 1e-12) << K::name << " at " << xi;
    }
  }
}

}  // namespace

TEST(Kernels, InteriorMomentsAndSumOfSquares) {
  expect_interior<Peskin4>(3.0 / 8, true);  // (2.22)–(2.24), C = 3/8
  expect_interior<Roma3>(0.5, false);       // Σφ² = ½
  // Σφ² constant: 0.32577761539 (docs/numerics.md §4), checked to 9 digits; constant to 1e-12 around it.
  const double c6 = moments<BaoKayePeskin6>(8.0, 32, true).sq;
  EXPECT_NEAR(c6, 0.325777615, 5e-10);
  expect_interior<BaoKayePeskin6>(c6, true);
  expect_interior<PiecewiseLinear>(0, false);  // Σφ = 1, first moment 0
  // Bao–Kaye–Peskin: second moment K, third zero.
  for (double xi : sweep(8, 9)) {
    const auto a = axis_weights<BaoKayePeskin6>(xi, 0.0, 1.0, 32, true);
    double m2 = 0, m3 = 0;
    for (int k = 0; k < 6; ++k) {
      const double r = a.first + k + 0.5 - xi;
      m2 += r * r * a.w[k];
      m3 += r * r * r * a.w[k];
    }
    EXPECT_NEAR(m2, BaoKayePeskin6::K, 1e-12) << xi;
    EXPECT_NEAR(m3, 0, 1e-12) << xi;
  }
}

TEST(Kernels, TabulatedValues) {
  EXPECT_DOUBLE_EQ(Peskin4::phi(0), 0.5);
  EXPECT_DOUBLE_EQ(Peskin4::phi(1), 0.25);
  EXPECT_DOUBLE_EQ(Peskin4::phi(2), 0.0);
  EXPECT_NEAR(Roma3::phi(0), 2.0 / 3, 1e-15);
  EXPECT_NEAR(Roma3::phi(1.5), 0, 1e-15);
  EXPECT_NEAR(BaoKayePeskin6::phi(0), 0.446481, 1e-6);
  EXPECT_NEAR(BaoKayePeskin6::phi(1), 0.25, 1e-12);
  EXPECT_NEAR(BaoKayePeskin6::phi(2), 0.026759, 1e-6);
  EXPECT_NEAR(BaoKayePeskin6::phi(3), 0, 1e-15);
  EXPECT_NEAR(BaoKayePeskin6::K, 0.7140750929766, 1e-12);
  // The boundary weights at the wall, (2.34)–(2.37) with A = 0, and IBAMR's one-sided IB4 there.
  const auto b0 = boundary_weights_4(0.0);
  EXPECT_NEAR(b0[0], 0.75, 1e-15);
  EXPECT_NEAR(b0[1], 0.75, 1e-15);
  EXPECT_NEAR(b0[2], -0.25, 1e-15);
  EXPECT_NEAR(b0[3], -0.25, 1e-15);
}

TEST(Kernels, BoundaryModifiedPeskin4AlongAWalledAxis) {
  // 16 cells, points from one wall to the other: the four cells nearest a wall within 3/2 of it.
  const int n = 16;
  const double switch_sq = 2 - std::sqrt(2.0) / 2;  // (2.33): the sum of squares holds from here on
  for (double xi : sweep(0, n)) {
    const Moments m = moments<Peskin4>(xi, n, false);
    EXPECT_NEAR(m.sum, 1, 1e-12) << xi;
    EXPECT_NEAR(m.even, 0.5, 1e-12) << xi;  // (2.25)
    EXPECT_NEAR(m.odd, 0.5, 1e-12) << xi;
    EXPECT_NEAR(m.m1, 0, 1e-12) << xi;  // (2.27)
    const double A = std::min(xi, n - xi);
    if (A >= switch_sq + 1e-12) {
      EXPECT_NEAR(m.sq, 3.0 / 8, 1e-12) << xi;  // (2.31)
    } else if (A < switch_sq - 1e-6) {
      // (2.34)–(2.37): the smallest sum of squares the moment conditions allow, above 3/8.
      const double w = (3 - A) / 4, v = (A - 1) / 4;
      EXPECT_NEAR(m.sq, 2 * w * w + 2 * v * v, 1e-12) << xi;
      EXPECT_GT(m.sq, 3.0 / 8 + 1e-9) << xi;
    }
    // Every weight on a cell of the axis.
    const auto a = axis_weights<Peskin4>(xi, 0.0, 1.0, n, false);
    EXPECT_GE(a.first, 0) << xi;
    EXPECT_LE(a.first + 4, n) << xi;
  }
}

TEST(Kernels, BoundaryModificationIsContinuousWhereItsFormulaSwitches) {
  const int n = 16;
  // On the cell grid: the weight of each cell as a function of the point, compared on both sides.
  auto weight_at = [&](double xi, int cell) {
    const auto a = axis_weights<Peskin4>(xi, 0.0, 1.0, n, false);
    const int k = cell - a.first;
    return k >= 0 && k < 4 ? a.w[k] : 0.0;
  };
  for (double s : {1.5, 2 - std::sqrt(2.0) / 2, n - 1.5, n - (2 - std::sqrt(2.0) / 2)})
    for (int cell = 0; cell < n; ++cell) {
      const double below = weight_at(s - 1e-10, cell), above = weight_at(s + 1e-10, cell);
      EXPECT_NEAR(below, above, 1e-4) << "switch at " << s << ", cell " << cell;  // √ of 1e-10 at worst
    }
  // And the mirrored weights near the upper wall are the lower ones reversed.
  for (double A : {0.0, 0.3, 0.9, 1.2, 1.4999}) {
    const auto lo = axis_weights<Peskin4>(A, 0.0, 1.0, n, false);
    const auto hi = axis_weights<Peskin4>(n - A, 0.0, 1.0, n, false);
    EXPECT_EQ(lo.first, 0);
    EXPECT_EQ(hi.first, n - 4);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(lo.w[k], hi.w[3 - k], 1e-14) << A;
  }
}

TEST(Kernels, PeriodicAxesWrapAndWalledAxesRefuseKernelsWithoutAModification) {
  // A periodic point near 0 has cells at −2 … 1 (wrapped by the caller) and the interior moments.
  const auto p = axis_weights<Peskin4>(0.2, 0.0, 1.0, 16, true);
  EXPECT_EQ(p.first, -2);
  const Moments m = moments<Peskin4>(0.2, 16, true);
  EXPECT_NEAR(m.sq, 3.0 / 8, 1e-12);
  // Roma3 is fine a meshwidth and a half from a wall, refused closer; any kernel outside the axis.
  EXPECT_NO_THROW(axis_weights<Roma3>(1.5, 0.0, 1.0, 16, false));
  EXPECT_THROW(axis_weights<Roma3>(0.7, 0.0, 1.0, 16, false), Error);
  EXPECT_THROW(axis_weights<BaoKayePeskin6>(2.0, 0.0, 1.0, 16, false), Error);
  EXPECT_THROW(axis_weights<Peskin4>(-0.01, 0.0, 1.0, 16, false), Error);
  EXPECT_THROW(axis_weights<Peskin4>(16.01, 0.0, 1.0, 16, false), Error);
  // Physical units: the same weights for X = lo + ξh.
  const auto u = axis_weights<Peskin4>(0.3 + 0.7 * 0.05, 0.3, 0.05, 20, false);
  const auto v = axis_weights<Peskin4>(0.7, 0.0, 1.0, 20, false);
  EXPECT_EQ(u.first, v.first);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(u.w[k], v.w[k], 1e-12);
}
