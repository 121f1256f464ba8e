// Edge values and time-centred face states of the piecewise parabolic method on one strided line of
// cell averages: classic PPM (Colella & Woodward 1984; docs/numerics.md §7.1) and xsPPM7 (Rider, Greenough &
// Kamm 2007, as in Griffith's IBAMR; docs/numerics.md §7.2). Every kernel takes `a`, a pointer to the cell
// average a_i, and `s`, the distance between neighbouring cells, so a[k * s] is a_{i+k}. No allocation,
// no branches beyond the limiter's own.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace valveflow::fluid {

// a_L at face i−½ and a_R at face i+½ of cell i.
struct EdgeValues {
  double left;
  double right;
};

// Median of three, exact (it returns one of its arguments); equals a + minmod(b − a, c − a).
inline double median(double a, double b, double c) {
  return std::max(std::min(a, b), std::min(std::max(a, b), c));
}

// §7.1 step 3 in the median form: bound each edge value by the two cells it separates, then move the
// edge values so that the parabola has no extremum inside the cell (it is flat at a local extremum).
// (c = a_i, am = a_{i−1}, ap = a_{i+1}.)
inline EdgeValues monotonize(double c, double am, double ap, EdgeValues e) {
  const double l = median(c, e.left, am);
  const double r = median(c, e.right, ap);
  return {median(c, l, 3 * c - 2 * r), median(c, r, 3 * c - 2 * l)};
}
inline EdgeValues monotonize(const double* a, std::ptrdiff_t s, EdgeValues e) {
  return monotonize(a[0], a[-s], a[s], e);
}

// §7.1 step 1: slope limited by twice the one-sided differences, zero at an extremum.
// (m = a_{i−1}, c = a_i, p = a_{i+1}.) Both values computed, then selected, so that loops vectorize.
inline double ppm_limited_slope(double m, double c, double p) {
  const double dl = c - m, dr = p - c, dc = 0.5 * (p - m);
  const double limited =
      std::copysign(std::min(std::min(std::abs(dc), 2 * std::abs(dl)), 2 * std::abs(dr)), dc);
  return dl * dr <= 0 ? 0.0 : limited;
}
inline double ppm_limited_slope(const double* a, std::ptrdiff_t s) {
  return ppm_limited_slope(a[-s], a[0], a[s]);
}

// §7.1 step 2: the fourth-order edge values of PPM from limited slopes (unlimited they are
// 7/12 (a_i + a_{i+1}) − 1/12 (a_{i−1} + a_{i+2}), exact for cubics). (m2 … p2 = a_{i−2} … a_{i+2}.)
inline EdgeValues ppm4_edges(double m2, double m1, double c, double p1, double p2) {
  const double dm = ppm_limited_slope(m2, m1, c), d0 = ppm_limited_slope(m1, c, p1),
               dp = ppm_limited_slope(c, p1, p2);
  return {0.5 * (m1 + c) - (d0 - dm) / 6, 0.5 * (c + p1) - (dp - d0) / 6};
}
inline EdgeValues ppm4_edges(const double* a, std::ptrdiff_t s) {
  return ppm4_edges(a[-2 * s], a[-s], a[0], a[s], a[2 * s]);
}

// Classic PPM edge values: fourth-order values, then monotonized (§7.1 steps 1–3). Stencil i−2 … i+2.
inline EdgeValues ppm_edges(const double* a, std::ptrdiff_t s) { return monotonize(a, s, ppm4_edges(a, s)); }

// §7.2 step 1: seventh-order edge values from cells i−3 … i+3, exact for polynomials of degree 6.
inline EdgeValues ppm7_unlimited_edges(double m3, double m2, double m1, double c, double p1, double p2,
                                       double p3) {
  return {(4 * m3 - 38 * m2 + 214 * m1 + 319 * c - 101 * p1 + 25 * p2 - 3 * p3) / 420,
          (4 * p3 - 38 * p2 + 214 * p1 + 319 * c - 101 * m1 + 25 * m2 - 3 * m3) / 420};
}
inline EdgeValues ppm7_unlimited_edges(const double* a, std::ptrdiff_t s) {
  return ppm7_unlimited_edges(a[-3 * s], a[-2 * s], a[-s], a[0], a[s], a[2 * s], a[3 * s]);
}

// §7.2 step 3: WENO5 value at the face between a[0] and a[s] (Jiang & Shu 1996) with the mapped weights
// of Henrick, Aslam & Powers 2005, which restore fifth order at critical points.
// (m2 … p2 = a_{i−2} … a_{i+2}, the face between c and p1.)
[[gnu::always_inline]] inline double weno5_edge(double m2, double m1, double c, double p1, double p2) {
  const double f0 = (2 * m2 - 7 * m1 + 11 * c) / 6;
  const double f1 = (-m1 + 5 * c + 2 * p1) / 6;
  const double f2 = (2 * c + 5 * p1 - p2) / 6;
  auto sq = [](double x) { return x * x; };
  const double is0 = 13.0 / 12 * sq(c - 2 * m1 + m2) + 0.25 * sq(3 * c - 4 * m1 + m2);
  const double is1 = 13.0 / 12 * sq(p1 - 2 * c + m1) + 0.25 * sq(p1 - m1);
  const double is2 = 13.0 / 12 * sq(p2 - 2 * p1 + c) + 0.25 * sq(p2 - 4 * p1 + 3 * c);
  constexpr double w0 = 0.1, w1 = 0.6, w2 = 0.3, eps = 1e-40;
  double a0 = w0 / sq(is0 + eps), a1 = w1 / sq(is1 + eps), a2 = w2 / sq(is2 + eps);
  double sum = a0 + a1 + a2;
  a0 /= sum, a1 /= sum, a2 /= sum;
  auto henrick = [](double w, double wb) {
    return w * (wb + wb * wb - 3 * wb * w + w * w) / (wb * wb + w * (1 - 2 * wb));
  };
  a0 = henrick(a0, w0), a1 = henrick(a1, w1), a2 = henrick(a2, w2);
  sum = a0 + a1 + a2;
  return (a0 * f0 + a1 * f1 + a2 * f2) / sum;
}
inline double weno5_edge(const double* a, std::ptrdiff_t s) {
  return weno5_edge(a[-2 * s], a[-s], a[0], a[s], a[2 * s]);
}

// How far the hybrid of xsPPM7 may move an edge value from the seventh-order one, in units of the
// largest change monotonization makes to the seventh-order pair (see xsppm7_edges).
inline constexpr double xsppm7_departure_bound = 4.0;

// xsPPM7 edge values (§7.2 steps 1–6). Where the seventh-order values pass the PPM monotonicity test
// they are used unchanged; elsewhere the result is a median-based hybrid of the seventh-order, WENO5 and
// limited PPM values that keeps PPM's monotonicity at discontinuities without clipping smooth extrema as
// hard, kept within xsppm7_departure_bound × δ of the seventh-order values, δ the largest change the
// monotonization of step 2 makes to them. Stencil i−3 … i+3 (4 ghost cells with the tracing and
// transverse steps).
//
// The bound makes the edge values continuous across the switch of step 2, which IBAMR's xsPPM7 does
// not: where a⁽⁷⁾ only just fails the test (δ → 0) the hybrid of steps 4–6 can still differ from it by
// O(Δa) (step 5 starts from the fourth-order PPM values), so an edge value jumped by that much for an
// arbitrarily small change of the data. A steady state is a fixed point of the limited scheme; with
// the jump the lid cavity instead settled into a limit cycle, one cell's edge flipping between the two
// branches every other step (docs/verification.md § Lid-driven cavity). At discontinuities δ is a
// sizeable part of the jump and the bound leaves the hybrid as it is.
//
// Every branch is computed and the result selected (the same operations on the same operands as
// taking the branch), so that the row kernel's loop over the cells that fail step 2 vectorizes.
// (m3 … p3 = a_{i−3} … a_{i+3}.)
[[gnu::always_inline]] inline EdgeValues xsppm7_edges(double m3, double m2, double m1, double c, double p1,
                                                      double p2, double p3) {
  const EdgeValues e7 = ppm7_unlimited_edges(m3, m2, m1, c, p1, p2, p3);
  const EdgeValues m = monotonize(c, m1, p1, e7);
  const bool accepted = m.left == e7.left && m.right == e7.right;
  const double bound =
      xsppm7_departure_bound * std::max(std::abs(m.left - e7.left), std::abs(m.right - e7.right));
  const EdgeValues w{weno5_edge(p2, p1, c, m1, m2), weno5_edge(m2, m1, c, p1, p2)};
  // Step 4: an extremum (or a step next to one) — start from WENO5 bounded by a_i and the 7th-order value.
  const EdgeValues w4{median(c, w.left, e7.left), median(c, w.right, e7.right)};
  const EdgeValues m4 = monotonize(c, m1, p1, w4);
  // Step 5: monotone but steep — start from the limited PPM values pulled towards the high-order ones.
  const EdgeValues e4 = ppm4_edges(m2, m1, c, p1, p2);
  const EdgeValues m5 =
      monotonize(c, m1, p1, {median(e4.left, w.left, e7.left), median(e4.right, w.right, e7.right)});
  const bool extremum = m.left == c || m.right == c;
  const double wl = extremum ? w4.left : w.left, wr = extremum ? w4.right : w.right;
  const double ml = extremum ? m4.left : m5.left, mr = extremum ? m4.right : m5.right;
  // Step 6, then the bound.
  const double left = median(wl, ml, e7.left), right = median(wr, mr, e7.right);
  const double bl = median(e7.left - bound, left, e7.left + bound);
  const double br = median(e7.right - bound, right, e7.right + bound);
  return {accepted ? e7.left : bl, accepted ? e7.right : br};
}
inline EdgeValues xsppm7_edges(const double* a, std::ptrdiff_t s) {
  return xsppm7_edges(a[-3 * s], a[-2 * s], a[-s], a[0], a[s], a[2 * s], a[3 * s]);
}

// xsppm7_edges of k ≤ xsppm7_block cells whose stencils lie side by side: a_{i+q} of cell j at
// v[(q + 3) xsppm7_block + j].
inline constexpr int xsppm7_block = 32;
inline void xsppm7_edges_block(int k, const double* __restrict v, double* __restrict left,
                               double* __restrict right) {
  constexpr int B = xsppm7_block;
  for (int j = 0; j < k; ++j) {
    const EdgeValues e =
        xsppm7_edges(v[j], v[B + j], v[2 * B + j], v[3 * B + j], v[4 * B + j], v[5 * B + j], v[6 * B + j]);
    left[j] = e.left;
    right[j] = e.right;
  }
}

// xsppm7_edges of n cells that follow each other in memory (a row), the stride s along the axis of
// the edges: left[i], right[i] for the cell at a + i. The seventh-order pair and its monotonicity test
// run over the whole row first, in loops without branches that the compiler vectorizes; only the cells
// that fail the test go through the rest of the limiter. The same values, bit for bit, as
// xsppm7_edges cell by cell (the same operations on the same operands). `fails`: scratch of n entries.
inline void xsppm7_edges_row(const double* a, std::ptrdiff_t s, int n, double* __restrict left,
                             double* __restrict right, double* __restrict fails) {
  // ppm7_unlimited_edges and monotonize, written out over the row through one pointer per stencil
  // offset, so that every access is affine in i; the outputs alias nothing (or the compiler would
  // test each of them against the seven inputs, and does not vectorize with that many tests).
  const double *m3 = a - 3 * s, *m2 = a - 2 * s, *m1 = a - s, *p1 = a + s, *p2 = a + 2 * s, *p3 = a + 3 * s;
  for (int i = 0; i < n; ++i) {
    left[i] =
        (4 * m3[i] - 38 * m2[i] + 214 * m1[i] + 319 * a[i] - 101 * p1[i] + 25 * p2[i] - 3 * p3[i]) / 420;
    right[i] =
        (4 * p3[i] - 38 * p2[i] + 214 * p1[i] + 319 * a[i] - 101 * m1[i] + 25 * m2[i] - 3 * m3[i]) / 420;
  }
  for (int i = 0; i < n; ++i) {
    const double c = a[i];
    const double l = median(c, left[i], m1[i]);
    const double r = median(c, right[i], p1[i]);
    const double ml = median(c, l, 3 * c - 2 * r), mr = median(c, r, 3 * c - 2 * l);
    // Nonzero where monotonization moved an edge (or on NaN); a false alarm would only send a cell
    // through xsppm7_edges, which tests again.
    fails[i] = std::abs(ml - left[i]) + std::abs(mr - right[i]);
  }
  // The cells that failed, gathered in blocks (their stencils side by side), through the whole limiter
  // in a loop that vectorizes, and scattered back.
  constexpr int B = xsppm7_block;
  int at[B];
  double v[7 * B], bl[B], br[B];
  int k = 0;
  for (int i = 0; i < n; ++i)
    if (fails[i] != 0) {
      at[k] = i;
      v[k] = m3[i], v[B + k] = m2[i], v[2 * B + k] = m1[i], v[3 * B + k] = a[i];
      v[4 * B + k] = p1[i], v[5 * B + k] = p2[i], v[6 * B + k] = p3[i];
      if (++k == B) {
        xsppm7_edges_block(k, v, bl, br);
        for (int j = 0; j < k; ++j) left[at[j]] = bl[j], right[at[j]] = br[j];
        k = 0;
      }
    }
  if (k == 0) return;
  xsppm7_edges_block(k, v, bl, br);
  for (int j = 0; j < k; ++j) left[at[j]] = bl[j], right[at[j]] = br[j];
}

// Face states traced from cell i at t^{n+½} (§7.1 steps 4–5): `lo` at face i−½, `hi` at face i+½.
struct TracedStates {
  double lo;
  double hi;
};

// Averages the parabola a(ξ) = a_L + ξ(Δa + a₆(1 − ξ)) over the part of the cell that crosses a face
// during the step (ξ ∈ [1 − nu, 1] at i+½ for nu > 0); nu = u_i Δt / Δx is the cell-centred CFL number. Only
// the downwind face of the cell sees the time term (nu⁺ at i+½, nu⁻ at i−½): the state on the upwind face is
// the edge value, so no state leaves the range of the limited parabola even where the cell velocity and the
// face velocity disagree in sign (near stagnation points).
inline TracedStates trace_parabola(double a, EdgeValues e, double nu) {
  const double da = e.right - e.left;
  const double a6 = 6 * (a - 0.5 * (e.left + e.right));
  const double np = std::max(nu, 0.0), nm = std::min(nu, 0.0);
  return {e.left - 0.5 * nm * (da + (1 + 2.0 / 3.0 * nm) * a6),
          e.right - 0.5 * np * (da - (1 - 2.0 / 3.0 * np) * a6)};
}

// §7.1 step 6: the upwind choice between the state left of a face (traced from the cell below) and the
// state right of it, by the sign of the advective velocity; the average where |u| ≤ 1e-8.
inline double upwind(double left, double right, double u) {
  constexpr double eps = 1e-8;
  // Every operand computed, then selected: loops over faces vectorize (a comparison evaluated only
  // when the first fails would be a branch, since it may trap on NaN).
  const double mean = 0.5 * (left + right);
  const bool downstream_right = u > eps, downstream_left = u < -eps;
  return downstream_right ? left : downstream_left ? right : mean;
}

}  // namespace valveflow::fluid
