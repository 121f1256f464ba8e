// The whole IB step (ib/IBMethod.h on INSHierarchyIntegrator: fluid step, spreading, interpolation,
// forces), ms per step, median of the timed steps, and the IB share (force sources + step observers).
// The setups of IBAMR's explicit IB examples that issue 9 compares with (periodic unit box, ρ = 1,
// μ = 0.01, xsPPM7, Peskin4, Δt = 0.1 h_finest, levels made by the structure's tags, boxes of at
// most 64² or 32³):
//   ellipse  IBAMR's ex1 membrane, 304 nodes (semi-axes 0.35, 0.178571, zero-rest springs, T = 1):
//            64², 256², and 32² + 2 levels of ratio 2 (finest ≙ 128²);
//   sphere   362 nodes on a sphere of radius 0.25 (Fibonacci points, 6 nearest, T = 1), 8³ + 2 levels
//            of ratio 4 (finest ≙ 128³);
//   many     3D ellipsoid membranes of 10⁴ and 10⁵ nodes on 64³ (the IB share of a large structure).
// Under mpiexec the rows are the slowest rank's.
//
//   bench_ib_step [steps]      default 8 timed steps after 2
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "amr/Comm.h"
#include "amr/Hierarchy.h"
#include "fluid/Hypre.h"
#include "fluid/INSHierarchyIntegrator.h"
#include "ib/IBMethod.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::ib;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

template <int D>
void row(const char* name, int n, int levels, int ratio, Structure<D> s, int steps, const Comm& comm) {
  HierarchyParams<D> p;
  p.max_levels = levels;
  p.ratios.assign(std::max(0, levels - 1), ratio);
  p.max_box_size = D == 2 ? 64 : 32;
  Box<D> dom(IntVect<D>::constant(0), IntVect<D>::constant(n - 1));
  std::array<double, D> lo{}, hi{};
  std::array<bool, D> per{};
  for (int d = 0; d < D; ++d) hi[d] = 1, per[d] = true;
  Hierarchy<D> h(Geometry<D>(dom, lo, hi, per), p, comm);
  INSOptions o;
  o.scheme = AdvectionScheme::godunov_xsppm7;
  INSHierarchyIntegrator<D> ins(h, FluidProperties{1.0, 0.01}, o);
  ins.initialize([](const std::array<double, D>&, int) { return 0.0; });
  const int nodes = s.size();
  IBMethod<D>::attach(ins, std::move(s));
  ins.init_from_scratch(0.0);
  double hf = 1.0 / n;
  for (int l = 1; l < levels; ++l) hf /= ratio;
  const double dt = 0.1 * hf;
  std::vector<double> wall, ib;
  for (int k = 0; k < steps + 2; ++k) {
    comm.barrier();
    const double t0 = now();
    ins.step(k * dt, dt);
    double w = now() - t0, share = ins.stats().force_s + ins.stats().observer_s;
    w = comm.max(w);
    share = comm.max(share);
    if (k >= 2) wall.push_back(w), ib.push_back(share);
  }
  std::vector<double> sorted = wall;
  std::sort(sorted.begin(), sorted.end());
  const double med = sorted[sorted.size() / 2];
  // The IB share of the median step.
  const auto at = std::find(wall.begin(), wall.end(), med) - wall.begin();
  if (comm.rank() == 0)
    std::printf(
        "| %s | %d | %d^%d%s | %d | %lld | %.1f | %.2f | %.0f %% |\n", name, comm.size(), n, D,
        levels > 1
            ? (" + " + std::to_string(levels - 1) + " levels of ratio " + std::to_string(ratio)).c_str()
            : "",
        nodes, static_cast<long long>(h.num_cells()), 1e3 * med, 1e3 * ib[at], 100 * ib[at] / med);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  HypreSession hypre;
  const Comm comm;
  const int steps = argc > 1 ? std::atoi(argv[1]) : 8;
  if (comm.rank() == 0) {
    std::printf("| case | ranks | grid | nodes | cells | ms per step | IB ms | IB share |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
  }
  const auto ex1 = [] { return ellipse("membrane", {0.5, 0.5}, 0.35, 0.178571, 304, 1.0); };
  row<2>("ellipse", 64, 1, 2, ex1(), steps, comm);
  row<2>("ellipse", 256, 1, 2, ex1(), steps, comm);
  row<2>("ellipse", 32, 3, 2, ex1(), steps, comm);
  row<3>("sphere", 8, 3, 4, ellipsoid("sphere", {0.5, 0.5, 0.5}, {0.25, 0.25, 0.25}, 362, 1.0), steps, comm);
  row<3>("many", 64, 1, 2, ellipsoid("shell", {0.5, 0.5, 0.5}, {0.3, 0.25, 0.2}, 10000, 1.0), steps, comm);
  row<3>("many", 64, 1, 2, ellipsoid("shell", {0.5, 0.5, 0.5}, {0.3, 0.25, 0.2}, 100000, 1.0), steps, comm);
}
