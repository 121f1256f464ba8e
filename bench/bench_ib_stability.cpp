// The largest stable Δt of the explicit IB step (ib/IBMethod.h) against the estimate of
// ib/Stability.h, found by bisection, for six structures in a periodic unit box (ρ = 1, μ = 0.1 and
// 0.01, Peskin4, one level):
//   membrane  IBAMR's ex1 ellipse (semi-axes 0.35, 0.178571), zero-rest-length springs, tension T,
//             nodes half a cell apart;
//   fiber     a sine-arched fiber across the box (0.2 … 0.8, amplitude 0.05), stretching stiffness 1,
//             bending stiffness K_b, nodes half a cell apart;
//   shell     3D: the ellipsoid (0.3, 0.25, 0.2) of Fibonacci nodes half a cell apart, each joined to
//             its 6 nearest, tension T;
//   wall      a straight line of nodes half a cell apart (0.2 … 0.8), stretching stiffness 1 along it,
//             every node a target of stiffness k_t on the line, started arched by 0.005 (the
//             target-held walls of the valve scenes);
//   targets   the same without the springs;
//   held_shell  3D: the shell of tension 1, every node a target of stiffness k_t where it was built,
//             started 0.5 % out.
// A Δt is stable when 300 steps (or to t = 0.5 if that is fewer steps) end with finite positions, no
// node halted, and a total energy (elastic + kinetic) no more than 1 % above the start's (these runs
// only lose energy when stable); the advective Courant number is not limited (the table's last column
// is its largest value over the largest stable run: above 1 the limit found is the advection's, which
// a scene's Courant control keeps away). Bisection in log Δt between a stable and an unstable Δt, 9 halvings
// (0.3 % apart). Prints a Markdown table and, with an argument, a CSV of it for
// scripts/plot_stability.py (its column C: the scenes' estimate over the estimate with the constants
// 1, C_IB for springs alone, C_T for targets alone, between them for both).
//
//   bench_ib_stability [out.csv|-] [structure [N,MU,K]]   (membrane, fiber, shell, wall, targets,
//                      held_shell; default all; N,MU,K one case of the structure: grid, μ, stiffness)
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
  std::string structure;  // membrane, fiber (2D); shell (3D)
  double stiffness;       // T for the membranes, K_b for the fiber
  int n;
  double mu = 0.1;
  int dim() const { return structure == "shell" || structure == "held_shell" ? 3 : 2; }
};

template <int D>
Structure<D> make(const Case& c) {
  const double h = 1.0 / c.n;
  if constexpr (D == 3) {
    const double R = std::cbrt(0.3 * 0.25 * 0.2);
    const int nodes = static_cast<int>(std::ceil(4 * M_PI * R * R / (0.25 * h * h)));
    if (c.structure == "held_shell") {
      // Tension 1, every node a target of stiffness k_t at its place; the nodes start 0.5 % out (a
      // small start keeps the flow slow: the coupling's limit, not the advection's, is measured).
      Structure<3> s = ellipsoid("held_shell", {0.5, 0.5, 0.5}, {0.3, 0.25, 0.2}, nodes, 1.0);
      for (std::size_t q = 0; q < s.X.size(); ++q) {
        s.targets.push_back({static_cast<int>(q), c.stiffness, 0.0, s.X[q]});
        for (int d = 0; d < 3; ++d) s.X[q][d] = 0.5 + 1.005 * (s.X[q][d] - 0.5);
      }
      return s;
    }
    return ellipsoid("shell", {0.5, 0.5, 0.5}, {0.3, 0.25, 0.2}, nodes, c.stiffness);
  } else {
    if (c.structure == "wall" || c.structure == "targets") {
      // A straight wall of nodes h/2 apart, every node a target of stiffness k_t on the straight
      // line, started arched by 0.005 (small, so that the flow stays slow: the coupling's limit, not
      // the advection's, is measured); "wall" has stretching stiffness 1 along it, "targets" none.
      const int nodes = 1 + static_cast<int>(std::ceil(0.6 / (0.5 * h)));
      Structure<2> s = fiber<2>(c.structure, {0.2, 0.5}, {0.8, 0.5}, nodes, c.structure == "wall" ? 1.0 : 0.0,
                                0.0, false, false);
      if (c.structure == "targets") s.springs.clear();
      for (int q = 0; q < nodes; ++q) {
        s.targets.push_back({q, c.stiffness, 0.0, s.X[q]});
        s.X[q][1] += 0.005 * std::sin(M_PI * q / (nodes - 1));
      }
      return s;
    }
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
}

template <int D>
double total_energy(const INSHierarchyIntegrator<D>& ins, const IBMethod<D>& ib) {
  double ke = 0;
  for (int c = 0; c < D; ++c)
    ke += 0.5 * composite_integral<D>(ins.hierarchy(), ins.fields(), ins.velocity_field(), c,
                                      [](double v, const std::array<double, D>&) { return v * v; });
  return ke + ib.structure().energy(ib.positions());
}

// The largest advective Courant number max|u|Δt/h of the last run that stable() found stable: the
// bench does not stop at 1 (a scene does), so a limit reached above 1 is the advection's, not the
// coupling's.
double last_courant = 0;

template <int D>
bool stable(const Case& c, double dt) {
  HierarchyParams<D> p;
  p.max_box_size = D == 2 ? 64 : 32;
  std::array<double, D> lo{}, hi{};
  std::array<bool, D> per{};
  for (int d = 0; d < D; ++d) hi[d] = 1, per[d] = true;
  Hierarchy<D> h(Geometry<D>(Box<D>(IntVect<D>::constant(0), IntVect<D>::constant(c.n - 1)), lo, hi, per), p);
  INSOptions o;
  o.scheme = AdvectionScheme::godunov_xsppm7;
  o.max_cfl = 1e30;  // the energy decides, not the Courant check
  INSHierarchyIntegrator<D> ins(h, FluidProperties{1.0, c.mu}, o);
  ins.initialize([](const std::array<double, D>&, int) { return 0.0; });
  ins.init_from_scratch(0.0);
  auto ib = IBMethod<D>::attach(ins, make<D>(c));
  const double e0 = total_energy(ins, *ib);
  const int steps = std::min(300, static_cast<int>(std::ceil(0.5 / dt)));
  double courant = 0;
  try {
    for (int s = 0; s < steps; ++s) {
      courant = std::max(courant, ins.courant_number(dt));
      ins.step(s * dt, dt);
      if (s % 10 == 9 && !(total_energy(ins, *ib) <= 1.01 * e0)) return false;
    }
  } catch (const std::exception&) {
    return false;  // a node out of the domain, an energy that grew, a solver that failed, ...
  }
  if (!(total_energy(ins, *ib) <= 1.01 * e0)) return false;
  last_courant = courant;
  return true;
}

template <int D>
void measure(const Case& c, std::ofstream& csv) {
  const Structure<D> s = make<D>(c);
  const double est = stable_dt_estimate<D, Peskin4>(s, 1.0 / c.n, 1.0, open_sides(s, 1.0 / c.n), 1.0, 1.0);
  double lo = est / 16, hi = est * 64;
  while (!stable<D>(c, lo) && lo > est * 1e-4) lo /= 4;
  double courant = last_courant;
  for (int k = 0; k < 9; ++k) {
    const double mid = std::sqrt(lo * hi);
    if (stable<D>(c, mid)) {
      lo = mid;
      courant = last_courant;
    } else {
      hi = mid;
    }
  }
  std::printf("| %s | %g | %d^%d | %g | %.4g | %.3e | %.3e | %.2f | %.2f |\n", c.structure.c_str(),
              c.stiffness, c.n, D, c.mu, stiffness_bound(s, s.X), est, lo, lo / est, courant);
  std::fflush(stdout);
  if (csv)
    csv << c.structure << "," << c.stiffness << "," << c.n << "," << c.mu << "," << stiffness_bound(s, s.X)
        << "," << est << "," << lo << ","
        << stable_dt_estimate<D, Peskin4>(s, 1.0 / c.n, 1.0, open_sides(s, 1.0 / c.n)) / est << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  HypreSession hypre;
  const std::string only = argc > 2 ? argv[2] : "";
  // A fourth argument "N,MU,K" measures that one case of the structure instead (e.g. a finer grid).
  const std::string one = argc > 3 ? argv[3] : "";
  std::vector<Case> cases;
  for (double mu : {0.1, 0.01})
    for (int n : {32, 64, 128})
      for (double T : {1.0, 10.0, 100.0}) cases.push_back({"membrane", T, n, mu});
  for (int n : {32, 64, 128})
    for (double Kb : {1e-3, 1e-2, 1e-1}) cases.push_back({"fiber", Kb, n});
  for (double mu : {0.1, 0.01})
    for (int n : {16, 32})
      for (double T : {0.1, 1.0}) cases.push_back({"shell", T, n, mu});
  // Target-held structures (the walls of the valve scenes): k_t from below to far above the springs'
  // 2/h.
  for (const char* kind : {"wall", "targets"})
    for (double mu : {0.1, 0.01})
      for (int n : {32, 64, 128})
        for (double kt : {10.0, 100.0, 1000.0}) cases.push_back({kind, kt, n, mu});
  for (double mu : {0.1, 0.01})
    for (int n : {16, 32})
      for (double kt : {10.0, 100.0}) cases.push_back({"held_shell", kt, n, mu});
  std::printf(
      "| structure | stiffness | grid | μ | κ_max | estimate (C = 1) | largest stable Δt | ratio | max "
      "Courant |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  std::ofstream csv;
  if (argc > 1 && std::string(argv[1]) != "-") {
    csv.open(argv[1]);
    csv << "structure,stiffness,n,mu,kappa,estimate_c1,measured,C\n";
  }
  if (!one.empty()) {
    Case c{only, 0, 0};
    if (std::sscanf(one.c_str(), "%d,%lf,%lf", &c.n, &c.mu, &c.stiffness) != 3 || only.empty()) {
      std::fprintf(stderr, "bench_ib_stability: give the structure and N,MU,K, e.g. targets 256,0.01,1000\n");
      return 2;
    }
    cases = {c};
  }
  for (const Case& c : cases) {
    if (!only.empty() && c.structure + "/" + std::to_string(c.mu) != only && c.structure != only) continue;
    if (c.dim() == 3)
      measure<3>(c, csv);
    else
      measure<2>(c, csv);
  }
}
