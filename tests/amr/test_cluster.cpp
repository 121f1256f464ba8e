// Berger–Rigoutsos clustering on random tag sets (blobs, scattered points, thin rings, sphere shells)
// in 2D and 3D: every tag covered, boxes disjoint, inside the domain, aligned to the blocking factor,
// no side above the maximum, every box at least as efficient as asked, the same boxes for any order of
// the tags; and box chopping keeps the union exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <type_traits>

#include "amr/Cluster.h"
#include "amr/Error.h"
#include "amr/Loop.h"

using namespace valveflow::amr;
using valveflow::InputError;

namespace {

int floor_mod(int a, int r) { return a - floor_div(a, r) * r; }

template <int D>
double distance(const IntVect<D>& i, const std::type_identity_t<std::array<double, D>>& c) {
  double s = 0;
  for (int d = 0; d < D; ++d) s += (i[d] + 0.5 - c[d]) * (i[d] + 0.5 - c[d]);
  return std::sqrt(s);
}

template <int D>
std::array<double, D> random_point(std::mt19937& g, const Box<D>& dom) {
  std::array<double, D> c;
  for (int d = 0; d < D; ++d) c[d] = std::uniform_real_distribution<double>(dom.lo[d], dom.hi[d] + 1)(g);
  return c;
}

enum class Shape { Blobs, Scattered, Ring, Shell };

// Tags of one random instance of `shape` inside `dom`.
template <int D>
std::vector<IntVect<D>> make_tags(Shape shape, std::mt19937& g, const Box<D>& dom) {
  std::vector<IntVect<D>> tags;
  const double L = dom.size(0);
  std::uniform_real_distribution<double> u(0, 1);
  if (shape == Shape::Scattered) {
    const int n = 1 + static_cast<int>(u(g) * 0.02 * dom.num_cells());
    for (int k = 0; k < n; ++k) {
      IntVect<D> p;
      for (int d = 0; d < D; ++d) p[d] = std::uniform_int_distribution<int>(dom.lo[d], dom.hi[d])(g);
      tags.push_back(p);
    }
    return tags;
  }
  const int nblobs = 1 + static_cast<int>(u(g) * 4);
  std::vector<std::array<double, D>> centres;
  std::vector<double> radii;
  for (int k = 0; k < (shape == Shape::Blobs ? nblobs : 1); ++k) {
    centres.push_back(random_point<D>(g, dom));
    radii.push_back(L * (0.05 + 0.2 * u(g)));
  }
  const double width = 1 + 2 * u(g);  // of a ring or shell, in cells
  for_each_cell(dom, [&](const IntVect<D>& i) {
    bool tagged = false;
    if (shape == Shape::Blobs) {
      for (std::size_t k = 0; k < centres.size(); ++k) tagged = tagged || distance(i, centres[k]) < radii[k];
    } else if (shape == Shape::Shell) {
      tagged = std::abs(distance(i, centres[0]) - radii[0]) < 0.5 * width;
    } else {
      // A ring in the plane of the first two axes (a circle in 2D, a thin torus in 3D).
      const double rho = std::hypot(i[0] + 0.5 - centres[0][0], i[1] + 0.5 - centres[0][1]);
      double off = rho - radii[0], s = off * off;
      if constexpr (D == 3) s += (i[2] + 0.5 - centres[0][2]) * (i[2] + 0.5 - centres[0][2]);
      tagged = std::sqrt(s) < 0.5 * width;
    }
    if (tagged) tags.push_back(i);
  });
  if (tags.empty()) tags.push_back(dom.lo);
  return tags;
}

// All the properties `cluster` promises, checked cell by cell on a dense mask of the domain.
template <int D>
void check_clustering(const std::vector<IntVect<D>>& tags, const Box<D>& dom, const ClusterParams& p,
                      const BoxList<D>& boxes, std::mt19937& g) {
  std::vector<int> cover(dom.num_cells(), 0);
  auto index = [&dom](const IntVect<D>& i) {
    std::int64_t k = 0;
    for (int d = D - 1; d >= 0; --d) k = k * dom.size(d) + (i[d] - dom.lo[d]);
    return k;
  };
  for (const auto& b : boxes) {
    ASSERT_FALSE(b.empty());
    ASSERT_TRUE(dom.contains(b)) << b << " outside " << dom;
    for (int d = 0; d < D; ++d) {
      ASSERT_EQ(floor_mod(b.lo[d], p.blocking_factor), 0) << b;
      ASSERT_EQ(b.size(d) % p.blocking_factor, 0) << b;
      ASSERT_LE(b.size(d), p.max_box_size) << b;
    }
    ASSERT_GE(efficiency(BoxList<D>{b}, tags, p.blocking_factor), p.efficiency) << b;
    for_each_cell(b, [&](const IntVect<D>& i) { ++cover[index(i)]; });
  }
  ASSERT_TRUE(std::all_of(cover.begin(), cover.end(), [](int c) { return c <= 1; })) << "boxes overlap";
  for (const auto& t : tags) ASSERT_EQ(cover[index(t)], 1) << "tag " << t << " not covered";
  ASSERT_GE(efficiency(boxes, tags, p.blocking_factor), p.efficiency);

  // Shuffled, with duplicates: the very same boxes in the same order.
  std::vector<IntVect<D>> shuffled = tags;
  shuffled.insert(shuffled.end(), tags.begin(), tags.begin() + static_cast<std::ptrdiff_t>(tags.size() / 3));
  std::shuffle(shuffled.begin(), shuffled.end(), g);
  ASSERT_EQ(cluster(shuffled, dom, p), boxes);
}

template <int D>
void random_cases(Shape shape, int ncases, int extent, unsigned seed) {
  std::mt19937 g(seed);
  const int bfs[] = {1, 2, 4, 8};
  const double effs[] = {0.5, 0.7, 0.85, 1.0};
  for (int c = 0; c < ncases; ++c) {
    ClusterParams p;
    p.blocking_factor = bfs[c % 4];
    p.efficiency = effs[(c / 4) % 4];
    p.max_box_size = p.blocking_factor * std::uniform_int_distribution<int>(1, 32 / p.blocking_factor)(g);
    // A domain with negative corner, aligned to the blocking factor.
    const Box<D> dom(IntVect<D>::constant(-16), IntVect<D>::constant(extent - 17));
    const auto tags = make_tags<D>(shape, g, dom);
    const BoxList<D> boxes = cluster(tags, dom, p);
    SCOPED_TRACE(::testing::Message() << "case " << c << ": bf " << p.blocking_factor << ", efficiency "
                                      << p.efficiency << ", max " << p.max_box_size << ", " << tags.size()
                                      << " tags, " << boxes.size() << " boxes");
    check_clustering(tags, dom, p, boxes, g);
  }
}

}  // namespace

TEST(Cluster, RandomBlobsIn2D) { random_cases<2>(Shape::Blobs, 48, 96, 1); }
TEST(Cluster, RandomScatteredPointsIn2D) { random_cases<2>(Shape::Scattered, 48, 96, 2); }
TEST(Cluster, ThinRingsIn2D) { random_cases<2>(Shape::Ring, 48, 96, 3); }
TEST(Cluster, CircleShellsIn2D) { random_cases<2>(Shape::Shell, 48, 96, 4); }
TEST(Cluster, RandomBlobsIn3D) { random_cases<3>(Shape::Blobs, 32, 32, 5); }
TEST(Cluster, RandomScatteredPointsIn3D) { random_cases<3>(Shape::Scattered, 32, 32, 6); }
TEST(Cluster, ThinTorusRingsIn3D) { random_cases<3>(Shape::Ring, 32, 32, 7); }
TEST(Cluster, SphereShellsIn3D) { random_cases<3>(Shape::Shell, 32, 32, 8); }

TEST(Cluster, OneTagGivesItsBlock) {
  const ClusterParams p{0.7, 4, 16};
  const BoxList<2> boxes = cluster<2>({IntVect<2>(5, -3)}, Box<2>({-8, -8}, {15, 15}), p);
  ASSERT_EQ(boxes, (BoxList<2>{Box<2>({4, -4}, {7, -1})}));
  EXPECT_TRUE(cluster<3>({}, Box<3>({0, 0, 0}, {7, 7, 7}), p).empty());
}

TEST(Cluster, SplitsAtTheHoleBetweenTwoSquares) {
  std::vector<IntVect<2>> tags;
  for_each_cell(Box<2>({0, 0}, {7, 7}), [&](const IntVect<2>& i) { tags.push_back(i); });
  for_each_cell(Box<2>({20, 4}, {27, 11}), [&](const IntVect<2>& i) { tags.push_back(i); });
  const BoxList<2> boxes = cluster(tags, Box<2>({0, 0}, {31, 31}), ClusterParams{0.9, 4, 32});
  ASSERT_EQ(boxes, (BoxList<2>{Box<2>({0, 0}, {7, 7}), Box<2>({20, 4}, {27, 11})}));
}

// The L's bounding box is 44% tagged; the Laplacian of the x-signature (32, ..., 32, 8, ..., 8) jumps
// from -24 to +24 between x = 7 and x = 8, so the L is cut there into two full rectangles.
TEST(Cluster, CutsAnLShapeAtTheInflection) {
  std::vector<IntVect<2>> tags;
  for_each_cell(Box<2>({0, 0}, {31, 7}), [&](const IntVect<2>& i) { tags.push_back(i); });
  for_each_cell(Box<2>({0, 8}, {7, 31}), [&](const IntVect<2>& i) { tags.push_back(i); });
  const BoxList<2> boxes = cluster(tags, Box<2>({0, 0}, {31, 31}), ClusterParams{0.9, 1, 32});
  ASSERT_EQ(boxes, (BoxList<2>{Box<2>({0, 0}, {7, 31}), Box<2>({8, 0}, {31, 7})}));
}

// A fully tagged 100 x 40 x 4 slab with sides of at most 64: no hole and no inflection, so the 50 blocks
// of 2 along x are bisected into 25 + 25, two full boxes.
TEST(Cluster, BisectsAFullRectangleLongerThanTheMaximum) {
  std::vector<IntVect<3>> tags;
  for_each_cell(Box<3>({0, 0, 0}, {99, 39, 3}), [&](const IntVect<3>& i) { tags.push_back(i); });
  const BoxList<3> boxes = cluster(tags, Box<3>({0, 0, 0}, {127, 127, 7}), ClusterParams{0.9, 2, 64});
  ASSERT_EQ(boxes, (BoxList<3>{Box<3>({0, 0, 0}, {49, 39, 3}), Box<3>({50, 0, 0}, {99, 39, 3})}));
}

TEST(Cluster, RejectsBadParametersNamingThem) {
  const Box<2> dom({0, 0}, {31, 31});
  const std::vector<IntVect<2>> tags{IntVect<2>(1, 1)};
  auto message = [&](const ClusterParams& p, const Box<2>& d = Box<2>({0, 0}, {31, 31}),
                     const std::vector<IntVect<2>>& t = {IntVect<2>(1, 1)}) {
    try {
      cluster(t, d, p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({0.0, 4, 64}).find("efficiency = 0"), std::string::npos);
  EXPECT_NE(message({1.5, 4, 64}).find("efficiency"), std::string::npos);
  EXPECT_NE(message({std::numeric_limits<double>::quiet_NaN(), 4, 64}).find("efficiency"), std::string::npos);
  EXPECT_NE(message({0.7, 0, 64}).find("blocking_factor = 0"), std::string::npos);
  EXPECT_NE(message({0.7, 4, 6}).find("max_box_size = 6"), std::string::npos);
  EXPECT_NE(message({0.7, 4, 0}).find("max_box_size = 0"), std::string::npos);
  EXPECT_NE(message({0.7, 4, 64}, Box<2>({0, 0}, {29, 31})).find("aligned"), std::string::npos);
  EXPECT_NE(message({0.7, 4, 64}, dom, {IntVect<2>(32, 0)}).find("outside"), std::string::npos);
  EXPECT_EQ(message({1.0, 1, 1}), "no error");
}

TEST(Cluster, EfficiencyCountsTaggedBlocks) {
  const std::vector<IntVect<2>> tags{IntVect<2>(1, 1), IntVect<2>(2, 2), IntVect<2>(5, 5), IntVect<2>(9, 1)};
  // Blocks of 4: [0..7]^2 holds 4 blocks, of which (0,0) and (1,1) are tagged; the tag (9,1) is outside.
  EXPECT_EQ(efficiency(BoxList<2>{Box<2>({0, 0}, {7, 7})}, tags, 4), 0.5);
  EXPECT_EQ(efficiency(BoxList<2>{Box<2>({0, 0}, {7, 7})}, tags, 1), 3.0 / 64.0);
  EXPECT_EQ(efficiency(BoxList<2>{Box<2>({0, 0}, {3, 3}), Box<2>({8, 0}, {11, 3})}, tags, 4), 1.0);
  EXPECT_EQ(efficiency(BoxList<2>{}, tags, 4), 1.0);
}

template <int D>
void check_chop(unsigned seed, int trials) {
  std::mt19937 g(seed);
  for (int trial = 0; trial < trials; ++trial) {
    const int bf = std::uniform_int_distribution<int>(1, 8)(g);
    const int max_size = bf * std::uniform_int_distribution<int>(std::max(1, 4 / bf), 6)(g);
    for (int k = 0; k < 3; ++k) {
      Box<D> box;
      for (int d = 0; d < D; ++d) {
        box.lo[d] = std::uniform_int_distribution<int>(-40, 40)(g);
        box.hi[d] = box.lo[d] + std::uniform_int_distribution<int>(0, 60)(g);
      }
      const BoxList<D> pieces = chop(BoxList<D>{box}, max_size, bf);
      // Each cell of the box in exactly one piece: the union is kept and the pieces are disjoint.
      std::vector<int> count(box.num_cells(), 0);
      for (const auto& p : pieces) {
        ASSERT_TRUE(box.contains(p)) << p << " outside " << box;
        for (int d = 0; d < D; ++d) {
          ASSERT_LE(p.size(d), max_size) << p;
          // A side is either the original one or a cut at a multiple of the blocking factor.
          if (p.lo[d] != box.lo[d]) {
            ASSERT_EQ(floor_mod(p.lo[d], bf), 0) << p;
          }
          if (p.hi[d] != box.hi[d]) {
            ASSERT_EQ(floor_mod(p.hi[d] + 1, bf), 0) << p;
          }
        }
        for_each_cell(p, [&](const IntVect<D>& i) {
          std::int64_t idx = 0;
          for (int d = D - 1; d >= 0; --d) idx = idx * box.size(d) + (i[d] - box.lo[d]);
          ++count[idx];
        });
      }
      ASSERT_TRUE(std::all_of(count.begin(), count.end(), [](int c) { return c == 1; })) << box;
    }
  }
}

TEST(Chop, KeepsTheUnionAndRespectsLimitsIn2D) { check_chop<2>(11, 300); }
TEST(Chop, KeepsTheUnionAndRespectsLimitsIn3D) { check_chop<3>(12, 100); }

TEST(Chop, CutsIntoNearlyEqualAlignedPieces) {
  // 100 cells, at most 64, blocks of 4: two pieces, 52 + 48 (not 64 + 36); x fastest.
  const BoxList<2> p = chop(BoxList<2>{Box<2>({0, 0}, {99, 129})}, 64, 4);
  ASSERT_EQ(
      p, (BoxList<2>{Box<2>({0, 0}, {51, 43}), Box<2>({52, 0}, {99, 43}), Box<2>({0, 44}, {51, 87}),
                     Box<2>({52, 44}, {99, 87}), Box<2>({0, 88}, {51, 129}), Box<2>({52, 88}, {99, 129})}));
  EXPECT_THROW(chop(p, 3, 4), InputError);
}

namespace {
// The union of `boxes` is exactly `expect` (disjoint boxes, every cell once), each box aligned to bf.
template <int D>
void expect_aligned_partition(const BoxList<D>& boxes, const BoxList<D>& expect, int bf) {
  EXPECT_TRUE(is_disjoint(boxes));
  EXPECT_EQ(num_cells(boxes), num_cells(expect));
  for (const auto& b : expect) EXPECT_TRUE(covers(boxes, b));
  for (const auto& b : boxes)
    for (int d = 0; d < D; ++d) {
      EXPECT_EQ(floor_mod(b.lo[d], bf), 0) << b;
      EXPECT_EQ(floor_mod(b.hi[d] + 1, bf), 0) << b;
    }
}
}  // namespace

TEST(SplitToCount, HalvesTheLargestBoxAcrossItsLongestSide) {
  // One 32³ box for 2 ranks: two 16 × 32 × 32 halves (the first of the equal sides), in place.
  const BoxList<3> one{Box<3>({0, 0, 0}, {31, 31, 31})};
  const BoxList<3> two = split_to_count(one, 2, 8);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], Box<3>({0, 0, 0}, {15, 31, 31}));
  EXPECT_EQ(two[1], Box<3>({16, 0, 0}, {31, 31, 31}));
  // A 64 × 32 box and an 8 × 8 one (2D) for 5 ranks: the large one is halved until there are five,
  // always the largest first; the union and the alignment are kept.
  const BoxList<2> mixed{Box<2>({0, 0}, {63, 31}), Box<2>({64, 0}, {71, 7})};
  const BoxList<2> five = split_to_count(mixed, 5, 8);
  ASSERT_EQ(five.size(), 5u);
  expect_aligned_partition(five, mixed, 8);
  EXPECT_EQ(five.back(), mixed[1]);
  for (std::size_t i = 0; i + 1 < five.size(); ++i) EXPECT_EQ(five[i].num_cells(), 16 * 32) << five[i];
  // Boxes are not split beyond the blocking factor, and enough boxes are left as they are.
  EXPECT_EQ(split_to_count(BoxList<2>{Box<2>({8, 8}, {15, 15})}, 4, 8).size(), 1u);
  EXPECT_EQ(split_to_count(BoxList<2>{Box<2>({0, 0}, {15, 7})}, 4, 8).size(), 2u);
  EXPECT_EQ(split_to_count(mixed, 2, 8), mixed);
  // Unaligned boxes (a level 0 of odd size) are cut on the lattice of the blocking factor.
  const BoxList<2> odd{Box<2>({0, 0}, {36, 9})};
  const BoxList<2> cut = split_to_count(odd, 2, 8);
  ASSERT_EQ(cut.size(), 2u);
  EXPECT_EQ(cut[0], Box<2>({0, 0}, {15, 9}));
  EXPECT_EQ(cut[1], Box<2>({16, 0}, {36, 9}));
  EXPECT_THROW(split_to_count(odd, 2, 0), InputError);
}
