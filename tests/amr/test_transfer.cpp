// Level transfers: average_down conserves the integral and undoes interpolate_from_coarse exactly;
// interpolate_from_coarse reproduces linear functions (beside walls too) and is second order.
#include <gtest/gtest.h>

#include <cmath>

#include "amr/Transfer.h"
#include "tests/amr/test_fields.h"
#include "tests/amr/two_levels.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::amr::testing;

namespace {

template <int D>
bool covered(const Layout<D>& fine, int R, const IntVect<D>& ic) {
  for (const auto& b : fine)
    if (b.coarsen(R).contains(ic)) return true;
  return false;
}

constexpr std::array<bool, 2> np2{false, false};
constexpr std::array<bool, 3> np3{false, false, false};
constexpr std::array<bool, 3> pxz3{true, false, true};

// Coarse data -> fine by interpolate_from_coarse -> back by average_down gives the coarse data.
template <int D>
void expect_average_undoes_interpolation(int R, const BoxList<D>& boxes, const std::array<bool, D>& periodic,
                                         RefineLimiter lim) {
  const auto h = make_two_levels<D>(16, R, boxes, periodic);
  Comm comm;
  LevelData<D> c(h.coarse.layout, h.coarse.owners, 2, 0, comm),
      back(h.coarse.layout, h.coarse.owners, 2, 0, comm);
  LevelData<D> f(h.fine.layout, h.fine.owners, 2, 1, comm);
  c.set(h.coarse.geom, wavy<D>);
  back.set(h.coarse.geom, wavy<D>);
  for (int li = 0; li < back.num_local(); ++li)
    for_each_cell(back.patch(li).box(), [&](const IntVect<D>& i) {
      if (covered(h.fine.layout, R, i)) back.patch(li)(i, 1) = 1e6;  // must be overwritten
    });
  interpolate_from_coarse(c, h.coarse, f, h.fine, 0, 2, lim);
  average_down(f, h.fine, back, h.coarse, 1, 1);
  double err = 0;
  int n = 0;
  for (int li = 0; li < c.num_local(); ++li)
    for_each_cell(c.patch(li).box(), [&](const IntVect<D>& i) {
      err = std::max(err, std::abs(back.patch(li)(i, 1) - c.patch(li)(i, 1)));
      EXPECT_EQ(back.patch(li)(i, 0), c.patch(li)(i, 0));  // component 0 not averaged
      n += covered(h.fine.layout, R, i);
    });
  EXPECT_LT(err, 1e-13);
  EXPECT_GT(n, 0);
}

}  // namespace

TEST(Transfer, AverageDownUndoesInterpolationRatio2In2D) {
  expect_average_undoes_interpolation<2>(2, l_shape<2>(), np2, RefineLimiter::none);
  expect_average_undoes_interpolation<2>(2, at_walls<2>(), np2, RefineLimiter::minmod);
}
TEST(Transfer, AverageDownUndoesInterpolationRatio4In3D) {
  expect_average_undoes_interpolation<3>(4, at_walls<3>(), np3, RefineLimiter::none);
  expect_average_undoes_interpolation<3>(4, at_periodic_sides<3>(), pxz3, RefineLimiter::mc);
}

TEST(Transfer, AverageDownEqualsThePassOverEveryFineCellToTheBit) {
  // Each coarse cell: its fine cells added in storage order from zero, then times 1/R^D; on the
  // second of two components, the first left as it was.
  for (int R : {2, 4}) {
    const auto h = make_two_levels<3>(16, R, l_shape<3>(), np3);
    Comm comm;
    LevelData<3> c(h.coarse.layout, h.coarse.owners, 2, 0, comm), f(h.fine.layout, h.fine.owners, 2, 0, comm);
    c.fill(-3.0);
    f.set(h.fine.geom, [](const std::array<double, 3>& x, int k) {
      return std::sin(9 * x[0] + k) * std::exp(x[1] - x[2]);
    });
    average_down(f, h.fine, c, h.coarse, 1, 1);
    const double inv = 1.0 / (R * R * R);
    for (int li = 0; li < c.num_local(); ++li)
      for_each_cell(c.patch(li).box(), [&](const IntVect<3>& I) {
        const Box<3> sub = Box<3>(I, I).refine(R);
        int owner = -1;
        for (int b = 0; b < f.num_local(); ++b)
          if (f.patch(b).box().contains(sub)) owner = b;
        if (owner < 0) {
          ASSERT_EQ(c.patch(li)(I, 1), -3.0);
          return;
        }
        double v = 0.0;
        for_each_cell(sub, [&](const IntVect<3>& j) { v += f.patch(owner)(j, 1); });
        ASSERT_EQ(c.patch(li)(I, 1), v * inv) << "R = " << R << " at " << I;
        ASSERT_EQ(c.patch(li)(I, 0), -3.0);
      });
  }
}

TEST(Transfer, AverageDownConservesTheIntegral) {
  for (int R : {2, 4}) {
    const auto h = make_two_levels<3>(16, R, l_shape<3>(), np3);
    Comm comm;
    LevelData<3> c(h.coarse.layout, h.coarse.owners, 1, 0, comm), f(h.fine.layout, h.fine.owners, 1, 0, comm);
    c.fill(0.0);
    f.set(h.fine.geom, wavy<3>);
    average_down(f, h.fine, c, h.coarse, 0, 1);
    // Only covered coarse cells are non-zero, so the coarse sum is the sum over covered cells.
    const double fine_integral = f.sum(0) * h.fine.geom.cell_volume();
    const double coarse_integral = c.sum(0) * h.coarse.geom.cell_volume();
    EXPECT_NEAR(coarse_integral, fine_integral, 1e-14 * std::abs(fine_integral) * 1e2) << "R = " << R;
    EXPECT_GT(std::abs(fine_integral), 0.01);
  }
}

namespace {
template <int D>
double interpolation_error(const TwoLevels<D>& h, RefineLimiter lim,
                           double (*fn)(const std::array<double, D>&, int)) {
  Comm comm;
  LevelData<D> c(h.coarse.layout, h.coarse.owners, 2, 0, comm), f(h.fine.layout, h.fine.owners, 2, 0, comm);
  c.set(h.coarse.geom, fn);  // point values: for a linear function they are the cell averages
  interpolate_from_coarse(c, h.coarse, f, h.fine, 0, 2, lim);
  double err = 0;
  for (int li = 0; li < f.num_local(); ++li)
    for (int k = 0; k < 2; ++k)
      for_each_cell(f.patch(li).box(), [&](const IntVect<D>& i) {
        err = std::max(err, std::abs(f.patch(li)(i, k) - fn(h.fine.geom.center(i), k)));
      });
  return err;
}
}  // namespace

TEST(Transfer, InterpolationReproducesLinearFunctions) {
  for (auto lim : {RefineLimiter::none, RefineLimiter::minmod, RefineLimiter::mc}) {
    for (int R : {2, 4}) {
      EXPECT_LT(interpolation_error<2>(make_two_levels<2>(16, R, at_walls<2>(), np2), lim, linear<2>), 1e-13);
      EXPECT_LT(interpolation_error<3>(make_two_levels<3>(16, R, at_walls<3>(), np3), lim, linear<3>), 1e-13);
    }
  }
}

TEST(Transfer, InterpolationIsSecondOrderOnSmoothData) {
  for (int R : {2, 4}) {
    std::vector<double> hs, errs;
    for (int s : {1, 2, 4}) {
      errs.push_back(interpolation_error<2>(make_two_levels<2>(16, R, at_walls<2>(), np2, s),
                                            RefineLimiter::none, wavy<2>));
      hs.push_back(1.0 / (16 * s));
    }
    const double p = fitted_order(hs, errs);
    std::printf("    R=%d errors %.3e %.3e %.3e  fitted order %.2f\n", R, errs[0], errs[1], errs[2], p);
    EXPECT_GE(p, 1.8);
  }
}

TEST(Transfer, LimitedInterpolationCreatesNoNewExtrema) {
  // A step in x: centred slopes overshoot next to it, minmod and MC must not.
  const auto h = make_two_levels<2>(16, 4, l_shape<2>(), np2);
  auto step = [](const std::array<double, 2>& x, int) { return x[0] < 0.4 ? 0.0 : 1.0; };
  Comm comm;
  LevelData<2> c(h.coarse.layout, h.coarse.owners, 1, 0, comm), f(h.fine.layout, h.fine.owners, 1, 0, comm);
  c.set(h.coarse.geom, step);
  for (auto lim : {RefineLimiter::none, RefineLimiter::minmod, RefineLimiter::mc}) {
    interpolate_from_coarse(c, h.coarse, f, h.fine, 0, 1, lim);
    double lo = 0, hi = 1;
    for (int li = 0; li < f.num_local(); ++li)
      for_each_cell(f.patch(li).box(), [&](const IntVect<2>& i) {
        lo = std::min(lo, f.patch(li)(i));
        hi = std::max(hi, f.patch(li)(i));
      });
    if (lim == RefineLimiter::none)
      EXPECT_GT(hi - lo, 1.1);
    else
      EXPECT_EQ(hi - lo, 1.0);
  }
}

TEST(Transfer, PeriodicSideUsesCentredSlopeAcrossIt) {
  // x periodic: the coarse cell at x = 0 takes its slope from the cell at x = 15.
  const std::array<bool, 2> px{true, false};
  const auto h = make_two_levels<2>(16, 2, at_periodic_sides<2>(), px);
  Comm comm;
  LevelData<2> c(h.coarse.layout, h.coarse.owners, 1, 0, comm), f(h.fine.layout, h.fine.owners, 1, 0, comm);
  auto g = [](const std::array<double, 2>& x, int) { return std::sin(2 * M_PI * x[0]) + x[1]; };
  c.set(h.coarse.geom, g);
  interpolate_from_coarse(c, h.coarse, f, h.fine, 0, 1);
  const auto& gc = h.coarse.geom;
  const double u = g(gc.center({0, 4}), 0);
  const double sx = 0.5 * (g(gc.center({1, 4}), 0) - g(gc.center({15, 4}), 0));
  const double sy = 0.5 * (g(gc.center({0, 5}), 0) - g(gc.center({0, 3}), 0));
  // Fine box 1 is coarse [0..3]x[3..6]; fine cell (0, 8) is the low-left sub-cell of coarse (0, 4).
  const int li = f.local_index(1);
  ASSERT_GE(li, 0);
  EXPECT_NEAR(f.patch(li)({0, 8}), u - 0.25 * sx - 0.25 * sy, 1e-14);
}

TEST(Transfer, RejectsUnalignedFineBoxes) {
  auto h = make_two_levels<2>(16, 4, l_shape<2>(), np2);
  h.fine.layout = Layout<2>(BoxList<2>{Box<2>({16, 16}, {29, 31})});
  h.fine.owners = {0};
  Comm comm;
  LevelData<2> c(h.coarse.layout, h.coarse.owners, 1, 0, comm), f(h.fine.layout, h.fine.owners, 1, 0, comm);
  EXPECT_THROW(average_down(f, h.fine, c, h.coarse, 0, 1), Error);
  EXPECT_THROW(average_down(f, h.fine, c, h.coarse, 0, 2), Error);
}

namespace {
// Cell average of q(x) = 1 + x0 − 2x1 + 3x0² − x0x1 + 2x1² (+ x2² − x0x2 in 3D) over a cube of side h
// centred at x: the point value plus h²/12 for each square.
template <int D>
double quadratic_average(const std::array<double, D>& x, double h) {
  double v = 1 + x[0] - 2 * x[1] + 3 * x[0] * x[0] - x[0] * x[1] + 2 * x[1] * x[1] + (3 + 2) * h * h / 12;
  if constexpr (D == 3) v += x[2] * x[2] - x[0] * x[2] + h * h / 12;
  return v;
}

template <int D>
void expect_quadratic_refinement_exact(int R, const BoxList<D>& boxes, const std::array<bool, D>& periodic) {
  const auto h = make_two_levels<D>(16, R, boxes, periodic);
  Comm comm;
  LevelData<D> c(h.coarse.layout, h.coarse.owners, 1, 0, comm), f(h.fine.layout, h.fine.owners, 1, 0, comm);
  const double hc = h.coarse.geom.dx(0), hf = h.fine.geom.dx(0);
  c.set(h.coarse.geom, [&](const std::array<double, D>& x, int) { return quadratic_average<D>(x, hc); });
  interpolate_from_coarse(c, h.coarse, f, h.fine, 0, 1, RefineLimiter::quadratic);
  double err = 0;
  for (int li = 0; li < f.num_local(); ++li)
    for_each_cell(f.patch(li).box(), [&](const IntVect<D>& i) {
      err = std::max(err, std::abs(f.patch(li)(i) - quadratic_average<D>(h.fine.geom.center(i), hf)));
    });
  std::printf("    quadratic refinement D=%d R=%d: max error on a quadratic %.2e\n", D, R, err);
  EXPECT_LT(err, 1e-12);
}
}  // namespace

TEST(Transfer, QuadraticRefinementReproducesQuadraticsAwayFromWalls) {
  for (int R : {2, 4}) {
    expect_quadratic_refinement_exact<2>(R, l_shape<2>(), np2);
    expect_quadratic_refinement_exact<3>(R, l_shape<3>(), np3);
  }
}

TEST(Transfer, AverageDownUndoesQuadraticRefinement) {
  expect_average_undoes_interpolation<2>(4, at_walls<2>(), np2, RefineLimiter::quadratic);
  expect_average_undoes_interpolation<3>(2, at_periodic_sides<3>(), pxz3, RefineLimiter::quadratic);
}

TEST(Transfer, QuadraticRefinementIsThirdOrderOnSmoothData) {
  std::vector<double> hs, errs;
  for (int s : {1, 2, 4}) {
    const auto h = make_two_levels<2>(16, 2, l_shape<2>(), std::array<bool, 2>{true, true}, s);
    Comm comm;
    LevelData<2> c(h.coarse.layout, h.coarse.owners, 1, 0, comm), f(h.fine.layout, h.fine.owners, 1, 0, comm);
    // Exact cell averages of sin(2πx) sin(2πy).
    auto avg = [](const std::array<double, 2>& x, double hh) {
      const double k = 2 * M_PI, a = std::sin(k * hh / 2) / (k * hh / 2);
      return a * a * std::sin(k * x[0]) * std::sin(k * x[1]);
    };
    c.set(h.coarse.geom, [&](const auto& x, int) { return avg(x, h.coarse.geom.dx(0)); });
    interpolate_from_coarse(c, h.coarse, f, h.fine, 0, 1, RefineLimiter::quadratic);
    double err = 0;
    for (int li = 0; li < f.num_local(); ++li)
      for_each_cell(f.patch(li).box(), [&](const IntVect<2>& i) {
        err = std::max(err, std::abs(f.patch(li)(i) - avg(h.fine.geom.center(i), h.fine.geom.dx(0))));
      });
    errs.push_back(err);
    hs.push_back(1.0 / (16 * s));
  }
  const double p = fitted_order(hs, errs);
  std::printf("    quadratic refinement errors %.3e %.3e %.3e  fitted order %.2f\n", errs[0], errs[1],
              errs[2], p);
  EXPECT_GE(p, 2.8);
}
