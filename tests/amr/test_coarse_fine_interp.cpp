// Quadratic coarse-fine ghost interpolation (docs/numerics.md §8.1): exact on quadratics with mixed terms
// for every CF ghost cell (faces, edges, corners, one-sided stencils beside walls and covered cells),
// third-order accurate on smooth fields, and every other ghost cell left untouched.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "amr/CoarseFineInterp.h"
#include "tests/amr/test_fields.h"
#include "tests/amr/two_levels.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::amr::testing;

namespace {

struct Result {
  double max_err = 0;
  std::int64_t checked = 0;
};

// Fills the CF ghosts of `h` for field f and checks every ghost cell of depth <= ghost: CF cells
// against f at the cell centre (returns the max error), all others still hold the sentinel.
template <int D>
Result run(const TwoLevels<D>& h, int ghost, const TestField<D>& f) {
  constexpr double sentinel = -7.25e7;
  const int nc = 2;
  Comm comm;
  LevelData<D> cd(h.coarse.layout, h.coarse.owners, nc, 1, comm),
      fd(h.fine.layout, h.fine.owners, nc, ghost, comm);
  cd.fill(sentinel);  // coarse ghosts must not be read
  cd.set(h.coarse.geom, f);
  fd.fill(sentinel);
  fd.set(h.fine.geom, f);
  CoarseFineInterp<D> interp(h.coarse, h.fine, ghost);
  interp.fill(cd, fd, 0, nc);
  EXPECT_EQ(interp.num_degraded(), 0);

  const auto& dom = h.fine.geom.domain;
  const auto shifts = CopyPlan<D>::periodic_shifts(&h.fine.geom);
  Result r;
  for (int li = 0; li < fd.num_local(); ++li) {
    const auto& p = fd.patch(li);
    for_each_cell(p.ghost_box(), [&](const IntVect<D>& i) {
      if (p.box().contains(i)) return;
      bool cf = true;
      for (int d = 0; d < D; ++d)
        if (!h.fine.geom.periodic[d] && (i[d] < dom.lo[d] || i[d] > dom.hi[d])) cf = false;
      for (const auto& s : shifts)
        for (const auto& F : h.fine.layout)
          if (F.shift(s).contains(i)) cf = false;
      const auto x = h.fine.geom.center(i);
      for (int c = 0; c < nc; ++c) {
        if (!cf) {
          EXPECT_EQ(p(i, c), sentinel) << "ghost " << i << " is not a CF cell but was written";
          continue;
        }
        r.max_err = std::max(r.max_err, std::abs(p(i, c) - f(x, c)));
      }
      r.checked += cf;
    });
  }
  EXPECT_EQ(r.checked, interp.num_cf_cells());
  EXPECT_GT(r.checked, 0);
  return r;
}

template <int D>
void expect_quadratics_reproduced(int R, const BoxList<D>& boxes, const std::array<bool, D>& periodic,
                                  int ghost) {
  const auto h = make_two_levels<D>(16, R, boxes, periodic);
  const Result r = run<D>(h, ghost, quadratic<D>(periodic));
  // The quadratic is O(1) on [0,1]^D and slightly beyond: a relative bound of 1e-11 is an absolute one.
  EXPECT_LT(r.max_err, 1e-11) << "R = " << R;
}

constexpr std::array<bool, 2> np2{false, false};
constexpr std::array<bool, 3> np3{false, false, false};
constexpr std::array<bool, 2> px2{true, false};
constexpr std::array<bool, 3> pxz3{true, false, true};

}  // namespace

TEST(CoarseFineInterp, ReproducesQuadraticsAroundLShapeRatio2In2D) {
  expect_quadratics_reproduced<2>(2, l_shape<2>(), np2, 3);
}
TEST(CoarseFineInterp, ReproducesQuadraticsAroundLShapeRatio4In2D) {
  expect_quadratics_reproduced<2>(4, l_shape<2>(), np2, 3);
}
TEST(CoarseFineInterp, ReproducesQuadraticsAtWallsRatio2In2D) {
  expect_quadratics_reproduced<2>(2, at_walls<2>(), np2, 3);
}
TEST(CoarseFineInterp, ReproducesQuadraticsAtWallsRatio4In2D) {
  expect_quadratics_reproduced<2>(4, at_walls<2>(), np2, 4);
}
TEST(CoarseFineInterp, ReproducesQuadraticsAtPeriodicSidesRatio2In2D) {
  expect_quadratics_reproduced<2>(2, at_periodic_sides<2>(), px2, 3);
}
TEST(CoarseFineInterp, ReproducesQuadraticsAtPeriodicSidesRatio4In2D) {
  expect_quadratics_reproduced<2>(4, at_periodic_sides<2>(), px2, 3);
}
TEST(CoarseFineInterp, ReproducesQuadraticsAroundLShapeRatio2In3D) {
  expect_quadratics_reproduced<3>(2, l_shape<3>(), np3, 3);
}
TEST(CoarseFineInterp, ReproducesQuadraticsAroundLShapeRatio4In3D) {
  expect_quadratics_reproduced<3>(4, l_shape<3>(), np3, 3);
}
TEST(CoarseFineInterp, ReproducesQuadraticsAtWallsRatio2In3D) {
  expect_quadratics_reproduced<3>(2, at_walls<3>(), np3, 3);
}
TEST(CoarseFineInterp, ReproducesQuadraticsAtWallsRatio4In3D) {
  expect_quadratics_reproduced<3>(4, at_walls<3>(), np3, 3);
}
TEST(CoarseFineInterp, ReproducesQuadraticsAtPeriodicSidesRatio2In3D) {
  expect_quadratics_reproduced<3>(2, at_periodic_sides<3>(), pxz3, 3);
}
TEST(CoarseFineInterp, ReproducesQuadraticsAtPeriodicSidesRatio4In3D) {
  expect_quadratics_reproduced<3>(4, at_periodic_sides<3>(), pxz3, 3);
}

namespace {
// Max ghost error on a smooth field for the hierarchy scaled by 1, 2, 4; returns the fitted order.
template <int D>
double smooth_order(int R, int n, const BoxList<D>& boxes, const std::array<bool, D>& periodic, int ghost) {
  std::vector<double> hs, errs;
  for (int s : {1, 2, 4}) {
    const auto h = make_two_levels<D>(n, R, boxes, periodic, s, n / 2);
    errs.push_back(run<D>(h, ghost, smooth<D>).max_err);
    hs.push_back(1.0 / (n * s * R));
  }
  const double p = fitted_order(hs, errs);
  ::testing::Test::RecordProperty("order", std::to_string(p));
  std::printf("    R=%d D=%d errors %.3e %.3e %.3e  fitted order %.2f\n", R, D, errs[0], errs[1], errs[2], p);
  return p;
}
}  // namespace

TEST(CoarseFineInterp, ThirdOrderOnSmoothFieldRatio2In2D) {
  EXPECT_GE(smooth_order<2>(2, 16, l_shape<2>(), np2, 3), 2.8);
}
TEST(CoarseFineInterp, ThirdOrderOnSmoothFieldRatio4In2D) {
  EXPECT_GE(smooth_order<2>(4, 16, at_walls<2>(), np2, 3), 2.8);
}
TEST(CoarseFineInterp, ThirdOrderOnSmoothFieldAtPeriodicSidesIn2D) {
  EXPECT_GE(smooth_order<2>(2, 16, at_periodic_sides<2>(), px2, 2), 2.8);
}
TEST(CoarseFineInterp, ThirdOrderOnSmoothFieldRatio2In3D) {
  // A 12^3 base hierarchy with a smaller L-shape, 3 coarse cells from the walls.
  const BoxList<3> boxes{cbox<3>({3, 3, 3}, {5, 8, 6}), cbox<3>({6, 3, 3}, {8, 5, 6})};
  EXPECT_GE(smooth_order<3>(2, 12, boxes, np3, 3), 2.8);
}

TEST(CoarseFineInterp, RejectsRatio3) {
  auto h = make_two_levels<2>(16, 2, l_shape<2>(), np2);
  Level<2> fine = h.fine;
  fine.ratio = 3;
  fine.geom = h.coarse.geom.refine(3);
  fine.layout = Layout<2>(BoxList<2>{Box<2>({12, 12}, {23, 23})});
  fine.owners = {0};
  EXPECT_THROW(CoarseFineInterp<2>(h.coarse, fine, 2), Error);
}

TEST(CoarseFineInterp, RejectsFineBoxNotAlignedToRatio) {
  auto h = make_two_levels<3>(16, 4, l_shape<3>(), np3);
  h.fine.layout =
      Layout<3>(BoxList<3>{Box<3>({16, 16, 16}, {31, 31, 31}), Box<3>({34, 16, 16}, {41, 23, 23})});
  h.fine.owners = {0, 0};
  EXPECT_THROW(CoarseFineInterp<3>(h.coarse, h.fine, 2), Error);
  h.fine.layout = Layout<3>(BoxList<3>{Box<3>({16, 16, 16}, {29, 31, 31})});  // size 14 along x
  h.fine.owners = {0};
  EXPECT_THROW(CoarseFineInterp<3>(h.coarse, h.fine, 2), Error);
}

// An interpolator of depth 1 on data of 3 ghost layers (what fill_ghosts does for a one-cell stencil)
// gives the first layer the same bits as one of depth 3, and leaves the deeper layers alone.
template <int D>
void expect_first_layer_as_full_fill(int R, const std::array<bool, D>& periodic) {
  const auto h = make_two_levels<D>(16, R, l_shape<D>(), periodic);
  constexpr double sentinel = -7.25e7;
  Comm comm;
  const auto f = quadratic<D>(periodic);
  LevelData<D> cd(h.coarse.layout, h.coarse.owners, 2, 0, comm),
      all(h.fine.layout, h.fine.owners, 2, 3, comm), one(h.fine.layout, h.fine.owners, 2, 3, comm);
  cd.set(h.coarse.geom, f);
  for (LevelData<D>* x : {&all, &one}) {
    x->fill(sentinel);
    x->set(h.fine.geom, f);
  }
  CoarseFineInterp<D>(h.coarse, h.fine, 3).fill(cd, all, 0, 2);
  const CoarseFineInterp<D> first(h.coarse, h.fine, 1);
  first.fill(cd, one, 0, 2);
  std::int64_t same = 0;
  for (int li = 0; li < all.num_local(); ++li)
    for_each_cell(all.patch(li).ghost_box(), [&](const IntVect<D>& i) {
      int layer = 0;
      for (int d = 0; d < D; ++d)
        layer = std::max({layer, all.patch(li).box().lo[d] - i[d], i[d] - all.patch(li).box().hi[d]});
      for (int c = 0; c < 2; ++c) {
        if (layer <= 1) {
          EXPECT_EQ(one.patch(li)(i, c), all.patch(li)(i, c)) << i;
          same += layer == 1 && all.patch(li)(i, c) != sentinel;
        } else {
          EXPECT_EQ(one.patch(li)(i, c), sentinel) << i;
        }
      }
    });
  EXPECT_EQ(same, 2 * first.num_cf_cells());
  EXPECT_GT(same, 0);
}

TEST(CoarseFineInterp, FirstLayerAloneHasTheFullFillsValues) {
  expect_first_layer_as_full_fill<2>(2, np2);
  expect_first_layer_as_full_fill<2>(4, px2);
  expect_first_layer_as_full_fill<3>(2, np3);
  expect_first_layer_as_full_fill<3>(4, pxz3);
}

TEST(CoarseFineInterp, FillsOnlyRequestedComponents) {
  const auto h = make_two_levels<2>(16, 2, l_shape<2>(), np2);
  Comm comm;
  LevelData<2> cd(h.coarse.layout, h.coarse.owners, 3, 0, comm), fd(h.fine.layout, h.fine.owners, 3, 2, comm);
  cd.fill(1.0);
  fd.fill(-1.0);
  fd.set(h.fine.geom, [](const std::array<double, 2>&, int) { return 1.0; });
  CoarseFineInterp<2> interp(h.coarse, h.fine, 2);
  interp.fill(cd, fd, 1, 1);
  const auto& p = fd.patch(0);
  const IntVect<2> g = p.box().lo - IntVect<2>(1, 0);  // a CF face ghost
  EXPECT_EQ(p(g, 0), -1.0);
  EXPECT_NEAR(p(g, 1), 1.0, 1e-14);  // weights of a constant sum to one
  EXPECT_EQ(p(g, 2), -1.0);
  EXPECT_THROW(interp.fill(cd, fd, 2, 2), Error);
}
