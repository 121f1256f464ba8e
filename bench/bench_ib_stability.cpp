// The largest stable Δt of the explicit IB step (ib/IBMethod.h) against the estimate of
// ib/Stability.h, found by bisection, for two structures in a periodic unit square (ρ = 1, μ = 0.1,
// Peskin4, one level):
//   membrane  IBAMR's ex1 ellipse (semi-axes 0.35, 0.178571), zero-rest-length springs, tension T,
//             nodes half a cell apart;
//   fiber     a sine-arched fiber across the box (0.2 … 0.8, amplitude 0.05), stretching stiffness 1,
//             bending stiffness K_b, nodes half a cell apart.
// A Δt is stable when 300 steps (or to t = 0.5 if that is fewer steps) end with finite positions, no
// node halted, and a total energy (elastic + kinetic) no more than 1 % above the start's (these runs
// only lose energy when stable). Bisection in log Δt between a stable and an unstable Δt, 9 halvings
// (0.3 % apart). Prints a Markdown table and, with an argument, a CSV of it for
// scripts/plot_stability.py.
//
//   bench_ib_stability [out.csv]
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "amr/Comm.h"
#include "amr/Composite.h"
#include "fluid/Hypre.h"
#include "fluid/INSHierarchyIntegrator.h"
#include "ib/IBMethod.h"
#include "ib/Stability.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::ib;

namespace {

struct Case {
  std::string structure;
  double stiffness;  // T for the membrane, K_b for the fiber
  int n;
};

Structure<2> make(const Case& c) {
  const double h = 1.0 / c.n;
  if (c.structure == "membrane") {
    const int nodes = static_cast<int>(std::ceil(2 * M_PI * 0.25 / (0.5 * h)));
    return ellipse("membrane", {0.5, 0.5}, 0.35, 0.178571, nodes, c.stiffness);
  }
  const int nodes = 1 + static_cast<int>(std::ceil(0.6 / (0.5 * h)));
  Structure<2> s = fiber<2>("fiber", {0.2, 0.5}, {0.8, 0.5}, nodes, 1.0, c.stiffness, false, false);
  // Arch it: the reference (straight, C = 0) is its rest shape, so it springs back.
  for (int q = 0; q < nodes; ++q) s.X[q][1] += 0.05 * std::sin(M_PI * q / (nodes - 1));
  return s;
}

double total_energy(const INSHierarchyIntegrator<2>& ins, const IBMethod<2>& ib) {
  double ke = 0;
  for (int c = 0; c < 2; ++c)
    ke += 0.5 * composite_integral<2>(ins.hierarchy(), ins.fields(), ins.velocity_field(), c,
                                      [](double v, const std::array<double, 2>&) { return v * v; });
  return ke + ib.structure().energy(ib.positions());
}

bool stable(const Case& c, double dt) {
  HierarchyParams<2> p;
  Hierarchy<2> h(Geometry<2>(Box<2>({0, 0}, {c.n - 1, c.n - 1}), {0, 0}, {1, 1}, {true, true}), p);
  INSOptions o;
  o.scheme = AdvectionScheme::godunov_xsppm7;
  o.max_cfl = 1e30;  // the energy decides, not the Courant check
  INSHierarchyIntegrator<2> ins(h, FluidProperties{1.0, 0.1}, o);
  ins.initialize([](const std::array<double, 2>&, int) { return 0.0; });
  ins.init_from_scratch(0.0);
  auto ib = IBMethod<2>::attach(ins, make(c));
  const double e0 = total_energy(ins, *ib);
  const int steps = std::min(300, static_cast<int>(std::ceil(0.5 / dt)));
  try {
    for (int s = 0; s < steps; ++s) {
      ins.step(s * dt, dt);
      if (s % 10 == 9 && !(total_energy(ins, *ib) <= 1.01 * e0)) return false;
    }
  } catch (const std::exception&) {
    return false;  // a node out of the domain, a solver that failed to converge, ...
  }
  return total_energy(ins, *ib) <= 1.01 * e0;
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  HypreSession hypre;
  std::vector<Case> cases;
  for (int n : {32, 64, 128})
    for (double T : {1.0, 10.0, 100.0}) cases.push_back({"membrane", T, n});
  for (int n : {32, 64, 128})
    for (double Kb : {1e-3, 1e-2, 1e-1}) cases.push_back({"fiber", Kb, n});
  std::printf("| structure | stiffness | grid | κ_max | estimate (C = 1) | largest stable Δt | ratio |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  std::ofstream csv;
  if (argc > 1) {
    csv.open(argv[1]);
    csv << "structure,stiffness,n,kappa,estimate_c1,measured,C\n";
  }
  for (const Case& c : cases) {
    const Structure<2> s = make(c);
    const double est = stable_dt_estimate<2, Peskin4>(s, 1.0 / c.n, 1.0) / kStabilityConstant;
    double lo = est / 16, hi = est * 64;
    while (!stable(c, lo) && lo > est * 1e-4) lo /= 4;
    for (int k = 0; k < 9; ++k) {
      const double mid = std::sqrt(lo * hi);
      (stable(c, mid) ? lo : hi) = mid;
    }
    std::printf("| %s | %g | %d² | %.4g | %.3e | %.3e | %.2f |\n", c.structure.c_str(), c.stiffness, c.n,
                stiffness_bound(s, s.X), est, lo, lo / est);
    std::fflush(stdout);
    if (csv)
      csv << c.structure << "," << c.stiffness << "," << c.n << "," << stiffness_bound(s, s.X) << "," << est
          << "," << lo << "," << kStabilityConstant << "\n";
  }
}
