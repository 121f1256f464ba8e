// amr/Reduce.h: the lane-ordered sums against exact and long-double references, the lane order
// itself, and the maximum's exactness and NaN rule; LevelData's reductions built on them.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "amr/Geometry.h"
#include "amr/LevelData.h"
#include "amr/Reduce.h"

using namespace valveflow::amr;

namespace {

std::vector<double> random_values(std::size_t n, unsigned seed) {
  std::mt19937_64 g(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x(n);
  for (double& v : x) v = u(g) * std::pow(10.0, 3 * u(g));
  return x;
}

}  // namespace

TEST(Reduce, SumsOfIntegersAreExactForEveryLengthAndTail) {
  // Integer values below 2^53 add without rounding in any order: every n (all tails of the 8 lanes).
  for (std::size_t n = 0; n <= 37; ++n) {
    std::vector<double> x(n);
    double exact = 0, exact2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = static_cast<double>((i * 7919) % 101) - 50.0;
      exact += x[i];
      exact2 += x[i] * x[i];
    }
    EXPECT_EQ(sum(x.data(), n), exact) << "n = " << n;
    EXPECT_EQ(sum_squares(x.data(), n), exact2) << "n = " << n;
  }
}

TEST(Reduce, SumsMatchALongDoubleReferenceToRoundOff) {
  const auto x = random_values(100003, 7);
  long double s = 0, s2 = 0, abs_sum = 0;
  for (double v : x) {
    s += v;
    s2 += static_cast<long double>(v) * v;
    abs_sum += std::abs(v);
  }
  // Recursive summation's bound: (n/8 + 3) ε Σ|x| for eight lanes combined pairwise.
  const double bound = (100003.0 / 8 + 3) * std::numeric_limits<double>::epsilon();
  EXPECT_LE(std::abs(sum(x.data(), x.size()) - static_cast<double>(s)), bound * static_cast<double>(abs_sum));
  EXPECT_LE(std::abs(sum_squares(x.data(), x.size()) - static_cast<double>(s2)),
            bound * static_cast<double>(s2));
}

TEST(Reduce, DotIsExactOnIntegersAndMatchesALongDoubleReference) {
  for (std::size_t n = 0; n <= 37; ++n) {
    std::vector<double> x(n), y(n);
    double exact = 0;
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = static_cast<double>((i * 7919) % 101) - 50.0;
      y[i] = static_cast<double>((i * 104729) % 31) - 15.0;
      exact += x[i] * y[i];
    }
    EXPECT_EQ(dot(x.data(), y.data(), n), exact) << "n = " << n;
  }
  const auto x = random_values(100003, 7), y = random_values(100003, 8);
  long double s = 0, abs_sum = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    s += static_cast<long double>(x[i]) * y[i];
    abs_sum += std::abs(static_cast<long double>(x[i]) * y[i]);
  }
  const double bound = (100003.0 / 8 + 4) * std::numeric_limits<double>::epsilon();
  EXPECT_LE(std::abs(dot(x.data(), y.data(), x.size()) - static_cast<double>(s)),
            bound * static_cast<double>(abs_sum));
  EXPECT_NE(dot(x.data(), y.data(), x.size()), 0.0);
}

TEST(Reduce, ElementKGoesToLaneKMod8) {
  // Above 2^53 doubles are 2 apart, so 2^53 + 1 rounds back to 2^53 (ties to even). Left to right,
  // {2^53, 0, 1, 1} loses both ones; in lanes 0–3 the ones meet each other first: 2^53 + 2.
  const double big = 9007199254740992.0;  // 2^53
  const std::vector<double> x = {big, 0.0, 1.0, 1.0};
  EXPECT_EQ((big + 1.0) + 1.0, big);
  EXPECT_EQ(sum(x.data(), x.size()), big + 2.0);
  // Each run given to a LaneSum starts again at lane 0: the second run's one joins lane 0's 2^53.
  LaneSum split;
  split.add(x.data(), 3);
  split.add(x.data() + 3, 1);
  EXPECT_EQ(split.total(), big);
}

TEST(Reduce, MaxAbsIsExactAndSkipsNaN) {
  auto x = random_values(1001, 11);
  double m = 0;
  for (double v : x) m = std::max(m, std::abs(v));
  EXPECT_EQ(max_abs(x.data(), x.size()), m);
  for (std::size_t n = 0; n <= 17; ++n) {
    double mn = 0;
    for (std::size_t i = 0; i < n; ++i) mn = std::max(mn, std::abs(x[i]));
    EXPECT_EQ(max_abs(x.data(), n), mn) << "n = " << n;
  }
  x[500] = -1e300;
  x[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(max_abs(x.data(), x.size()), 1e300);
  EXPECT_EQ(max_abs(x.data(), 0, 2.5), 2.5);  // the running maximum passed in
}

TEST(Reduce, LevelDataSumAndMaxAbsOverBoxesWithShortRows) {
  // Boxes of 3 × 5 cells (rows shorter than the lanes) and one of 20 × 2: integer values, exact.
  BoxList<2> boxes;
  boxes.push_back(Box<2>({0, 0}, {2, 4}));
  boxes.push_back(Box<2>({3, 0}, {22, 1}));
  const Layout<2> layout(boxes);
  LevelData<2> f(layout, Owners(layout.size(), 0), 2, 1);
  double exact = 0, emax = 0;
  for (int li = 0; li < f.num_local(); ++li) {
    auto& p = f.patch(li);
    p.fill(1e9);  // ghosts must not count
    for_each_cell(p.box(), [&](const IntVect<2>& i) {
      const double v = static_cast<double>(3 * i[0] - 7 * i[1] + 1);
      p(i, 1) = v;
      p(i, 0) = 0;
      exact += v;
      emax = std::max(emax, std::abs(v));
    });
  }
  EXPECT_EQ(f.sum(1), exact);
  EXPECT_EQ(f.max_abs(1), emax);
  EXPECT_EQ(f.sum(0), 0.0);
}

TEST(Reduce, LevelDataSumSquaresIsTheSumOfTheSquaredField) {
  BoxList<2> boxes;
  boxes.push_back(Box<2>({0, 0}, {2, 4}));
  boxes.push_back(Box<2>({3, 0}, {22, 1}));
  const Layout<2> layout(boxes);
  LevelData<2> f(layout, Owners(layout.size(), 0), 1, 1), sq(layout, Owners(layout.size(), 0), 1, 0);
  f.fill(1e9);  // ghosts must not count
  for (int li = 0; li < f.num_local(); ++li)
    for_each_cell(f.patch(li).box(), [&](const IntVect<2>& i) {
      const double v = 0.1 * (3 * i[0] - 7 * i[1] + 1);
      f.patch(li)(i) = v;
      sq.patch(li)(i) = v * v;
    });
  EXPECT_EQ(f.sum_squares(0), sq.sum(0));  // the same lanes over the same squares
  EXPECT_GT(f.sum_squares(0), 0.0);
}
