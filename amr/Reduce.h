// Reductions of contiguous runs of doubles in a fixed order: eight interleaved partial results
// (element k of a run goes to lane k mod 8), combined pairwise at the end. The order depends only on
// the runs given, so a reduction made box by box in box order is the same on every rank count, and
// the eight lanes are independent chains: one add per element at the adder's throughput, where a
// single accumulator waits the add's latency for each element (and cannot be vectorized without
// reassociation). Sums differ from the single-accumulator order at round-off; the maximum is exact in
// any order.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace valveflow::amr {

class LaneSum {
 public:
  static constexpr int kLanes = 8;
  // Adds x[0..n) (or their squares).
  void add(const double* x, std::size_t n) {
    std::size_t i = 0;
    for (; i + kLanes <= n; i += kLanes)
      for (int k = 0; k < kLanes; ++k) a_[k] += x[i + k];
    for (int k = 0; i < n; ++i, ++k) a_[k] += x[i];
  }
  void add_squares(const double* x, std::size_t n) { add_products(x, x, n); }
  // Adds x[i] y[i], i = 0..n.
  void add_products(const double* x, const double* y, std::size_t n) {
    std::size_t i = 0;
    for (; i + kLanes <= n; i += kLanes)
      for (int k = 0; k < kLanes; ++k) a_[k] += x[i + k] * y[i + k];
    for (int k = 0; i < n; ++i, ++k) a_[k] += x[i] * y[i];
  }
  double total() const { return ((a_[0] + a_[1]) + (a_[2] + a_[3])) + ((a_[4] + a_[5]) + (a_[6] + a_[7])); }

 private:
  double a_[kLanes] = {};
};

inline double sum(const double* x, std::size_t n) {
  LaneSum s;
  s.add(x, n);
  return s.total();
}

inline double sum_squares(const double* x, std::size_t n) {
  LaneSum s;
  s.add_squares(x, n);
  return s.total();
}

inline double dot(const double* x, const double* y, std::size_t n) {
  LaneSum s;
  s.add_products(x, y, n);
  return s.total();
}

// max |x_i| (0 for n = 0); NaNs are skipped, as std::max(m, NaN) keeps m.
inline double max_abs(const double* x, std::size_t n, double m = 0) {
  double a[LaneSum::kLanes];
  std::fill(a, a + LaneSum::kLanes, m);
  std::size_t i = 0;
  for (; i + LaneSum::kLanes <= n; i += LaneSum::kLanes)
    for (int k = 0; k < LaneSum::kLanes; ++k) a[k] = std::max(a[k], std::abs(x[i + k]));
  for (; i < n; ++i) a[0] = std::max(a[0], std::abs(x[i]));
  return *std::max_element(a, a + LaneSum::kLanes);
}

}  // namespace valveflow::amr
