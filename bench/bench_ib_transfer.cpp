// Cost of the Euler–Lagrange transfer (ib/Transfer.h) and of the force evaluation (ib/Structure.h),
// one rank:
//   µs per node for placement (the node's level and weights), spreading (2.12) and interpolation
//   (2.13) of D components from those placements, per kernel, in 2D (256², boxes of 64²) and 3D (64³, boxes of 32³), on a
//   periodic unit box with N random nodes (and on two levels: a level of ratio 2 over the middle
//   half, nodes inside it), in random order and sorted by cell (as a structure's nodes come: the
//   difference is the cache misses of random access);
//   ns per spring of Structure::forces for the linear and the exponential law, and per beam.
// Median of 5 repetitions. Prints Markdown tables.
//
//   bench_ib_transfer [nodes]      default 20000
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "amr/BoxList.h"
#include "amr/Comm.h"
#include "amr/Hierarchy.h"
#include "ib/Structure.h"
#include "ib/Transfer.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::ib;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

template <class Fn>
double median_s(Fn&& fn) {
  std::vector<double> t;
  for (int r = 0; r < 5; ++r) {
    const double t0 = now();
    fn();
    t.push_back(now() - t0);
  }
  std::sort(t.begin(), t.end());
  return t[2];
}

template <int D>
std::unique_ptr<Hierarchy<D>> grid(int n, int box, bool two) {
  HierarchyParams<D> p;
  p.max_levels = two ? 2 : 1;
  p.ratios = {2};
  Box<D> dom(IntVect<D>::constant(0), IntVect<D>::constant(n - 1));
  std::array<double, D> lo{}, hi{};
  std::array<bool, D> per{};
  for (int d = 0; d < D; ++d) hi[d] = 1, per[d] = true;
  auto h = std::make_unique<Hierarchy<D>>(Geometry<D>(dom, lo, hi, per), p);
  const auto tile = [&](const Box<D>& region) {
    BoxList<D> b;
    for_each_cell(Box<D>(IntVect<D>::constant(0), IntVect<D>::constant(region.size(0) / box - 1)),
                  [&](const IntVect<D>& i) {
                    IntVect<D> a, z;
                    for (int d = 0; d < D; ++d) a[d] = region.lo[d] + i[d] * box, z[d] = a[d] + box - 1;
                    b.push_back(Box<D>(a, z));
                  });
    return b;
  };
  h->set_level(0, tile(dom));
  if (two) h->set_level(1, tile(Box<D>(IntVect<D>::constant(n / 2), IntVect<D>::constant(3 * n / 2 - 1))));
  return h;
}

template <int D, class K>
void transfer_row(int n, int box, bool two, int nodes, bool sorted = false) {
  auto h = grid<D>(n, box, two);
  std::vector<LevelData<D>> f;
  std::vector<LevelData<D>*> fp;
  std::vector<const LevelData<D>*> up;
  for (int l = 0; l < h->num_levels(); ++l)
    f.emplace_back(h->level(l).layout, h->level(l).owners, D, 3, h->comm());
  for (auto& d : f) {
    d.fill(0.0);
    fp.push_back(&d);
    up.push_back(&d);
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> in(two ? 0.3 : 0.0, two ? 0.7 : 1.0), force(-1, 1);
  std::vector<Vec<D>> X(nodes), F(nodes);
  for (auto& x : X)
    for (double& c : x) c = in(rng);
  for (auto& x : F)
    for (double& c : x) c = force(rng);
  if (sorted)  // by cell, z slowest: neighbouring nodes share cache lines, as along a fiber
    std::sort(X.begin(), X.end(), [&](const Vec<D>& a, const Vec<D>& b) {
      for (int d = D - 1; d >= 0; --d) {
        const int ia = static_cast<int>(a[d] * n), ib = static_cast<int>(b[d] * n);
        if (ia != ib) return ia < ib;
      }
      return false;
    });
  const Transfer<D, K> T(*h);
  volatile int sink = 0;
  const double place = median_s([&] {
    int s = 0;
    for (const auto& x : X) s += T.place(x).level;
    sink = s;
  });
  // Spreading and interpolation from placements found once (as ib/IBMethod.h does).
  const auto P = T.place_all(X);
  const double spread = median_s([&] { T.spread(P, F, fp); });
  const double interp = median_s([&] { (void)T.interpolate(P, up); });
  std::printf("| %dD | %s | %d^%d%s | %d%s | %.3f | %.3f | %.3f | %.3f |\n", D, K::name, n, D,
              two ? " + 1 level" : "", nodes, sorted ? " sorted" : " random", 1e6 * place / nodes, 1e6 * spread / nodes, 1e6 * interp / nodes,
              1e6 * (spread + interp) / nodes);
  std::fflush(stdout);
}

void force_rows() {
  const int n = 200000;
  Structure<3> s;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  for (int q = 0; q < n; ++q) s.X.push_back({u(rng), u(rng), u(rng)});
  for (int q = 0; q + 1 < n; ++q) s.springs.push_back({q, q + 1, 1.0, 0.01});
  const double lin = median_s([&] { (void)s.forces(s.X); });
  for (auto& sp : s.springs) sp.law = 1, sp.p[0] = 3.0;
  const double ex = median_s([&] { (void)s.forces(s.X); });
  s.springs.clear();
  for (int q = 1; q + 1 < n; ++q) s.beams.push_back({q - 1, q, q + 1, 1.0, {}});
  const double bm = median_s([&] { (void)s.forces(s.X); });
  std::printf("\n| force (3D, %d nodes) | ns per element |\n|---|---|\n", n);
  std::printf("| spring, linear law | %.1f |\n| spring, exponential law | %.1f |\n| beam | %.1f |\n",
              1e9 * lin / (n - 1), 1e9 * ex / (n - 1), 1e9 * bm / (n - 2));
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  const int nodes = argc > 1 ? std::atoi(argv[1]) : 20000;
  std::printf(
      "| dim | kernel | grid | nodes | place µs/node | spread µs/node | interpolate µs/node | both |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (bool two : {false, true}) {
    transfer_row<2, Peskin4>(256, 64, two, nodes);
    transfer_row<3, Peskin4>(64, 32, two, nodes);
  }
  transfer_row<2, Peskin4>(256, 64, false, nodes, true);
  transfer_row<3, Peskin4>(64, 32, false, nodes, true);
  transfer_row<3, Peskin4>(64, 32, false, 10 * nodes, true);
  transfer_row<2, PiecewiseLinear>(256, 64, false, nodes);
  transfer_row<2, Roma3>(256, 64, false, nodes);
  transfer_row<2, BaoKayePeskin6>(256, 64, false, nodes);
  transfer_row<3, PiecewiseLinear>(64, 32, false, nodes);
  transfer_row<3, Roma3>(64, 32, false, nodes);
  transfer_row<3, BaoKayePeskin6>(64, 32, false, nodes);
  force_rows();
}
