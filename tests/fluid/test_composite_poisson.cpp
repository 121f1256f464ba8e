// CompositePoisson: (α I − β L^comp) φ = f solved as one system over all levels. Its solution
// satisfies the matrix-free composite operator; manufactured solutions converge at second order in
// the max norm on 2- and 3-level hierarchies (ratios 2 and 4, 2D and 3D, Dirichlet and periodic) with
// errors close to the uniform fine grid's; on one level it is CellPoisson.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "bench/nested_hierarchy.h"
#include "fluid/CellPoisson.h"
#include "fluid/CompositePoisson.h"
#include "tests/fluid/composite_setup.h"
#include "tests/fluid/hypre_env.h"
#include "tests/fluid/manufactured.h"

using namespace valveflow;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;
using amr::Box;
using amr::IntVect;

namespace {

// Level 1: an L-shape (2D) or two boxes (3D) in the middle of n0 = 8·k cells; level 2 inside it.
template <int D>
Config<D> hierarchy_config(int levels, std::vector<int> ratios, bool periodic) {
  Config<D> c;
  c.n0 = D == 2 ? 16 : 8;
  c.ratios = ratios;
  c.periodic.fill(periodic);
  if (D == 2)
    c.boxes.push_back({cbox<D>({4, 4, 0}, {11, 7, 0}), cbox<D>({4, 8, 0}, {7, 11, 0})});
  else
    c.boxes.push_back({cbox<D>({2, 2, 2}, {5, 3, 5}), cbox<D>({2, 4, 2}, {3, 5, 5})});
  if (levels > 2) {
    const int R = ratios[0];
    const int a = (D == 2 ? 5 : 2) * R + (D == 2 ? 0 : 1) * 0;
    const int w = D == 2 ? 2 * R : R;
    c.boxes.push_back({cbox<D>({a, a, a}, {a + w - 1, a + w - 1, a + w - 1})});
  }
  return c;
}

struct Result {
  double err = 0;
  double residual = 0;  // max |f − A φ| / max |f| through the matrix-free operator
  int iterations = 0;
  std::int64_t unknowns = 0;
  bool jacobi = false;            // the solver chose diagonal scaling
  bool jacobi_iteration = false;  // and the Jacobi iteration before any Krylov solve
  double rel_residual = 0;        // the solver's ||b − Aφ|| / ||b||
};

// A Gaussian bump φ = exp(−|x − c|²/σ²), negligible (< 1e-15) at the domain sides: a solution whose
// truncation error lives where the grid is fine, to compare AMR with the uniform fine grid.
template <int D>
struct Bump {
  std::array<double, D> c{};
  double sigma = 0.05;
  Bump() = default;
  explicit Bump(const std::array<bool, D>&) {}
  double phi(const std::array<double, D>& x) const {
    double r2 = 0;
    for (int d = 0; d < D; ++d) r2 += (x[d] - c[d]) * (x[d] - c[d]);
    return std::exp(-r2 / (sigma * sigma));
  }
  double rhs(const std::array<double, D>& x, double alpha, double beta) const {
    double r2 = 0;
    for (int d = 0; d < D; ++d) r2 += (x[d] - c[d]) * (x[d] - c[d]);
    const double s2 = sigma * sigma;
    return (alpha - beta * (4 * r2 / (s2 * s2) - 2 * D / s2)) * phi(x);
  }
  FaceBc dirichlet(const std::array<double, D>& x) const { return {BcType::dirichlet, phi(x)}; }
};

template <int D, typename M = Manufactured<D>>
Result solve_manufactured(const Config<D>& c, int scale, const CompositePoissonOptions& opt = {},
                          double alpha = 0.0, double beta = 1.0, Comm comm = Comm(),
                          const M* exact = nullptr) {
  auto h = make_hierarchy(c, scale, comm);
  const M m = exact ? *exact : M(c.periodic);
  const ScalarBc<D> bc = [&m](int, int, const std::array<double, D>& x, double) { return m.dirichlet(x); };
  CompositePoisson<D> solver(*h, alpha, beta, bc, opt);
  Field<D> phi(*h, 1, 1), f(*h, 1, 0), r(*h, 1, 0);
  f.set(*h, [&](const auto& x, int) { return m.rhs(x, alpha, beta); });
  const SolveInfo info = solver.solve(phi.ptrs(), f.ptrs(), 0.0);
  Result res;
  res.iterations = info.iterations;
  res.unknowns = solver.num_unknowns();
  res.jacobi = solver.uses_jacobi();
  res.jacobi_iteration = solver.uses_jacobi_iteration();
  res.rel_residual = info.rel_residual;
  // The exact solution of the singular periodic problem is fixed by zero mean, which φ has too.
  double fmax = 0, fmean = 0;
  if (solver.singular()) {
    // The solver removes the volume-weighted mean of f (the range of the singular operator).
    double sv = 0, sw = 0;
    for_each_uncovered(*h, f, [&](int l, int li, const IntVect<D>& i) {
      sv += h->level(l).geom.cell_volume() * f.data[l].patch(li)(i);
      sw += h->level(l).geom.cell_volume();
    });
    fmean = h->comm().sum(sv) / h->comm().sum(sw);
  }
  solver.apply(phi.ptrs(), r.ptrs(), 0.0);
  for_each_uncovered(*h, phi, [&](int l, int li, const IntVect<D>& i) {
    const auto x = h->level(l).geom.center(i);
    res.err = std::max(res.err, std::abs(phi.data[l].patch(li)(i) - m.phi(x)));
    res.residual =
        std::max(res.residual, std::abs(r.data[l].patch(li)(i) - (f.data[l].patch(li)(i) - fmean)));
    fmax = std::max(fmax, std::abs(f.data[l].patch(li)(i)));
  });
  res.err = h->comm().max(res.err);
  res.residual = h->comm().max(res.residual) / h->comm().max(fmax);
  return res;
}

// Fitted max-norm order over scales 1, 2, 4, each solution also checked against the matrix-free
// operator; the error at scale `cmp` is compared with the uniform grid at the same finest spacing.
template <int D>
void converges(int levels, std::vector<int> ratios, bool periodic, int cmp_scale) {
  const Config<D> c = hierarchy_config<D>(levels, ratios, periodic);
  int rtot = 1;
  for (int l = 0; l + 1 < levels; ++l) rtot *= ratios[l];
  std::vector<double> hs, es;
  for (int s : {1, 2, 4}) {
    const Result r = solve_manufactured(c, s);
    std::printf(
        "D=%d levels=%d ratios=%d,%d %s scale %d: %lld unknowns, %d iterations, max error %.3e, "
        "matrix-free residual %.1e\n",
        D, levels, ratios[0], ratios.size() > 1 ? ratios[1] : 0, periodic ? "periodic" : "Dirichlet", s,
        static_cast<long long>(r.unknowns), r.iterations, r.err, r.residual);
    // The solver stops at ||r̃||₂ ≤ tol ||b̃||₂ in volume-scaled rows r̃ = V r, so the unscaled max-norm
    // residual is bounded by tol · sqrt(N) · V_max / V_min relative to max |f|; a matrix that is not the
    // matrix-free operator leaves O(1) relative residuals at the interface.
    const double bound = 1e-10 * std::sqrt(static_cast<double>(r.unknowns)) * std::pow(rtot, D);
    EXPECT_LT(r.residual, bound) << "the assembled matrix is not the matrix-free composite operator";
    // The project's target, 1e-10 in at most 10 V-cycles (measured 7–9, docs/performance.md).
    EXPECT_LE(r.iterations, 10);
    hs.push_back(1.0 / s);
    es.push_back(r.err);
  }
  const double p = amr::testing::fitted_order(hs, es);
  std::printf("  fitted order %.2f\n", p);
  EXPECT_GE(p, 1.9);
  Config<D> uni;
  uni.n0 = c.n0;
  uni.periodic = c.periodic;
  // A bump inside the finest level: AMR against the uniform grid of the finest spacing.
  Bump<D> bump;
  const Box<D> top = scaled(c.boxes.back()[0], cmp_scale).refine(ratios[levels - 2]);
  const auto hierarchy = make_hierarchy(c, cmp_scale);  // keeps the geometry below alive
  const amr::Geometry<D> gtop = hierarchy->geometry(levels - 1);
  for (int d = 0; d < D; ++d) bump.c[d] = 0.5 * (gtop.center(d, top.lo[d]) + gtop.center(d, top.hi[d]));
  bump.sigma = 0.02;
  const Result a = solve_manufactured<D, Bump<D>>(c, cmp_scale, {}, 0.0, 1.0, Comm(), &bump);
  const Result u = solve_manufactured<D, Bump<D>>(uni, cmp_scale * rtot, {}, 0.0, 1.0, Comm(), &bump);
  const double ratio = a.err / u.err;
  std::printf(
      "  bump at scale %d: AMR max error %.3e (%lld unknowns), uniform fine grid %.3e (%lld unknowns), "
      "AMR / uniform = %.2f\n",
      cmp_scale, a.err, static_cast<long long>(a.unknowns), u.err, static_cast<long long>(u.unknowns), ratio);
  EXPECT_LE(ratio, 1.3);
}

}  // namespace

TEST(CompositePoisson, SecondOrderTwoLevelsRatio2DirichletIn2D) { converges<2>(2, {2}, false, 2); }
TEST(CompositePoisson, SecondOrderTwoLevelsRatio4PeriodicIn2D) { converges<2>(2, {4}, true, 2); }
TEST(CompositePoisson, SecondOrderThreeLevelsRatios2And4DirichletIn2D) { converges<2>(3, {2, 4}, false, 1); }
TEST(CompositePoisson, SecondOrderThreeLevelsRatios4And2PeriodicIn2D) { converges<2>(3, {4, 2}, true, 1); }
TEST(CompositePoisson, SecondOrderTwoLevelsRatio2DirichletIn3D) { converges<3>(2, {2}, false, 1); }
TEST(CompositePoisson, SecondOrderTwoLevelsRatio4PeriodicIn3D) { converges<3>(2, {4}, true, 1); }

TEST(CompositePoisson, OneLevelAgreesWithCellPoisson) {
  for (bool periodic : {false, true}) {
    Config<2> c;
    c.n0 = 32;
    c.periodic.fill(periodic);
    auto h = make_hierarchy(c, 1);
    const Manufactured<2> m(c.periodic);
    const ScalarBc<2> bc = [&m](int, int, const std::array<double, 2>& x, double) { return m.dirichlet(x); };
    const double alpha = periodic ? 0.0 : 1.0, beta = 0.5;
    // The one-level solve is CellPoisson's (level_pfmg), or the assembled matrix with BoomerAMG.
    CompositePoissonOptions matrix;
    matrix.level_pfmg = false;
    CompositePoisson<2> comp(*h, alpha, beta, bc), assembled(*h, alpha, beta, bc, matrix);
    EXPECT_TRUE(comp.uses_level_solver());
    EXPECT_FALSE(assembled.uses_level_solver());
    CellPoisson<2> cell(h->level(0), alpha, beta, bc);
    Field<2> a(*h, 1, 1), b(*h, 1, 1), d(*h, 1, 1), f(*h, 1, 0);
    f.set(*h, [&](const auto& x, int) { return m.rhs(x, alpha, beta); });
    comp.solve(a.ptrs(), f.ptrs(), 0.0);
    assembled.solve(d.ptrs(), f.ptrs(), 0.0);
    cell.solve(b.data[0], f.data[0], 0.0);
    EXPECT_LT(max_diff(a.data[0], b.data[0]), 1e-8) << (periodic ? "periodic" : "Dirichlet");
    EXPECT_LT(max_diff(d.data[0], b.data[0]), 1e-8) << (periodic ? "periodic" : "Dirichlet");
  }
}

TEST(CompositePoisson, AbsoluteToleranceIsAResidualPerCellOnOneLevelAndOnTheAssembledMatrix) {
  // rel_tol out of reach, so abs_tol alone stops the solve: the root-mean-square residual of the
  // unscaled equation (α − βL)φ = f over the cells must be at most abs_tol on both paths, and not far
  // below it (each stops within a few iterations of the bound).
  for (bool level_pfmg : {true, false}) {
    Config<2> c;
    c.n0 = 64;
    auto h = make_hierarchy(c, 1);
    const Manufactured<2> m(c.periodic);
    const ScalarBc<2> bc = [&m](int, int, const std::array<double, 2>& x, double) { return m.dirichlet(x); };
    CompositePoissonOptions o;
    o.level_pfmg = level_pfmg;
    o.rel_tol = 1e-15;
    o.abs_tol = 1e-6;
    CompositePoisson<2> solver(*h, 0.0, 1.0, bc, o);
    EXPECT_EQ(solver.uses_level_solver(), level_pfmg);
    Field<2> phi(*h, 1, 1), f(*h, 1, 0), r(*h, 1, 0);
    f.set(*h, [&](const auto& x, int) { return m.rhs(x, 0.0, 1.0); });
    const SolveInfo info = solver.solve(phi.ptrs(), f.ptrs(), 0.0);
    solver.apply(phi.ptrs(), r.ptrs(), 0.0);
    double ss = 0;
    const auto& L = r.data[0];
    for (int li = 0; li < L.num_local(); ++li)
      amr::for_each_cell(L.patch(li).box(), [&](const IntVect<2>& i) {
        ss += std::pow(L.patch(li)(i) - f.data[0].patch(li)(i), 2);
      });
    const double rms = std::sqrt(ss / static_cast<double>(h->level(0).num_cells()));
    std::printf("%s: %d iterations, rms residual %.2e (abs_tol 1e-6)\n", level_pfmg ? "PFMG" : "BoomerAMG",
                info.iterations, rms);
    EXPECT_LE(rms, 1e-6);
    EXPECT_GE(rms, 1e-9);
  }
}

TEST(CompositePoisson, GmresFlexGmresAndBicgstabReachTheToleranceAndAgree) {
  const Config<2> c = hierarchy_config<2>(3, {2, 4}, false);
  CompositePoissonOptions g, f, b;
  f.krylov = CompositePoissonOptions::Krylov::flexgmres;
  b.krylov = CompositePoissonOptions::Krylov::bicgstab;
  const Result rg = solve_manufactured(c, 2, g), rf = solve_manufactured(c, 2, f),
               rb = solve_manufactured(c, 2, b);
  std::printf("GMRES %d iterations, FlexGMRES %d, BiCGSTAB %d\n", rg.iterations, rf.iterations,
              rb.iterations);
  EXPECT_NEAR(rg.err, rb.err, 1e-8);
  EXPECT_NEAR(rg.err, rf.err, 1e-8);
  // Measured 7, 7 and 4 (two V-cycles per BiCGSTAB iteration).
  EXPECT_LE(rg.iterations, 8);
  EXPECT_LE(rf.iterations, 8);
  EXPECT_LE(rb.iterations, 5);
}

TEST(CompositePoisson, DiagonalScalingForANearlyDiagonalHelmholtzOperatorAgreesWithBoomerAMG) {
  // Three levels, finest h = 1/256: κ ≤ 1 + 4β·2/h²/α = 6.2 at β/α = 1e-5 (the Crank–Nicolson operator
  // at an advective Δt), where `automatic` takes Jacobi + BiCGSTAB; at β/α = 1e-3 (κ ≈ 525) BoomerAMG.
  const Config<2> c = hierarchy_config<2>(3, {2, 4}, false);
  CompositePoissonOptions amg, automatic;
  automatic.preconditioner = CompositePoissonOptions::Preconditioner::automatic;
  const Result a = solve_manufactured(c, 2, amg, 1.0, 1e-5),
               j = solve_manufactured(c, 2, automatic, 1.0, 1e-5);
  std::printf("beta/alpha 1e-5: BoomerAMG %d iterations, Jacobi %d; errors %.3e %.3e, residual %.1e\n",
              a.iterations, j.iterations, a.err, j.err, j.residual);
  EXPECT_FALSE(a.jacobi);
  EXPECT_TRUE(j.jacobi);
  EXPECT_NEAR(a.err, j.err, 1e-9);
  // The bound of `converges`: tol · sqrt(N) · V_max / V_min relative to max |f| (volume ratio 64).
  const auto bound = [](const Result& r) { return 1e-10 * std::sqrt(static_cast<double>(r.unknowns)) * 64; };
  EXPECT_LT(j.residual, bound(j));
  EXPECT_LE(j.iterations, 15);  // measured 12 (two matrix–vector products each)
  const Result stiff = solve_manufactured(c, 2, automatic, 1.0, 1e-3);
  EXPECT_FALSE(stiff.jacobi);
  // Asked for, Jacobi is taken past the bound too (κ ≈ 132 at scale 1), and still converges.
  CompositePoissonOptions jac;
  jac.preconditioner = CompositePoissonOptions::Preconditioner::jacobi;
  const Result forced = solve_manufactured(c, 1, jac, 1.0, 1e-3);
  std::printf("beta/alpha 1e-3, Jacobi asked for: %d iterations\n", forced.iterations);
  EXPECT_TRUE(forced.jacobi);
  EXPECT_LT(forced.residual, bound(forced));
}

TEST(CompositePoisson, TheJacobiIterationOfANearlyDiagonalOperatorMeetsTheKrylovSolversCriterion) {
  // β/α = 1e-6 on three levels (finest h = 1/256): every row's off-diagonal sum is ≤ 0.5 of its
  // diagonal, so the solve is the Jacobi iteration; it stops where BiCGSTAB would (||b − Aφ|| ≤ 1e-10
  // ||b||) with the same solution, and the matrix-free operator agrees with its residual.
  const Config<2> c = hierarchy_config<2>(3, {2, 4}, false);
  CompositePoissonOptions automatic, krylov;
  automatic.preconditioner = krylov.preconditioner = CompositePoissonOptions::Preconditioner::automatic;
  krylov.jacobi_iteration_max_ratio = 0;
  const Result j = solve_manufactured(c, 2, automatic, 1.0, 1e-6),
               k = solve_manufactured(c, 2, krylov, 1.0, 1e-6);
  std::printf(
      "beta/alpha 1e-6: Jacobi iteration %d iterations (relative residual %.2e), BiCGSTAB %d (%.2e)\n",
      j.iterations, j.rel_residual, k.iterations, k.rel_residual);
  EXPECT_TRUE(j.jacobi && j.jacobi_iteration);
  EXPECT_TRUE(k.jacobi);
  EXPECT_FALSE(k.jacobi_iteration);
  EXPECT_LE(j.rel_residual, 1e-10);
  EXPECT_GT(j.rel_residual, 1e-13);  // it stops at the tolerance, not far past it
  EXPECT_NEAR(j.err, k.err, 1e-9);
  const auto bound = [](const Result& r) { return 1e-10 * std::sqrt(static_cast<double>(r.unknowns)) * 64; };
  EXPECT_LT(j.residual, bound(j));
  EXPECT_GT(j.iterations, 5);
  EXPECT_LE(j.iterations, 30);
  // On one level of 64² (β/α = 2e-5, the rows' ratio 0.25) the operator takes the assembled matrix and
  // the Jacobi iteration, not CellPoisson, and agrees with CellPoisson's solve.
  {
    Config<2> one;
    one.n0 = 64;
    auto h = make_hierarchy(one, 1);
    const Manufactured<2> m(one.periodic);
    const ScalarBc<2> bc = [&m](int, int, const std::array<double, 2>& x, double) { return m.dirichlet(x); };
    CompositePoisson<2> comp(*h, 1.0, 2e-5, bc, automatic);
    EXPECT_FALSE(comp.uses_level_solver());
    EXPECT_TRUE(comp.uses_jacobi_iteration());
    CellPoisson<2> cell(h->level(0), 1.0, 2e-5, bc);
    Field<2> a(*h, 1, 1), b(*h, 1, 1), f(*h, 1, 0);
    f.set(*h, [&](const auto& x, int) { return m.rhs(x, 1.0, 2e-5); });
    const SolveInfo info = comp.solve(a.ptrs(), f.ptrs(), 0.0);
    cell.solve(b.data[0], f.data[0], 0.0);
    EXPECT_LE(info.rel_residual, 1e-10);
    EXPECT_LT(max_diff(a.data[0], b.data[0]), 1e-9);
    // A stiffer one (β/α = 1e-4, ratio 0.62) keeps CellPoisson.
    EXPECT_TRUE(CompositePoisson<2>(*h, 1.0, 1e-4, bc, automatic).uses_level_solver());
  }
  // At β/α = 1e-5 the rows' ratio is above 0.5: BiCGSTAB, as before.
  EXPECT_FALSE(solve_manufactured(c, 2, automatic, 1.0, 1e-5).jacobi_iteration);
  // Allowed on a stiff operator (β/α = 1e-3, ratios near 1), the iteration stalls and hands over to
  // BiCGSTAB from its iterate, which converges.
  CompositePoissonOptions forced;
  forced.preconditioner = CompositePoissonOptions::Preconditioner::jacobi;
  forced.jacobi_iteration_max_ratio = 10;
  const Result s = solve_manufactured(c, 1, forced, 1.0, 1e-3);
  std::printf("beta/alpha 1e-3, the Jacobi iteration forced: %d iterations\n", s.iterations);
  EXPECT_TRUE(s.jacobi_iteration);
  EXPECT_LE(s.rel_residual, 1e-10);
  EXPECT_LT(s.residual, bound(s));
}

TEST(CompositePoisson, AbsoluteToleranceStopsARightHandSideAtRoundOff) {
  // The singular periodic problem with f = 1 + 1e-12 g: removing the mean leaves 1e-12 g plus
  // round-off of the constant that is not in the range, so rel_tol = 1e-10 of the remainder cannot be
  // met; abs_tol = 1e-14 per cell (100 ulp of the constant) can.
  const Config<2> c = hierarchy_config<2>(2, {2}, true);
  auto h = make_hierarchy(c, 2);
  const ScalarBc<2> bc = [](int, int, const std::array<double, 2>&, double) {
    return FaceBc{BcType::dirichlet, 0.0};
  };
  CompositePoissonOptions o;
  o.abs_tol = 1e-14;
  CompositePoisson<2> solver(*h, 0.0, 1.0, bc, o);
  ASSERT_TRUE(solver.singular());
  Field<2> phi(*h, 1, 1), f(*h, 1, 0);
  f.set(*h, [](const auto& x, int) {
    return 1.0 + 1e-12 * std::sin(2 * M_PI * x[0]) * std::sin(2 * M_PI * x[1]);
  });
  const SolveInfo info = solver.solve(phi.ptrs(), f.ptrs(), 0.0);
  std::printf("abs_tol 1e-14: %d iterations, relative residual %.2e\n", info.iterations, info.rel_residual);
  EXPECT_LE(info.iterations, 10);
  EXPECT_GT(info.rel_residual, 1e-10);  // stopped by abs_tol, not by rel_tol
  solver.set_abs_tol(0.0);
  for (auto& p : phi.data) p.fill(0.0);
  EXPECT_THROW(solver.solve(phi.ptrs(), f.ptrs(), 0.0), Error);
}

namespace {
// The relative residuals "k:r" after "history:" in a non-convergence message.
std::vector<double> history_of(const std::string& what) {
  std::vector<double> h;
  const std::size_t at = what.find("history:");
  if (at == std::string::npos) return h;
  const std::size_t end = what.find(". ", at);
  std::istringstream in(what.substr(at + 8, end == std::string::npos ? std::string::npos : end - at - 8));
  std::string item;
  while (in >> item) {
    const std::size_t colon = item.find(':');
    if (colon == std::string::npos) break;
    h.push_back(std::stod(item.substr(colon + 1)));
  }
  return h;
}
}  // namespace

TEST(CompositePoisson, NonConvergenceThrowsWithResidualHistory) {
  // hypre's GMRES keeps per-iteration norms only at a positive print level (logging alone leaves
  // them zero): the message must carry the real, decreasing residuals of both Krylov methods.
  const Config<2> c = hierarchy_config<2>(2, {2}, false);
  for (auto krylov : {CompositePoissonOptions::Krylov::gmres, CompositePoissonOptions::Krylov::bicgstab}) {
    CompositePoissonOptions o;
    o.max_iter = 2;
    o.krylov = krylov;
    try {
      solve_manufactured(c, 1, o);
      FAIL() << "expected an Error";
    } catch (const Error& e) {
      const std::string what = e.what();
      const std::vector<double> h = history_of(what);
      ASSERT_EQ(h.size(), 2u) << what;
      EXPECT_GT(h[0], 1e-8) << what;
      EXPECT_LT(h[0], 1.0) << what;
      EXPECT_GT(h[1], 1e-10) << what;  // not converged: above rel_tol
      EXPECT_LT(h[1], h[0]) << what;
      EXPECT_NE(what.find("+BoomerAMG did not reach"), std::string::npos) << what;
    }
  }
  // The message names the preconditioner that ran.
  CompositePoissonOptions o;
  o.max_iter = 1;
  o.preconditioner = CompositePoissonOptions::Preconditioner::fac;
  try {
    solve_manufactured(c, 1, o);
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("GMRES+FAC did not reach"), std::string::npos) << e.what();
  }
}

namespace {
CompositePoissonOptions fac_options(int ratio4_passes = 2, int ratio2_pfmg_levels = 1) {
  CompositePoissonOptions o;
  o.preconditioner = CompositePoissonOptions::Preconditioner::fac;
  o.fac_ratio4_passes = ratio4_passes;
  o.fac_ratio2_pfmg_levels = ratio2_pfmg_levels;
  return o;
}

// The other FAC settings on the hierarchy of c give a's (BoomerAMG's) solution: one pass over a level
// of ratio 4 (the time step's setting) within 10 iterations (measured 8–10); a whole PFMG V-cycle on
// the levels refined by 2 within 12, two PFMG levels on them within 10 (measured 7–8). With zero ghosts
// instead of the composite rows beside the interface in the level solves (fac_coarse_fine_rows off) a level
// of ratio 4 takes 5–7 iterations more (measured 14–17 against 9–10), a level of ratio 2 alone 1 more.
template <int D>
void expect_other_fac_settings(const Config<D>& c, const Result& a, bool ratio2_only) {
  const Result g = solve_manufactured(c, 2, fac_options(1));
  CompositePoissonOptions z = fac_options(1);
  z.fac_coarse_fine_rows = false;
  const Result gz = solve_manufactured(c, 2, z);
  std::printf("  one pass: %d iterations; with zero ghosts in the level solves %d\n", g.iterations,
              gz.iterations);
  EXPECT_NEAR(g.err, a.err, 1e-8 * a.err + 1e-12);
  EXPECT_NEAR(gz.err, a.err, 1e-8 * a.err + 1e-12);
  EXPECT_LE(g.iterations, 10);
  if (!ratio2_only) {
    EXPECT_GE(gz.iterations, g.iterations + 4);
  }
  const Result v = solve_manufactured(c, 2, fac_options(2, 0));
  EXPECT_NEAR(v.err, a.err, 1e-8 * a.err + 1e-12);
  EXPECT_LE(v.iterations, 12);
  CompositePoissonOptions sym = fac_options(1);
  sym.fac_symmetric = true;
  const Result y = solve_manufactured(c, 2, sym);
  std::printf("  one pass and the sweep back down: %d iterations\n", y.iterations);
  EXPECT_NEAR(y.err, a.err, 1e-7 * a.err);
  EXPECT_LE(y.iterations, g.iterations);
  const Result s = solve_manufactured(c, 2, fac_options(2, 2));
  std::printf("  two PFMG levels on the levels refined by 2: %d iterations\n", s.iterations);
  EXPECT_NEAR(s.err, a.err, 1e-7 * a.err);  // the same solution to the solve's 1e-10 (differences 8e-11)
  EXPECT_LE(s.iterations, 10);
}
}  // namespace

TEST(CompositeFAC, SameSolutionAsBoomerAMGOnEveryHierarchyOfTheConvergenceTests) {
  // 2 and 3 levels, ratios 2 and 4, Dirichlet and periodic (singular), 2D and 3D: the solution of the
  // FAC-preconditioned solve is the BoomerAMG one to the tolerance, satisfies the matrix-free operator,
  // and takes at most 12 iterations with two passes over a level of ratio 4 (measured 8–9; BoomerAMG
  // 7–8), at most 10 with one (the time step's setting, measured 8–10); the same with a whole PFMG
  // V-cycle on the levels refined by 2 instead of their relaxation alone.
  struct Case {
    int levels;
    std::vector<int> ratios;
    bool periodic;
  };
  for (const Case& k :
       {Case{2, {2}, false}, Case{2, {4}, true}, Case{3, {2, 4}, false}, Case{3, {4, 2}, true}}) {
    const Config<2> c = hierarchy_config<2>(k.levels, k.ratios, k.periodic);
    const Result a = solve_manufactured(c, 2), f = solve_manufactured(c, 2, fac_options());
    std::printf(
        "2D %d levels ratios %d,%d %s: BoomerAMG %d iterations, FAC %d; errors %.6e %.6e, residual %.1e\n",
        k.levels, k.ratios[0], k.ratios.size() > 1 ? k.ratios[1] : 0, k.periodic ? "periodic" : "Dirichlet",
        a.iterations, f.iterations, a.err, f.err, f.residual);
    EXPECT_NEAR(f.err, a.err, 1e-8 * a.err + 1e-12);
    EXPECT_LT(f.residual, 1e-10 * std::sqrt(static_cast<double>(f.unknowns)) * std::pow(16.0, 2));
    EXPECT_LE(f.iterations, 12);
    expect_other_fac_settings(c, a, k.ratios == std::vector<int>{2});
  }
  for (const Case& k : {Case{2, {2}, false}, Case{2, {4}, true}}) {
    const Config<3> c = hierarchy_config<3>(k.levels, k.ratios, k.periodic);
    const Result a = solve_manufactured(c, 2), f = solve_manufactured(c, 2, fac_options());
    std::printf("3D %d levels ratio %d %s: BoomerAMG %d iterations, FAC %d; errors %.6e %.6e\n", k.levels,
                k.ratios[0], k.periodic ? "periodic" : "Dirichlet", a.iterations, f.iterations, a.err, f.err);
    EXPECT_NEAR(f.err, a.err, 1e-8 * a.err + 1e-12);
    EXPECT_LE(f.iterations, 12);
    expect_other_fac_settings(c, a, k.ratios == std::vector<int>{2});
  }
}

TEST(CompositeFAC, TheSweepBackDownTakesAtMostTenIterationsFromZeroOnThreeLevels) {
  // The benchmark's hierarchy (bench/nested_hierarchy.h: 128², two levels of ratio 2 each over the
  // middle half of the one below, Dirichlet): measured 11 GMRES iterations to 1e-10 from zero with the
  // sweep from coarse to fine alone, 9 with the sweep back down; the same solution.
  const Comm comm;
  const auto h = bench::nested<2>(128, 3, comm);
  const ScalarBc<2> bc = [](int, int, const std::array<double, 2>&, double) {
    return FaceBc{BcType::dirichlet, 0.0};
  };
  std::array<int, 2> its{};
  std::array<double, 2> centre{};
  for (int k = 0; k < 2; ++k) {
    CompositePoissonOptions o = fac_options(2);
    o.fac_symmetric = k == 1;
    CompositePoisson<2> solver(*h, 0.0, 1.0, bc, o);
    Field<2> phi(*h, 1, 1), f(*h, 1, 0);
    f.set(*h,
          [](const std::array<double, 2>& x, int) { return std::sin(M_PI * x[0]) * std::sin(M_PI * x[1]); });
    its[k] = solver.solve(phi.ptrs(), f.ptrs(), 0.0).iterations;
    centre[k] = phi.data[2].max_abs(0);
  }
  std::printf("one way %d iterations, with the sweep back down %d\n", its[0], its[1]);
  EXPECT_LE(its[1], 10);
  EXPECT_LT(its[1], its[0]);
  EXPECT_NEAR(centre[1], centre[0], 1e-9 * centre[0]);
}

TEST(CompositeFAC, IterationsDoNotGrowWithTheGridOrTheNumberOfLevels) {
  // The convergence factor of a multigrid does not depend on h: the same iterations to 1e-10 at
  // scales 1, 2, 4 (measured 9, 8, 8 on 2 levels and on 3).
  for (int levels : {2, 3}) {
    const Config<2> c =
        hierarchy_config<2>(levels, levels == 2 ? std::vector<int>{2} : std::vector<int>{2, 2}, false);
    std::vector<int> its;
    for (int s : {1, 2, 4}) its.push_back(solve_manufactured(c, s, fac_options()).iterations);
    std::printf("%d levels: FAC iterations %d %d %d at scales 1, 2, 4\n", levels, its[0], its[1], its[2]);
    EXPECT_LE(its[2], its[0] + 1);
    EXPECT_LE(its[2], 12);
  }
}

namespace {
// max |A_1 φ − (α − βL^comp) φ| over level 1 of a 2-level hierarchy of ratio R, relative to
// max |(α − βL^comp) φ|, with φ zero on level 0 and smooth on level 1: A_1 the matrix of level 1's
// own solve in CompositeFAC, with the composite fine rows beside the interface or a zero ghost.
template <int D>
double level_matrix_against_composite_rows(int R, bool coarse_fine_rows) {
  auto h = make_hierarchy(hierarchy_config<D>(2, {R}, true), 1);
  const ScalarBc<D> bc = [](int, int, const std::array<double, D>&, double) {
    return FaceBc{BcType::dirichlet, 0.0};
  };
  const double alpha = 3.0, beta = 0.7;
  CompositePoisson<D> composite(*h, alpha, beta, bc, fac_options());
  Field<D> phi(*h, 1, 1), r(*h, 1, 0);
  phi.set(*h, [](const std::array<double, D>& x, int) {
    double v = 1;
    for (int d = 0; d < D; ++d) v *= std::sin(2 * M_PI * x[d] + 0.3 * (d + 1)) + 0.5 * x[d];
    return v;
  });
  phi.data[0].fill(0.0);
  composite.apply(phi.ptrs(), r.ptrs(), 0.0);
  PoissonOptions o;
  o.preconditioner = PoissonOptions::Preconditioner::pfmg;
  o.coarse_fine_ratio = coarse_fine_rows ? R : 0;
  const CellPoisson<D> level(h->level(1), alpha, beta, bc, o);
  amr::LevelData<D> m(h->level(1).layout, h->level(1).owners, 1, 0, h->comm());
  level.apply_matrix(phi.data[1], m);
  double diff = 0, size = 0;
  for (int li = 0; li < m.num_local(); ++li)
    amr::for_each_cell(m.patch(li).box(), [&](const IntVect<D>& i) {
      diff = std::max(diff, std::abs(m.patch(li)(i) - r.data[1].patch(li)(i)));
      size = std::max(size, std::abs(r.data[1].patch(li)(i)));
    });
  return h->comm().max(diff) / h->comm().max(size);
}
}  // namespace

TEST(CompositeFAC, TheLevelSolvesHaveTheCompositeFineRowsBesideTheInterface) {
  // With the coarse correction at zero, the rows of a level's own matrix are the composite operator's
  // rows of that level to round-off (ratios 2 and 4, 2D and 3D); with zero ghosts they are not.
  for (int R : {2, 4}) {
    const double d2 = level_matrix_against_composite_rows<2>(R, true);
    const double d3 = level_matrix_against_composite_rows<3>(R, true);
    const double z2 = level_matrix_against_composite_rows<2>(R, false);
    std::printf("ratio %d: relative difference 2D %.1e, 3D %.1e; with zero ghosts 2D %.1e\n", R, d2, d3, z2);
    EXPECT_LT(d2, 1e-13);
    EXPECT_LT(d3, 1e-13);
    EXPECT_GT(z2, 1e-2);
  }
}

TEST(CompositeFAC, TheExactDiscreteSolutionIsAFixedPoint) {
  // Started from the solution of a first solve, a second solve has nothing to do: zero iterations
  // or one, and the same solution.
  const Config<2> c = hierarchy_config<2>(3, {2, 4}, false);
  auto h = make_hierarchy(c, 1);
  const Manufactured<2> m(c.periodic);
  const ScalarBc<2> bc = [&m](int, int, const std::array<double, 2>& x, double) { return m.dirichlet(x); };
  CompositePoisson<2> solver(*h, 0.0, 1.0, bc, fac_options());
  Field<2> phi(*h, 1, 1), f(*h, 1, 0);
  f.set(*h, [&](const auto& x, int) { return m.rhs(x, 0.0, 1.0); });
  solver.solve(phi.ptrs(), f.ptrs(), 0.0);
  std::vector<amr::LevelData<2>> first;
  for (auto& d : phi.data) {
    first.emplace_back(d.layout(), d.owners(), 1, 0, d.comm());
    first.back().copy_from(d, 0, 0, 1);
  }
  const SolveInfo again = solver.solve(phi.ptrs(), f.ptrs(), 0.0);
  EXPECT_LE(again.iterations, 1);
  for (int l = 0; l < h->num_levels(); ++l) EXPECT_LT(max_diff(phi.data[l], first[l]), 1e-9);
}
