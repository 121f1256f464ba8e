// Regrid on 2 ranks: a hierarchy following a moving tagged disc stays properly nested, covers every
// tag, and keeps the values of cells where old and new levels overlap bit for bit.
#include <gtest/gtest.h>

#include <cmath>

#include "amr/Cluster.h"
#include "amr/FieldSet.h"
#include "amr/Hierarchy.h"
#include "amr/Nesting.h"

using namespace valveflow;
using namespace valveflow::amr;

namespace {
template <int D>
double smooth(const std::array<double, D>& x) {
  double v = 0.3;
  for (int d = 0; d < D; ++d) v += 0.1 * std::sin(2 * M_PI * x[d] + d);
  return v;
}

// A disc of radius `radius` around `center`; the hooks keep one field equal to `smooth` where a
// level was made from scratch.
template <int D>
struct Blob : HierarchyHooks<D> {
  Hierarchy<D>& h;
  FieldSet<D> fields;
  std::array<double, D> center{};
  double radius = 0.12;
  explicit Blob(Hierarchy<D>& hh) : h(hh), fields(hh) {
    typename FieldSet<D>::Spec spec;
    spec.name = "phi";
    spec.ghost = 1;
    fields.add(spec);
  }

  void tag_cells(int l, std::vector<IntVect<D>>& tags, double) override {
    const auto& L = h.level(l);
    for (int b = 0; b < L.size(); ++b) {
      if (!L.owns(b)) continue;
      for_each_cell(L.layout[b], [&](const IntVect<D>& i) {
        const auto x = L.geom.center(i);
        double r2 = 0;
        for (int d = 0; d < D; ++d) r2 += (x[d] - center[d]) * (x[d] - center[d]);
        if (r2 < radius * radius) tags.push_back(i);
      });
    }
  }
  void make_level_from_scratch(int l, const Level<D>& level, double) override {
    fields.make_level(l, level);
    fields(0, l).set(level.geom, [](const std::array<double, D>& x, int) { return smooth<D>(x); });
  }
  void make_level_from_coarse(int l, const Level<D>& level, double) override {
    fields.make_level_from_coarse(l, level);
  }
  void remake_level(int l, const Level<D>& level, double) override { fields.remake_level(l, level); }
  void clear_level(int l) override { fields.clear_level(l); }
};

template <int D>
void run(int ratio) {
  Comm comm;
  const int n = D == 2 ? 32 : 16;
  std::array<double, D> lo{}, hi;
  hi.fill(1.0);
  Geometry<D> g0(Box<D>(IntVect<D>::zero(), IntVect<D>::constant(n - 1)), lo, hi, {});
  HierarchyParams<D> p;
  p.max_levels = 3;
  p.ratios = {ratio, ratio};
  p.blocking_factor = 2 * ratio;
  p.max_box_size = 16;
  p.nesting_buffer = 1;
  Hierarchy<D> h(g0, p, comm);
  Blob<D> blob(h);
  blob.center.fill(0.35);
  h.init_from_scratch(blob, 0.0);
  ASSERT_EQ(h.num_levels(), 3);
  for (int step = 0; step < 4; ++step) {
    blob.center[0] += 0.07;
    h.regrid(blob, 0, 0.0);
    ASSERT_EQ(h.num_levels(), 3);
    for (int l = 1; l < h.num_levels(); ++l) {
      const auto& c = h.level(l - 1);
      EXPECT_TRUE(properly_nested(h.level(l).layout.boxes(), h.ratio(l), c.layout.boxes(), c.geom.domain,
                                  c.geom.periodic, p.nesting_buffer))
          << "level " << l << " step " << step;
    }
    // Every tag of the coarsest level is covered by level 1.
    std::vector<IntVect<D>> tags;
    blob.tag_cells(0, tags, 0.0);
    for (const auto& t : tags) ASSERT_TRUE(contains(coarsen(h.level(1).layout.boxes(), h.ratio(1)), t)) << t;
    // Level 0 never changes, so it keeps `smooth` exactly; finer levels keep it exactly wherever a
    // cell survived from the level made at initialization, and approximate it elsewhere.
    for (int l = 0; l < h.num_levels(); ++l) {
      const auto& f = blob.fields(0, l);
      std::int64_t exact = 0, total = 0;
      for (int li = 0; li < f.num_local(); ++li)
        for_each_cell(f.patch(li).box(), [&](const IntVect<D>& i) {
          const double want = smooth<D>(h.level(l).geom.center(i)), got = f.patch(li)(i);
          ++total;
          if (got == want) ++exact;
          ASSERT_NEAR(got, want, 0.01) << "level " << l;
        });
      exact = comm.sum(exact);
      total = comm.sum(total);
      if (l == 0) {
        EXPECT_EQ(exact, total);
      } else if (step == 0) {
        EXPECT_GT(exact, 0);
      }
    }
  }
}
}  // namespace

TEST(Regrid, FollowsAMovingDiscRatio2In2D) { run<2>(2); }
TEST(Regrid, FollowsAMovingDiscRatio4In2D) { run<2>(4); }
TEST(Regrid, FollowsAMovingDiscRatio2In3D) { run<3>(2); }

namespace {
// Two levels of ratio 2 over 32² cells of the unit square.
HierarchyParams<2> two_levels(int blocking_factor, int max_box_size) {
  HierarchyParams<2> p;
  p.max_levels = 2;
  p.ratios = {2};
  p.blocking_factor = blocking_factor;
  p.max_box_size = max_box_size;
  return p;
}
const Geometry<2> unit_square_32(Box<2>({0, 0}, {31, 31}), {0, 0}, {1, 1});
}  // namespace

TEST(Regrid, OverlappingCellsKeepTheirValuesBitForBit) {
  // Values that interpolation could never produce (a hash of the index) make any cell that was
  // recomputed rather than copied stand out.
  Comm comm;
  Hierarchy<2> h(unit_square_32, two_levels(4, 8), comm);
  Blob<2> blob(h);
  blob.center = {0.4, 0.5};
  h.init_from_scratch(blob, 0.0);
  auto hash = [](const IntVect<2>& i) { return std::sin(12.9898 * i[0] + 78.233 * i[1]) * 43758.5453; };
  auto& f = blob.fields(0, 1);
  for (int li = 0; li < f.num_local(); ++li)
    for_each_cell(f.patch(li).box(), [&](const IntVect<2>& i) { f.patch(li)(i) = hash(i); });
  const BoxList<2> before = h.level(1).layout.boxes();
  blob.center[0] += 0.1;
  h.regrid(blob, 0, 0.0);
  const auto& g = blob.fields(0, 1);
  std::int64_t kept = 0, overlap = 0;
  for (int li = 0; li < g.num_local(); ++li)
    for_each_cell(g.patch(li).box(), [&](const IntVect<2>& i) {
      if (!contains(before, i)) return;
      ++overlap;
      if (g.patch(li)(i) == hash(i)) ++kept;
    });
  EXPECT_GT(comm.sum(overlap), 0);
  EXPECT_EQ(comm.sum(kept), comm.sum(overlap));
}

TEST(Regrid, BadParametersAreInputErrors) {
  Geometry<2> g0(Box<2>({0, 0}, {31, 31}), {0, 0}, {1, 1});
  HierarchyParams<2> p;
  p.max_levels = 2;
  p.ratios = {3};
  EXPECT_THROW(Hierarchy<2>(g0, p), InputError);
  p.ratios = {2};
  p.fixed_boxes = {{}, {Box<2>({40, 0}, {71, 15})}};  // level 1 domain is 0..63
  EXPECT_THROW(Hierarchy<2>(g0, p), InputError);
  p.fixed_boxes = {{}, {Box<2>({1, 0}, {8, 15})}};  // not aligned to the ratio
  EXPECT_THROW(Hierarchy<2>(g0, p), InputError);
  p.fixed_boxes.clear();
  p.blocking_factor = 3;
  EXPECT_THROW(Hierarchy<2>(g0, p), InputError);
}

TEST(Regrid, EveryRankOwnsABoxOfEveryLevelThatCanBeSplit) {
  // A small disc tags one box on level 1 and level 0 is one box: with split_for_ranks each level is
  // halved so that both ranks own part of it, at initialization and after a regrid; without it each
  // level stays one box, owned by one rank. The cells covered are the same either way.
  Comm comm;
  for (bool split : {true, false}) {
    HierarchyParams<2> p = two_levels(8, 32);
    p.split_for_ranks = split;
    Hierarchy<2> h(unit_square_32, p, comm);
    Blob<2> blob(h);
    blob.center = {0.5, 0.5};
    blob.radius = 0.1;
    h.init_from_scratch(blob, 0.0);
    ASSERT_EQ(h.num_levels(), 2);
    for (int pass = 0; pass < 2; ++pass) {
      for (int l = 0; l < 2; ++l) {
        const Level<2>& L = h.level(l);
        std::vector<int> boxes_of(comm.size(), 0);
        for (int b = 0; b < L.size(); ++b) ++boxes_of[L.owners[b]];
        for (int r = 0; r < comm.size(); ++r)
          if (split) {
            EXPECT_GE(boxes_of[r], 1) << "level " << l << " rank " << r << " pass " << pass;
          }
        if (!split) {
          EXPECT_EQ(L.size(), 1) << "level " << l;
        }
        if (l == 0) {
          EXPECT_EQ(L.num_cells(), 32 * 32);
        }
      }
      blob.center[0] += 0.1;
      h.regrid(blob, 0, 0.0);
    }
  }
}
