// The composite Poisson solve of fluid::CompositePoisson (hypre ParCSR Krylov preconditioned by
// BoomerAMG or by the geometric composite multigrid CompositeFAC) on fixed
// 2- and 3-level hierarchies of the unit square/cube, ratio 2 (and, FAC only, ratio 4: 2D 2 and 3
// levels, 3D 2 levels, with 1 and 2 passes per application on the levels refined by 4), each level
// over the middle half (per axis) of the one below, boxes of 32 cells per side; −L φ = f with homogeneous
// Dirichlet sides and f = Π sin(π x_d), relative residual 1e-10, zero initial guess. GMRES and BiCGSTAB.
// Prints a Markdown table: set-up (matrix assembly and AMG set-up) and solve wall times on the slowest rank
// (the solve the median of 3), iterations, and µs per unknown per iteration.
//
//   bench_composite_poisson            2D base 128², 3D base 32³
//   bench_composite_poisson n2 n3 [boomeramg|fac]   other base grids (one preconditioner)
//   bench_composite_poisson n2 n3 fac zero-ghosts   FAC's level solves with a ghost of zero beside
//                                                   the coarse–fine interface (fac_coarse_fine_rows off)
//   bench_composite_poisson n2 n3 fac r2levels=N    N PFMG levels on the levels refined by 2
//                                                   (fac_ratio2_pfmg_levels; default 1)
//   bench_composite_poisson n2 n3 fac symmetric     FAC's sweep back down (fac_symmetric)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/nested_hierarchy.h"
#include "fluid/CompositePoisson.h"
#include "fluid/Hypre.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;

namespace {

bool zero_ghosts = false;
int ratio2_pfmg_levels = 1;
bool symmetric = false;

template <int D>
void run(int n, int levels, CompositePoissonOptions::Krylov krylov,
         CompositePoissonOptions::Preconditioner pre, const Comm& comm, int ratio = 2, int passes = 1) {
  const auto h = bench::nested<D>(n, levels, comm, false, ratio);
  std::vector<LevelData<D>> phi, f;
  for (int l = 0; l < h->num_levels(); ++l) {
    phi.emplace_back(h->level(l).layout, h->level(l).owners, 1, 1, comm);
    f.emplace_back(h->level(l).layout, h->level(l).owners, 1, 0, comm);
    f.back().set(h->level(l).geom, [](const std::array<double, D>& x, int) {
      double v = 1;
      for (int d = 0; d < D; ++d) v *= std::sin(M_PI * x[d]);
      return v;
    });
  }
  LevelFields<D> pp, fp;
  for (auto& q : phi) pp.push_back(&q);
  for (auto& q : f) fp.push_back(&q);
  CompositePoissonOptions o;
  o.krylov = krylov;
  o.preconditioner = pre;
  o.fac_ratio4_passes = passes;
  o.fac_coarse_fine_rows = !zero_ghosts;
  o.fac_ratio2_pfmg_levels = ratio2_pfmg_levels;
  o.fac_symmetric = symmetric;
  const ScalarBc<D> bc = [](int, int, const std::array<double, D>&, double) {
    return FaceBc{BcType::dirichlet, 0.0};
  };
  comm.barrier();
  auto t0 = std::chrono::steady_clock::now();
  CompositePoisson<D> solver(*h, 0.0, 1.0, bc, o);
  const double setup = comm.max(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  std::vector<double> times;
  SolveInfo info;
  for (int r = 0; r < 3; ++r) {
    for (auto& q : phi) q.fill(0.0);
    comm.barrier();
    t0 = std::chrono::steady_clock::now();
    info = solver.solve(pp, fp, 0.0);
    times.push_back(comm.max(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
  }
  std::sort(times.begin(), times.end());
  const double solve = times[1];
  const double cells = static_cast<double>(solver.num_unknowns());
  if (comm.rank() == 0)
    std::printf("| %dD | %d^%d | %d | %d | %s | %.0f | %s | %s | %.3f | %.3f | %d | %.3f | %.3f |\n", D, n, D,
                levels, ratio, ratio == 4 ? std::to_string(passes).c_str() : "", cells,
                krylov == CompositePoissonOptions::Krylov::gmres ? "GMRES" : "BiCGSTAB",
                pre == CompositePoissonOptions::Preconditioner::fac ? "FAC" : "BoomerAMG", setup, solve,
                info.iterations, 1e6 * solve / (cells * std::max(info.iterations, 1)), 1e6 * solve / cells);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  HypreSession hypre;
  const Comm comm;
  const int n2 = argc >= 2 ? std::atoi(argv[1]) : 128, n3 = argc >= 3 ? std::atoi(argv[2]) : 32;
  for (int a = 4; a < argc; ++a) {
    const std::string arg = argv[a];
    if (arg == "zero-ghosts") zero_ghosts = true;
    if (arg == "symmetric") symmetric = true;
    if (arg.rfind("r2levels=", 0) == 0) ratio2_pfmg_levels = std::atoi(arg.c_str() + 9);
  }
  if (comm.rank() == 0) {
    std::printf("%d rank(s)\n\n", comm.size());
    std::printf(
        "| dim | base | levels | ratio | ratio-4 passes | unknowns | Krylov | preconditioner | set-up s | "
        "solve s | iterations | µs/unknown/iteration | µs/unknown |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  }
  using P = CompositePoissonOptions::Preconditioner;
  for (auto k : {CompositePoissonOptions::Krylov::gmres, CompositePoissonOptions::Krylov::bicgstab})
    for (P pre : {P::boomeramg, P::fac}) {
      if (argc >= 4 && std::string(argv[3]) != (pre == P::fac ? "fac" : "boomeramg")) continue;
      for (int levels : {2, 3}) run<2>(n2, levels, k, pre, comm);
      for (int levels : {2, 3}) run<3>(n3, levels, k, pre, comm);
      if (pre != P::fac) continue;
      for (int passes : {1, 2}) {
        for (int levels : {2, 3}) run<2>(n2, levels, k, pre, comm, 4, passes);
        run<3>(n3, 2, k, pre, comm, 4, passes);
      }
    }
  return 0;
}
