// Box lookups with about 10⁴ boxes: building a BoxSearch, 10⁴ box and 10⁴ point queries against a walk
// over every box, and the same-level ghost plan of the layout (CopyPlan, which looks its sources up
// through a BoxSearch) with and without one (the walk measured here on the same queries the plan
// makes). 2D: 800² cells in boxes of 8² (10⁴ boxes); 3D: 176³ in boxes of 8³ (10648). One rank.
//
//   bench_box_search
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

#include "amr/BoxSearch.h"
#include "amr/CopyPlan.h"
#include "amr/Level.h"

using namespace valveflow;
using namespace valveflow::amr;

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <int D>
void run(int n) {
  const Box<D> dom(IntVect<D>::zero(), IntVect<D>::constant(n - 1));
  const BoxList<D> boxes = tile(dom, 8);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> at(0, n - 1), len(0, 16);
  std::vector<Box<D>> queries;
  for (int q = 0; q < 10000; ++q) {
    IntVect<D> lo, hi;
    for (int d = 0; d < D; ++d) lo[d] = at(rng), hi[d] = lo[d] + len(rng);
    queries.emplace_back(lo, hi);
  }
  auto t0 = std::chrono::steady_clock::now();
  const BoxSearch<D> search(boxes);
  const double build = seconds_since(t0);
  std::vector<int> out;
  std::size_t found = 0;
  t0 = std::chrono::steady_clock::now();
  for (const auto& b : queries) {
    search.intersecting(b, out);
    found += out.size();
  }
  for (const auto& b : queries) found += search.find(b.lo) >= 0;
  const double fast = seconds_since(t0);
  std::size_t walked = 0;
  t0 = std::chrono::steady_clock::now();
  for (const auto& b : queries)
    for (const auto& c : boxes) walked += !(c & b).empty();
  for (const auto& b : queries)
    for (const auto& c : boxes)
      if (c.contains(b.lo)) {
        ++walked;
        break;
      }
  const double slow = seconds_since(t0);
  // The ghost plan (ghost width 2): what every fill_boundary of a new layout builds first.
  Level<D> L;
  std::array<double, D> lo{}, hi;
  hi.fill(1.0);
  std::array<bool, D> per;
  per.fill(true);
  L.geom = Geometry<D>(dom, lo, hi, per);
  L.layout = Layout<D>(boxes);
  L.owners.assign(boxes.size(), 0);
  t0 = std::chrono::steady_clock::now();
  const CopyPlan<D>& plan = CopyPlan<D>::ghost_plan(L.layout, L.owners, 2, L.geom, Comm());
  const double plan_s = seconds_since(t0);
  // The walk that the plan made before: every ghost region of every box against every box and image.
  const auto shifts = CopyPlan<D>::periodic_shifts(&L.geom);
  std::size_t pairs = 0;
  t0 = std::chrono::steady_clock::now();
  for (const auto& b : boxes)
    for (const auto& want : subtract(b.grow(2), b))
      for (const auto& s : shifts)
        for (const auto& a : boxes) pairs += !(a & want.shift(IntVect<D>::zero() - s)).empty();
  const double walk_plan_s = seconds_since(t0);
  std::printf("| %dD | %zu | %.4f | %.4f | %.3f | %.3f | %.3f | %zu / %zu / %zu / %zu |\n", D, boxes.size(),
              build, fast, slow, plan_s, walk_plan_s, found, walked, plan.num_items(), pairs);
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  std::printf(
      "| dim | boxes | BoxSearch build s | 2·10⁴ queries, search s | the same, walk s | ghost plan s | "
      "ghost-plan "
      "walk s | hits search / walk, plan items / walk hits |\n|---|---|---|---|---|---|---|---|\n");
  run<2>(800);
  run<3>(176);
  return 0;
}
