// The option sweep of fluid::CompositePoisson's BoomerAMG preconditioner and Krylov method
// (docs/performance.md, "Composite Poisson solve"): each variant is applied to the options of the
// reference (the defaults before the sweep: GMRES, HMIS, extended+i with P_max 4, one sweep of hybrid
// symmetric Gauss–Seidel, strength 0.25 in 2D / 0.5 in 3D), on a fixed hierarchy of bench/nested_hierarchy.h,
// −L φ = f from a zero guess to the relative residual 1e-10. Dirichlet: f = Π sin(π x_d); periodic (the
// singular problem of the integrator's projections): f = Π sin(2π x_d); helmholtz: periodic, the
// integrator's Crank–Nicolson problem (ρ/Δt − (μ/2) L) φ = f with ρ = 1, μ = 0.01, Δt = 0.25 h_fine (the
// step of bench_ins_hierarchy). The solves of the reference and
// of the variant alternate, 5 of each, so that the ratio of their medians holds on a busy machine; the
// reference is set up again next to each variant for the ratio of set-up times.
//
//   bench_composite_options [dim=3] [n=32] [levels=2] [dirichlet|periodic|helmholtz] [variant ...]
//
// A variant is a comma-separated list of key=value: krylov=gmres|fgmres|bicgstab, coarsen=hmis|pmis|
// falgout, interp=exti|exticc|std, pmax=N, theta=X, relax=hsgs|hgs|l1sgs|l1gs|l1jac, sweeps=N, agg=N,
// cf=0|1; "ref" is the reference alone, "new" the current defaults. Without variants, a built-in list
// is run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "bench/nested_hierarchy.h"
#include "fluid/CompositePoisson.h"
#include "fluid/Hypre.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using O = CompositePoissonOptions;

namespace {

// The defaults before this sweep, spelled out so that the table stays comparable.
O reference(int dim) {
  O o;
  o.krylov = O::Krylov::gmres;
  o.strong_threshold = dim == 2 ? 0.25 : 0.5;
  o.coarsening = O::Coarsening::hmis;
  o.interpolation = O::Interpolation::ext_i;
  o.interp_max_elements = 4;
  o.relaxation = O::Relaxation::hybrid_sym_gs;
  o.sweeps = 1;
  o.aggressive_levels = 0;
  o.cf_relax_order = false;
  return o;
}

[[noreturn]] void bad(const std::string& what) {
  std::fprintf(stderr, "bench_composite_options: %s\n", what.c_str());
  std::exit(2);
}

O parse_variant(const std::string& spec, int dim) {
  O o = reference(dim);
  if (spec == "ref") return o;
  if (spec == "new") return O{};
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) bad("variant item '" + item + "' is not key=value");
    const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    if (k == "krylov")
      o.krylov = v == "gmres"      ? O::Krylov::gmres
                 : v == "fgmres"   ? O::Krylov::flexgmres
                 : v == "bicgstab" ? O::Krylov::bicgstab
                                   : (bad("krylov=" + v), O::Krylov::gmres);
    else if (k == "coarsen")
      o.coarsening = v == "hmis"      ? O::Coarsening::hmis
                     : v == "pmis"    ? O::Coarsening::pmis
                     : v == "falgout" ? O::Coarsening::falgout
                                      : (bad("coarsen=" + v), O::Coarsening::hmis);
    else if (k == "interp")
      o.interpolation = v == "exti"     ? O::Interpolation::ext_i
                        : v == "exticc" ? O::Interpolation::ext_i_cc
                        : v == "std"    ? O::Interpolation::standard
                                        : (bad("interp=" + v), O::Interpolation::ext_i);
    else if (k == "relax")
      o.relaxation = v == "hsgs"    ? O::Relaxation::hybrid_sym_gs
                     : v == "hgs"   ? O::Relaxation::hybrid_gs
                     : v == "l1sgs" ? O::Relaxation::l1_sym_gs
                     : v == "l1gs"  ? O::Relaxation::l1_gs
                     : v == "l1jac" ? O::Relaxation::l1_jacobi
                                    : (bad("relax=" + v), O::Relaxation::hybrid_sym_gs);
    else if (k == "pmax")
      o.interp_max_elements = std::atoi(v.c_str());
    else if (k == "theta")
      o.strong_threshold = std::atof(v.c_str());
    else if (k == "sweeps")
      o.sweeps = std::atoi(v.c_str());
    else if (k == "agg")
      o.aggressive_levels = std::atoi(v.c_str());
    else if (k == "cf")
      o.cf_relax_order = std::atoi(v.c_str()) != 0;
    else
      bad("unknown variant key '" + k + "'");
  }
  return o;
}

template <int D>
struct Problem {
  std::unique_ptr<Hierarchy<D>> h;
  std::vector<LevelData<D>> phi, f;
  LevelFields<D> pp, fp;
  ScalarBc<D> bc;
};

template <int D>
Problem<D> make_problem(int n, int levels, bool periodic, const Comm& comm) {
  Problem<D> p;
  p.h = bench::nested<D>(n, levels, comm, periodic);
  const double k = periodic ? 2 * M_PI : M_PI;
  for (int l = 0; l < p.h->num_levels(); ++l) {
    p.phi.emplace_back(p.h->level(l).layout, p.h->level(l).owners, 1, 1, comm);
    p.f.emplace_back(p.h->level(l).layout, p.h->level(l).owners, 1, 0, comm);
    p.f.back().set(p.h->level(l).geom, [k](const std::array<double, D>& x, int) {
      double v = 1;
      for (int d = 0; d < D; ++d) v *= std::sin(k * x[d]);
      return v;
    });
  }
  for (auto& q : p.phi) p.pp.push_back(&q);
  for (auto& q : p.f) p.fp.push_back(&q);
  p.bc = [](int, int, const std::array<double, D>&, double) { return FaceBc{BcType::dirichlet, 0.0}; };
  return p;
}

template <int D>
double timed_solve(Problem<D>& p, CompositePoisson<D>& s, const Comm& comm, int& its) {
  for (auto& q : p.phi) q.fill(0.0);
  comm.barrier();
  const auto t0 = std::chrono::steady_clock::now();
  its = s.solve(p.pp, p.fp, 0.0).iterations;
  return comm.max(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

template <int D>
void run(int n, int levels, bool periodic, bool helmholtz, const std::vector<std::string>& variants,
         const Comm& comm) {
  Problem<D> p = make_problem<D>(n, levels, periodic, comm);
  const double hf = 1.0 / (n << (levels - 1));
  const double alpha = helmholtz ? 1.0 / (0.25 * hf) : 0.0, beta = helmholtz ? 0.005 : 1.0;
  CompositePoisson<D> ref(*p.h, alpha, beta, p.bc, reference(D));
  if (comm.rank() == 0) {
    std::printf("%dD, base %d^%d, %d levels, %s, %lld unknowns, %d rank(s)\n\n", D, n, D, levels,
                helmholtz  ? "periodic Helmholtz"
                : periodic ? "periodic"
                           : "Dirichlet",
                static_cast<long long>(ref.num_unknowns()), comm.size());
    std::printf(
        "| variant | set-up s | solve s | iterations | V-cycles | reference solve s | solve / reference | "
        "set-up / reference |\n|---|---|---|---|---|---|---|---|\n");
  }
  for (const auto& v : variants) {
    const O o = parse_variant(v, D);
    comm.barrier();
    std::unique_ptr<CompositePoisson<D>> s;
    double setup = 0, ref_setup = 0;
    {
      // The reference's set-up again, next to the variant's, for the ratio.
      CompositePoisson<D> again(*p.h, alpha, beta, p.bc, reference(D));
      ref_setup = comm.max(again.setup_seconds());
    }
    try {
      s = std::make_unique<CompositePoisson<D>>(*p.h, alpha, beta, p.bc, o);
      setup = comm.max(s->setup_seconds());
    } catch (const std::exception& e) {
      if (comm.rank() == 0) std::printf("| %s | set-up failed: %s |\n", v.c_str(), e.what());
      continue;
    }
    std::vector<double> tr, tv;
    int its_ref = 0, its = 0;
    bool failed = false;
    for (int r = 0; r < 5 && !failed; ++r) {
      tr.push_back(timed_solve(p, ref, comm, its_ref));
      try {
        tv.push_back(timed_solve(p, *s, comm, its));
      } catch (const std::exception&) {
        failed = true;
      }
    }
    if (comm.rank() != 0) continue;
    if (failed) {
      std::printf("| %s | %.3f | no convergence in 100 iterations | | | | | |\n", v.c_str(), setup);
      continue;
    }
    const int cycles = o.krylov == O::Krylov::bicgstab ? 2 * its : its;
    std::printf("| %s | %.3f | %.3f | %d | %d | %.3f | %.2f | %.2f |\n", v.c_str(), setup, median(tv), its,
                cycles, median(tr), median(tv) / median(tr), setup / ref_setup);
    std::fflush(stdout);
  }
}

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(&argc, &argv);
  HypreSession hypre;
  const Comm comm;
  const int dim = argc >= 2 ? std::atoi(argv[1]) : 3;
  const int n = argc >= 3 ? std::atoi(argv[2]) : 32;
  const int levels = argc >= 4 ? std::atoi(argv[3]) : 2;
  const std::string bc = argc >= 5 ? argv[4] : "dirichlet";
  if (bc != "dirichlet" && bc != "periodic" && bc != "helmholtz")
    bad("expected dirichlet, periodic or helmholtz, got " + bc);
  const bool helmholtz = bc == "helmholtz", periodic = helmholtz || bc == "periodic";
  std::vector<std::string> variants(argv + std::min(argc, 5), argv + argc);
  if (variants.empty())
    variants = {"ref",           "theta=0.25", "theta=0.6",   "coarsen=pmis",  "coarsen=falgout",
                "interp=exticc", "interp=std", "pmax=0",      "pmax=6",        "relax=hgs",
                "relax=l1sgs",   "relax=l1gs", "relax=l1jac", "sweeps=2",      "relax=l1jac,sweeps=2",
                "agg=1",         "agg=2",      "cf=1",        "krylov=fgmres", "krylov=bicgstab"};
  if (dim == 2)
    run<2>(n, levels, periodic, helmholtz, variants, comm);
  else if (dim == 3)
    run<3>(n, levels, periodic, helmholtz, variants, comm);
  else
    bad("dim must be 2 or 3");
  return 0;
}
