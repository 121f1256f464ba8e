// Edge values and traced face states of PPM and xsPPM7 (docs/numerics.md §7): polynomial reproduction where
// no limiting occurs, and bounded edge values and face states on monotone data with jumps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "fluid/Ppm.h"

using namespace valveflow::fluid;

namespace {
// Cell averages over [x0 + j h, x0 + (j+1) h] of p(x) = Σ c_k x^k, from the antiderivative.
std::vector<double> averages(const std::vector<double>& c, double x0, double h, int n) {
  auto P = [&](double x) {
    double s = 0;
    for (std::size_t k = 0; k < c.size(); ++k) s += c[k] * std::pow(x, k + 1) / (k + 1);
    return s;
  };
  std::vector<double> a(n);
  for (int j = 0; j < n; ++j) a[j] = (P(x0 + (j + 1) * h) - P(x0 + j * h)) / h;
  return a;
}
double value(const std::vector<double>& c, double x) {
  double s = 0;
  for (std::size_t k = 0; k < c.size(); ++k) s += c[k] * std::pow(x, k);
  return s;
}

// Largest edge error over the interior cells (stencil i−3..i+3) of a monotone polynomial of degree deg.
template <typename Edges>
double max_edge_error(Edges edges, int deg, std::ptrdiff_t stride) {
  // Increasing on [0, 1] with every cell's parabola monotone, so the limiters leave it alone.
  const std::vector<double> all{1.0, 1.0, 0.3, 0.1, -0.05, 0.02, 0.01, 0.004};
  const std::vector<double> c(all.begin(), all.begin() + deg + 1);
  const int n = 16;
  const double h = 1.0 / n;
  const auto a = averages(c, 0.0, h, n);
  // Store with a stride to check that the kernels honour it.
  std::vector<double> line(n * stride, -1e300);
  for (int j = 0; j < n; ++j) line[j * stride] = a[j];
  double err = 0;
  for (int j = 3; j < n - 3; ++j) {
    const EdgeValues e = edges(&line[j * stride], stride);
    err = std::max({err, std::abs(e.left - value(c, j * h)), std::abs(e.right - value(c, (j + 1) * h))});
  }
  return err;
}
}  // namespace

TEST(Ppm, XsPpm7ReproducesPolynomialsUpToDegree6) {
  for (int deg = 0; deg <= 6; ++deg)
    EXPECT_LT(max_edge_error([](const double* a, std::ptrdiff_t s) { return xsppm7_edges(a, s); }, deg, 3),
              1e-13)
        << "degree " << deg;
  // Degree 7 is not reproduced: the test sees the order of the formula.
  EXPECT_GT(max_edge_error([](const double* a, std::ptrdiff_t s) { return xsppm7_edges(a, s); }, 7, 3),
            1e-12);
}

TEST(Ppm, SeventhOrderFormulaIsExactForDegree6) {
  EXPECT_LT(
      max_edge_error([](const double* a, std::ptrdiff_t s) { return ppm7_unlimited_edges(a, s); }, 6, 1),
      1e-13);
}

TEST(Ppm, ClassicPpmReproducesCubicsButNotQuartics) {
  auto ppm = [](const double* a, std::ptrdiff_t s) { return ppm_edges(a, s); };
  for (int deg = 0; deg <= 3; ++deg) EXPECT_LT(max_edge_error(ppm, deg, 2), 1e-13) << "degree " << deg;
  EXPECT_GT(max_edge_error(ppm, 4, 2), 1e-9);
}

TEST(Ppm, WenoEdgeIsFifthOrderOnSmoothData) {
  // Error at a face of sin over refinements: the fitted order is ≥ 4.5 (fifth order where smooth).
  double prev = 0, order = 0;
  for (int n : {16, 32, 64}) {
    const double h = 1.0 / n;
    std::vector<double> a(n);
    for (int j = 0; j < n; ++j)
      a[j] = (std::cos(2 * (j * h) + 0.3) - std::cos(2 * ((j + 1) * h) + 0.3)) / (2 * h);
    const int j = n / 2;
    const double err = std::abs(weno5_edge(&a[j], 1) - std::sin(2 * ((j + 1) * h) + 0.3));
    if (prev > 0) order = std::log2(prev / err);
    prev = err;
  }
  EXPECT_GT(order, 4.5);
}

TEST(Ppm, MonotoneDataGivesMonotoneEdgesAndFaceStates) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> step(0.0, 1.0);
  std::vector<double> a_ppm(200);
  double v = 0;
  for (std::size_t j = 0; j < a_ppm.size(); ++j) {
    // Smooth stretches, flat stretches and jumps.
    const double r = step(gen);
    v += (j % 40 < 10) ? 0.0 : (r < 0.1 ? 5.0 * r * 10 : 0.05 * r);
    a_ppm[j] = v;
  }
  // Stairs of unequal steps (square waves, the case xsPPM7 must keep bounded): its median hybrid is
  // not bounded on all monotone data (steep ramps next to smooth stretches), PPM is.
  std::vector<double> stairs(200);
  for (std::size_t j = 1; j < stairs.size(); ++j)
    stairs[j] = stairs[j - 1] + (j % 9 == 0 ? 1.0 + 0.3 * (j / 9 % 3) : 0.0);
  int checked = 0;
  for (auto scheme : {0, 1})
    for (std::size_t j = 3; j + 3 < a_ppm.size(); ++j) {
      const std::vector<double>& a = scheme ? stairs : a_ppm;
      const EdgeValues e = scheme ? xsppm7_edges(&a[j], 1) : ppm_edges(&a[j], 1);
      // Each edge value lies between the two cells it separates, and the cell's parabola is monotone.
      ASSERT_LE(a[j - 1], e.left + 1e-12) << j;
      ASSERT_LE(e.left, a[j] + 1e-12) << j;
      ASSERT_LE(a[j], e.right + 1e-12) << j;
      ASSERT_LE(e.right, a[j + 1] + 1e-12) << j;
      for (double nu : {-1.0, -0.5, -0.1, 0.0, 0.3, 0.7, 1.0}) {
        const TracedStates t = trace_parabola(a[j], e, nu);
        ASSERT_LE(e.left, t.lo + 1e-12) << j << " nu " << nu;
        ASSERT_LE(t.lo, a[j] + 1e-12) << j << " nu " << nu;
        ASSERT_LE(a[j], t.hi + 1e-12) << j << " nu " << nu;
        ASSERT_LE(t.hi, e.right + 1e-12) << j << " nu " << nu;
        ++checked;
      }
    }
  EXPECT_GT(checked, 1000);
}

TEST(Ppm, TracedStatesOfALinearProfileAreExactCharacteristics) {
  // a(x) = x with unit cells: the state at t^{n+½} on face i+½ is the value at x_{i+½} − ν/2.
  const double a[5] = {-2.0, -1.0, 0.0, 1.0, 2.0};
  const EdgeValues e = ppm_edges(a + 2, 1);
  for (double nu : {0.0, 0.25, 0.5, 1.0}) {
    EXPECT_NEAR(trace_parabola(0.0, e, nu).hi, 0.5 - nu / 2, 1e-15);
    EXPECT_NEAR(trace_parabola(0.0, e, -nu).lo, -0.5 + nu / 2, 1e-15);
  }
}

TEST(Ppm, UpwindPicksTheStateFromUpstream) {
  EXPECT_EQ(upwind(1.0, 2.0, 0.5), 1.0);
  EXPECT_EQ(upwind(1.0, 2.0, -0.5), 2.0);
  EXPECT_EQ(upwind(1.0, 2.0, 0.0), 1.5);
}

// The stencil of the lid cavity cell whose edge flipped between branches (Re 400, 32², CFL 0.8: u along
// x three cells below the lid and three from the downstream wall, the last value the wall's ghost). As
// a_{i−1} sweeps through the value where a_L⁽⁷⁾ starts to overshoot it, the edge values must change by
// O(the step of the sweep): the hybrid of §7.2 steps 4–6 alone jumped by 0.02 there.
TEST(Ppm, XsPpm7EdgesAreContinuousWhereTheSeventhOrderValuesStartToBeLimited) {
  std::vector<double> a{0.348241, 0.313447, 0.0, 0.185605, -0.002065, 0.007619, -0.007619};
  const double step = 1e-7;
  int accepted = 0, limited = 0;
  double largest = 0;
  EdgeValues prev{};
  for (int k = 0; k <= 20000; ++k) {
    a[2] = 0.2375 + k * step;
    const EdgeValues e = xsppm7_edges(&a[3], 1);
    const EdgeValues e7 = ppm7_unlimited_edges(&a[3], 1);
    (e.left == e7.left && e.right == e7.right ? accepted : limited)++;
    if (k > 0) largest = std::max({largest, std::abs(e.left - prev.left), std::abs(e.right - prev.right)});
    prev = e;
  }
  EXPECT_GT(accepted, 100);
  EXPECT_GT(limited, 100);
  EXPECT_LT(largest, 20 * step);
}

// xsPPM7 as §7.2 states it, taking its branches (the form of fluid/Ppm.h before its limiter computed
// every branch and selected): the reference of the branch-free kernels' bits.
EdgeValues xsppm7_branching(const double* a, std::ptrdiff_t s) {
  const auto slope = [&](const double* b) {
    const double dl = b[0] - b[-s], dr = b[s] - b[0], dc = 0.5 * (b[s] - b[-s]);
    if (dl * dr <= 0) return 0.0;
    return std::copysign(std::min({std::abs(dc), 2 * std::abs(dl), 2 * std::abs(dr)}), dc);
  };
  const auto mono = [&](EdgeValues e) {
    const double c = a[0];
    const double l = median(c, e.left, a[-s]);
    const double r = median(c, e.right, a[s]);
    return EdgeValues{median(c, l, 3 * c - 2 * r), median(c, r, 3 * c - 2 * l)};
  };
  const EdgeValues e7 = ppm7_unlimited_edges(a, s);
  EdgeValues m = mono(e7);
  if (m.left == e7.left && m.right == e7.right) return e7;
  const double bound =
      xsppm7_departure_bound * std::max(std::abs(m.left - e7.left), std::abs(m.right - e7.right));
  const double c = a[0];
  EdgeValues w{weno5_edge(a, -s), weno5_edge(a, s)};
  if (m.left == c || m.right == c) {
    w = {median(c, w.left, e7.left), median(c, w.right, e7.right)};
    m = mono(w);
  } else {
    const double dm = slope(a - s), d0 = slope(a), dp = slope(a + s);
    const EdgeValues e4{0.5 * (a[-s] + a[0]) - (d0 - dm) / 6, 0.5 * (a[0] + a[s]) - (dp - d0) / 6};
    m = mono({median(e4.left, w.left, e7.left), median(e4.right, w.right, e7.right)});
  }
  const double left = median(w.left, m.left, e7.left), right = median(w.right, m.right, e7.right);
  return {median(e7.left - bound, left, e7.left + bound), median(e7.right - bound, right, e7.right + bound)};
}

TEST(Ppm, XsPpm7RowKernelEqualsTheCellByCellEdgesToTheBit) {
  // A 2D array of 40 × 12 cells, x fastest, of smooth waves, extrema, jumps and plateaus: the row
  // kernel along x (stride 1) and along y (stride 40) gives the bits of xsppm7_edges in every cell,
  // with both the seventh-order and the limited branches taken.
  const int nx = 40, ny = 12;
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> noise(-1.0, 1.0);
  std::vector<double> a(nx * ny);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      double v = std::sin(0.4 * i + 0.9 * j) + 0.3 * std::cos(1.7 * i * j * 0.1);
      if (i > 17 && i < 23) v += 2.0;                  // a step up and down along x
      if (j == 6) v = 0.5;                             // a plateau along y
      if ((i * 7 + j * 3) % 29 == 0) v += noise(gen);  // isolated spikes
      a[j * nx + i] = v;
    }
  int limited = 0, extrema = 0, total = 0;
  for (const std::ptrdiff_t s : {std::ptrdiff_t{1}, std::ptrdiff_t{nx}}) {
    const int ilo = s == 1 ? 3 : 0, ihi = s == 1 ? nx - 3 : nx;  // the row's cells with a full stencil
    const int jlo = s == 1 ? 0 : 3, jhi = s == 1 ? ny : ny - 3;
    for (int j = jlo; j < jhi; ++j) {
      const int n = ihi - ilo;
      std::vector<double> left(n), right(n);
      std::vector<double> fails(n);
      const double* row = &a[j * nx + ilo];
      xsppm7_edges_row(row, s, n, left.data(), right.data(), fails.data());
      for (int i = 0; i < n; ++i) {
        const EdgeValues e = xsppm7_edges(row + i, s), e7 = ppm7_unlimited_edges(row + i, s);
        const EdgeValues ref = xsppm7_branching(row + i, s);
        EXPECT_EQ(left[i], e.left) << "stride " << s << " row " << j << " cell " << i;
        EXPECT_EQ(right[i], e.right) << "stride " << s << " row " << j << " cell " << i;
        EXPECT_EQ(e.left, ref.left) << "stride " << s << " row " << j << " cell " << i;
        EXPECT_EQ(e.right, ref.right) << "stride " << s << " row " << j << " cell " << i;
        const double c = row[i];
        const EdgeValues m = monotonize(row + i, s, e7);
        const bool lim = e.left != e7.left || e.right != e7.right;
        limited += lim;
        extrema += lim && (m.left == c || m.right == c);
        ++total;
      }
    }
  }
  EXPECT_GT(limited, total / 20);
  EXPECT_LT(limited, total);
  // Both branches of the limiter, steps 4 and 5, were taken.
  EXPECT_GT(extrema, 5);
  EXPECT_GT(limited - extrema, 5);
}
