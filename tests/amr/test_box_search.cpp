// BoxSearch: the boxes that meet a query box, and the box that holds a cell, are those a walk over
// every box finds, in the same order, for irregular layouts in 2D and 3D (with holes, boxes of many
// sizes, and far-apart small boxes).
#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "amr/BoxSearch.h"

using namespace valveflow::amr;

namespace {

// Disjoint boxes of sizes 1..12 per axis tiling [0, n)^D, with every fifth box dropped.
template <int D>
BoxList<D> irregular(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> size(1, 12);
  BoxList<D> all;
  // Slabs along the last axis, rows inside them, boxes along x: random cuts per axis.
  std::vector<std::vector<int>> cuts(D);
  for (int d = 0; d < D; ++d) {
    for (int x = 0; x < n; x += size(rng)) cuts[d].push_back(x);
    cuts[d].push_back(n);
  }
  IntVect<D> k = IntVect<D>::zero();
  std::function<void(int)> rec = [&](int d) {
    if (d < 0) {
      IntVect<D> lo, hi;
      for (int a = 0; a < D; ++a) lo[a] = cuts[a][k[a]], hi[a] = cuts[a][k[a] + 1] - 1;
      all.push_back(Box<D>(lo, hi));
      return;
    }
    for (k[d] = 0; k[d] + 1 < static_cast<int>(cuts[d].size()); ++k[d]) rec(d - 1);
  };
  rec(D - 1);
  BoxList<D> kept;
  for (std::size_t i = 0; i < all.size(); ++i)
    if (i % 5 != 3) kept.push_back(all[i]);
  return kept;
}

template <int D>
void agrees_with_a_walk_over_every_box(const BoxList<D>& boxes, int n, unsigned seed) {
  const BoxSearch<D> search(boxes);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> at(-5, n + 5), len(0, 20);
  int hits = 0;
  for (int q = 0; q < 2000; ++q) {
    IntVect<D> lo, hi;
    for (int d = 0; d < D; ++d) lo[d] = at(rng), hi[d] = lo[d] + len(rng);
    const Box<D> b(lo, hi);
    std::vector<int> walk;
    for (int k = 0; k < static_cast<int>(boxes.size()); ++k)
      if (!(boxes[k] & b).empty()) walk.push_back(k);
    ASSERT_EQ(search.intersecting(b), walk) << "query " << q;
    hits += static_cast<int>(walk.size());
    int holder = -1;
    for (int k = 0; k < static_cast<int>(boxes.size()) && holder < 0; ++k)
      if (boxes[k].contains(lo)) holder = k;
    ASSERT_EQ(search.find(lo), holder) << "cell of query " << q;
  }
  EXPECT_GT(hits, 2000);  // the queries do meet boxes
}

}  // namespace

TEST(BoxSearch, FindsWhatAWalkOverEveryBoxFindsIn2D) {
  agrees_with_a_walk_over_every_box<2>(irregular<2>(200, 1), 200, 2);
}

TEST(BoxSearch, FindsWhatAWalkOverEveryBoxFindsIn3D) {
  agrees_with_a_walk_over_every_box<3>(irregular<3>(60, 3), 60, 4);
}

TEST(BoxSearch, FarApartSmallBoxesAndAnEmptyList) {
  // Two unit boxes 10^6 cells apart: the bins grow instead of filling the gap.
  const BoxList<2> far{Box<2>({0, 0}, {0, 0}), Box<2>({1000000, 1000000}, {1000000, 1000000})};
  const BoxSearch<2> search(far);
  EXPECT_EQ(search.find({1000000, 1000000}), 1);
  EXPECT_EQ(search.find({5, 5}), -1);
  EXPECT_EQ(search.intersecting(Box<2>({-1, -1}, {2000000, 2000000})), std::vector<int>({0, 1}));
  const BoxSearch<2> none{BoxList<2>{}};
  EXPECT_EQ(none.find({0, 0}), -1);
  EXPECT_TRUE(none.intersecting(Box<2>({0, 0}, {9, 9})).empty());
}
