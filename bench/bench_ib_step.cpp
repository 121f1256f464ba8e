// The whole IB step (ib/IBMethod.h on INSHierarchyIntegrator: fluid step, spreading, interpolation,
// forces), ms per step, median of the timed steps, and the IB share (force sources + step observers).
// The setups of IBAMR's explicit IB examples that issue 9 compares with (periodic unit box, ρ = 1,
// μ = 0.01, xsPPM7, Peskin4, Δt = 0.1 h_finest or the structure's stable estimate if less, levels made by the
// structure's tags, boxes of at most 64² or 32³):
//   ellipse  IBAMR's ex1 membrane, 304 nodes (semi-axes 0.35, 0.178571, zero-rest springs, T = 1):
//            64², 256², and 32² + 2 levels of ratio 2 (finest ≙ 128²);
//   sphere   362 nodes on a sphere of radius 0.25 (Fibonacci points, 6 nearest, T = 0.01: its nodes are
//            5 finest cells apart, so a stiffer one lets the fluid through at high speed), 8³ + 2 levels
//            of ratio 4 (finest ≙ 128³);
//   shell    3D ellipsoid membranes of 10⁴ and 10⁵ nodes on 64³ (the IB share of a large structure).
// Under mpiexec the rows are the slowest rank's.
//
//   bench_ib_step [steps [case]]  default 8 timed steps, after 40 (2D), 4 (sphere) or 10 (3D shells)
//                                 untimed ones: from rest the first steps' solves need more iterations
//                                 (the change of u is large against u), which is not the cost of a run;
//                                 case: ellipse64, ellipse256, ellipse_amr, sphere, shell1e4, shell1e5
//                                 (default: all, in this order)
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
#include "ib/Stability.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::ib;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

template <int D>
void row(const char* name, int n, int levels, int ratio, Structure<D> s, int warmup, int steps,
         const Comm& comm) {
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
  o.max_cfl = 1e30;  // a benchmark: the cost of the steps, whatever the flow does
  INSHierarchyIntegrator<D> ins(h, FluidProperties{1.0, 0.01}, o);
  ins.initialize([](const std::array<double, D>&, int) { return 0.0; });
  const int nodes = s.size();
  double hf0 = 1.0 / n;
  for (int l = 1; l < levels; ++l) hf0 /= ratio;
  const double dt = std::min(0.1 * hf0, stable_dt_estimate<D, Peskin4>(s, hf0, 1.0));
  IBMethod<D>::attach(ins, std::move(s));
  ins.init_from_scratch(0.0);
  std::vector<double> wall, ib;
  std::vector<std::string> its;
  for (int k = 0; k < steps + warmup; ++k) {
    comm.barrier();
    const double t0 = now();
    ins.step(k * dt, dt);
    double w = now() - t0, share = ins.stats().force_s + ins.stats().observer_s;
    w = comm.max(w);
    share = comm.max(share);
    const auto& st = ins.stats();
    if (k >= warmup) {
      wall.push_back(w), ib.push_back(share);
      its.push_back(std::to_string(st.mac_iterations) + " / " + std::to_string(st.helmholtz_iterations) +
                    " / " + std::to_string(st.projection_iterations) + " / " +
                    std::to_string(st.pressure_iterations));
    }
  }
  std::vector<double> sorted = wall;
  std::sort(sorted.begin(), sorted.end());
  const double med = sorted[sorted.size() / 2];
  // The IB share of the median step.
  const auto at = std::find(wall.begin(), wall.end(), med) - wall.begin();
  if (comm.rank() == 0)
    std::printf(
        "| %s | %d | %d^%d%s | %d | %lld | %.2e | %.1f | %.2f | %.0f %% | %s |\n", name, comm.size(), n, D,
        levels > 1
            ? (" + " + std::to_string(levels - 1) + " levels of ratio " + std::to_string(ratio)).c_str()
            : "",
        nodes, static_cast<long long>(h.num_cells()), dt, 1e3 * med, 1e3 * ib[at], 100 * ib[at] / med,
        its[at].c_str());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  HypreSession hypre;
  const Comm comm;
  const int steps = argc > 1 ? std::atoi(argv[1]) : 8;
  const std::string only = argc > 2 ? argv[2] : "";
  const auto wanted = [&](const char* c) { return only.empty() || only == c; };
  if (comm.rank() == 0) {
    std::printf(
        "| case | ranks | grid | nodes | cells | Δt | ms per step | IB ms | IB share | its MAC / Helmholtz / "
        "proj. / "
        "pres. |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  }
  const auto ex1 = [] { return ellipse("membrane", {0.5, 0.5}, 0.35, 0.178571, 304, 1.0); };
  if (wanted("ellipse64")) row<2>("ellipse", 64, 1, 2, ex1(), 40, steps, comm);
  if (wanted("ellipse256")) row<2>("ellipse", 256, 1, 2, ex1(), 40, steps, comm);
  if (wanted("ellipse_amr")) row<2>("ellipse", 32, 3, 2, ex1(), 40, steps, comm);
  if (wanted("sphere"))
    row<3>("sphere", 8, 3, 4, ellipsoid("sphere", {0.5, 0.5, 0.5}, {0.25, 0.25, 0.25}, 362, 0.01), 4, steps,
           comm);
  if (wanted("shell1e4"))
    row<3>("shell", 64, 1, 2, ellipsoid("shell", {0.5, 0.5, 0.5}, {0.3, 0.25, 0.2}, 10000, 1.0), 10, steps,
           comm);
  if (wanted("shell1e5"))
    row<3>("shell", 64, 1, 2, ellipsoid("shell", {0.5, 0.5, 0.5}, {0.3, 0.25, 0.2}, 100000, 1.0), 10, steps,
           comm);
}
