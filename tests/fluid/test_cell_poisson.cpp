// The cell-centred Helmholtz/Poisson solver (α I − β L) φ = f on one level, on 1 rank: second-order
// convergence to manufactured solutions for every kind of boundary condition, the residual of what
// it returns, PCG+PFMG iteration counts, reuse of one set-up for new boundary values, and errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "fluid/CellPoisson.h"
#include "fluid/Operators.h"
#include "hypre_env.h"
#include "manufactured.h"

using namespace valveflow;
using namespace valveflow::amr;
using namespace valveflow::fluid;
using namespace valveflow::fluid::testing;

namespace {

enum class Sides {
  periodic,   // every axis periodic (singular for α = 0)
  dirichlet,  // Dirichlet on every side
  neumann,    // Neumann on every side (singular for α = 0)
  mixed,      // Dirichlet on x low and on a disc of the y-high side, Neumann elsewhere
  channel,    // periodic in x, Neumann on the other sides (singular for α = 0)
};

const char* name(Sides s) {
  static const char* names[] = {"periodic", "dirichlet", "neumann", "mixed", "channel"};
  return names[static_cast<int>(s)];
}

template <int D>
std::array<bool, D> periodicity(Sides s) {
  std::array<bool, D> p{};
  if (s == Sides::periodic) p.fill(true);
  if (s == Sides::channel) p[0] = true;
  return p;
}

template <int D>
ScalarBc<D> sides_bc(Sides s, const Manufactured<D>& m) {
  return [s, m](int a, int side, const std::array<double, D>& x, double) {
    if (s == Sides::dirichlet) return m.dirichlet(x);
    if (s == Sides::mixed) {
      if (a == 0 && side == 0) return m.dirichlet(x);
      if (a == 1 && side == 1) {
        double r2 = 0;
        for (int d = 0; d < D; ++d)
          if (d != 1) r2 += (x[d] - 0.5) * (x[d] - 0.5);
        if (r2 < 0.3 * 0.3) return m.dirichlet(x);
      }
    }
    return m.neumann(a, side, x);
  };
}

struct Outcome {
  double err;       // max-norm error against the exact solution (mean-free in the singular case)
  double residual;  // ||b − Aφ|| / ||b|| of the returned φ
  SolveInfo info;
  bool singular;
};

template <int D>
Outcome solve_case(Sides s, int n, double alpha, double beta, const PoissonOptions& opt = {}) {
  const auto per = periodicity<D>(s);
  const auto lev = unit_level<D>(n, per, std::max(4, 3 * n / 8));
  const Manufactured<D> m(per);
  CellPoisson<D> solver(lev, alpha, beta, sides_bc<D>(s, m), opt);
  LevelData<D> phi(lev.layout, lev.owners, 1, 0), f(lev.layout, lev.owners, 1, 0),
      exact(lev.layout, lev.owners, 1, 0);
  f.set(lev.geom, [&](const std::array<double, D>& x, int) { return m.rhs(x, alpha, beta); });
  exact.set(lev.geom, [&](const std::array<double, D>& x, int) { return m.phi(x); });
  Outcome o;
  o.info = solver.solve(phi, f, 0.0);
  o.singular = solver.singular();
  const double shift = o.singular ? exact.sum(0) / static_cast<double>(lev.num_cells()) : 0.0;
  o.err = max_diff(phi, exact, shift);
  o.residual = solver.relative_residual(phi, f, 0.0);
  return o;
}

template <int D>
void expect_second_order(Sides s, const std::vector<int>& ns, double alpha, double beta, bool singular,
                         const char* name) {
  std::vector<double> h, err;
  std::printf("%s (D = %d, alpha = %g, beta = %g)\n", name, D, alpha, beta);
  for (int n : ns) {
    const Outcome o = solve_case<D>(s, n, alpha, beta);
    std::printf("  n = %4d  max error %.3e  iterations %2d  relative residual %.2e\n", n, o.err,
                o.info.iterations, o.residual);
    EXPECT_EQ(o.singular, singular) << name << " n = " << n;
    EXPECT_LT(o.residual, 1e-10) << name << " n = " << n;
    EXPECT_LE(o.info.rel_residual, 1e-10) << name << " n = " << n;
    h.push_back(1.0 / n);
    err.push_back(o.err);
  }
  const double p = fitted_order(h, err);
  std::printf("  fitted order %.3f\n", p);
  EXPECT_GE(p, 1.9) << name;
  EXPECT_LE(p, 2.3) << name;
}

const std::vector<int> grids2 = {16, 32, 64, 128};
const std::vector<int> grids3 = {12, 24, 48};

}  // namespace

TEST(CellPoisson, SecondOrderPeriodicIn2D) {
  expect_second_order<2>(Sides::periodic, grids2, 0, 1, true, "periodic");
}
TEST(CellPoisson, SecondOrderPeriodicIn3D) {
  expect_second_order<3>(Sides::periodic, grids3, 0, 1, true, "periodic");
}
TEST(CellPoisson, SecondOrderDirichletIn2D) {
  expect_second_order<2>(Sides::dirichlet, grids2, 0, 1, false, "dirichlet");
}
TEST(CellPoisson, SecondOrderDirichletIn3D) {
  expect_second_order<3>(Sides::dirichlet, grids3, 0, 1, false, "dirichlet");
}
TEST(CellPoisson, SecondOrderSingularNeumannIn2D) {
  expect_second_order<2>(Sides::neumann, grids2, 0, 1, true, "neumann");
}
TEST(CellPoisson, SecondOrderSingularNeumannIn3D) {
  expect_second_order<3>(Sides::neumann, grids3, 0, 1, true, "neumann");
}
TEST(CellPoisson, SecondOrderMixedWithDirichletDiscIn2D) {
  expect_second_order<2>(Sides::mixed, grids2, 0, 1, false, "mixed");
}
TEST(CellPoisson, SecondOrderMixedWithDirichletDiscIn3D) {
  expect_second_order<3>(Sides::mixed, grids3, 0, 1, false, "mixed");
}
TEST(CellPoisson, SecondOrderPeriodicChannelNeumannWallsIn2D) {
  expect_second_order<2>(Sides::channel, grids2, 0, 1, true, "channel");
}
TEST(CellPoisson, SecondOrderPeriodicChannelNeumannWallsIn3D) {
  expect_second_order<3>(Sides::channel, grids3, 0, 1, true, "channel");
}
// α = 1, β = ν Δt / 2 (ν = 0.01, Δt = 0.5 and 5): the Crank–Nicolson momentum solve.
TEST(CellHelmholtz, SecondOrderMixedWithDirichletDiscIn2D) {
  expect_second_order<2>(Sides::mixed, grids2, 1, 0.025, false, "helmholtz mixed");
}
TEST(CellHelmholtz, SecondOrderMixedWithDirichletDiscIn3D) {
  expect_second_order<3>(Sides::mixed, grids3, 1, 0.025, false, "helmholtz mixed");
}
TEST(CellHelmholtz, SecondOrderPeriodicIn2D) {
  expect_second_order<2>(Sides::periodic, grids2, 1, 0.0025, false, "helmholtz periodic");
}
TEST(CellHelmholtz, SecondOrderNeumannIn3D) {
  expect_second_order<3>(Sides::neumann, grids3, 1, 0.025, false, "helmholtz neumann");
}

namespace {
template <int D>
int iterations_to(Sides s, int n, int relax_type) {
  PoissonOptions opt;
  opt.rel_tol = 1e-10;
  opt.relax_type = relax_type;
  return solve_case<D>(s, n, 0, 1, opt).info.iterations;
}
}  // namespace

// PCG + one symmetric PFMG V-cycle per iteration converges in a number of iterations that hardly grows
// with the grid; a count far above ~20 means an unsymmetric preconditioner or BC folding.
TEST(CellPoisson, PcgPfmgIterationsToTenDigitsStayFlat) {
  struct Case {
    int dim, n;
  };
  for (Sides s : {Sides::dirichlet, Sides::mixed, Sides::neumann}) {
    for (Case c : {Case{2, 64}, Case{2, 128}, Case{3, 32}, Case{3, 64}}) {
      const int rb = c.dim == 2 ? iterations_to<2>(s, c.n, 2) : iterations_to<3>(s, c.n, 2);
      const int jac = c.dim == 2 ? iterations_to<2>(s, c.n, 1) : iterations_to<3>(s, c.n, 1);
      std::printf("%-9s sides %4d^%d: %2d iterations (red/black GS), %2d (weighted Jacobi)\n", name(s), c.n,
                  c.dim, rb, jac);
      EXPECT_LE(rb, 22) << c.n << "^" << c.dim;
      EXPECT_LE(jac, 22) << c.n << "^" << c.dim;
    }
  }
}

// A well-conditioned Helmholtz operator (κ ≤ 1 + 4β Σ h⁻² / α = 2.2 here, a Crank–Nicolson solve at an
// advective time step) is preconditioned by diagonal scaling: the solution is the PFMG one to solver
// tolerance (relative residual 1e-10 and κ ≤ 2.2 bound the difference of the two solutions, which are
// O(1), well below 1e-9), in about ½ √κ ln(2/rel_tol) ≈ 9 iterations (12 measured). Poisson (α = 0) and a
// viscous Helmholtz operator keep PFMG.
TEST(CellHelmholtz, DiagonalScalingWhenWellConditionedMatchesPfmg) {
  constexpr int D = 3;
  const double alpha = 1, beta = 1e-4;
  PoissonOptions jac, pfmg;
  jac.preconditioner = PoissonOptions::Preconditioner::automatic;
  pfmg.preconditioner = PoissonOptions::Preconditioner::pfmg;
  const Outcome a = solve_case<D>(Sides::mixed, 32, alpha, beta, jac);
  const Outcome b = solve_case<D>(Sides::mixed, 32, alpha, beta, pfmg);
  std::printf("diagonal scaling: %d iterations, error %.3e; PFMG: %d iterations, error %.3e\n",
              a.info.iterations, a.err, b.info.iterations, b.err);
  EXPECT_LT(a.residual, 1e-10);
  EXPECT_LE(a.info.iterations, 14);
  EXPECT_NEAR(a.err, b.err, 1e-9);
  EXPECT_GT(a.err, 1e-5);  // the discretization error, which both share

  const auto lev = unit_level<D>(32, {}, 16);
  const Manufactured<D> m({});
  EXPECT_FALSE(CellPoisson<D>(lev, alpha, beta, sides_bc<D>(Sides::mixed, m), jac).uses_pfmg());
  EXPECT_TRUE(CellPoisson<D>(lev, alpha, 100 * beta, sides_bc<D>(Sides::mixed, m), jac).uses_pfmg());
  EXPECT_TRUE(CellPoisson<D>(lev, 0.0, beta, sides_bc<D>(Sides::mixed, m), jac).uses_pfmg());
  PoissonOptions forced;
  forced.preconditioner = PoissonOptions::Preconditioner::jacobi;
  EXPECT_FALSE(CellPoisson<D>(lev, alpha, 100 * beta, sides_bc<D>(Sides::mixed, m), forced).uses_pfmg());
}

// One set-up serves every solve while only boundary values change: a solve at t = 1 with the set-up
// of t = 0 gives exactly what a solver set up at t = 1 gives.
TEST(CellPoisson, ReusedSetupMatchesFreshSolverForNewBoundaryValues) {
  constexpr int D = 2;
  const auto per = periodicity<D>(Sides::mixed);
  const auto lev = unit_level<D>(48, per, 20);
  const Manufactured<D> m(per);
  const ScalarBc<D> base = sides_bc<D>(Sides::mixed, m);
  // Boundary data of (1 + t) φ.
  const ScalarBc<D> bc = [base](int a, int side, const std::array<double, D>& x, double t) {
    FaceBc b = base(a, side, x, t);
    b.value *= 1 + t;
    return b;
  };
  const double alpha = 1, beta = 0.05;
  LevelData<D> f(lev.layout, lev.owners, 1, 0), phi0(lev.layout, lev.owners, 1, 0),
      phi1(lev.layout, lev.owners, 1, 0), fresh(lev.layout, lev.owners, 1, 0);
  CellPoisson<D> reused(lev, alpha, beta, bc, {}, 0.0);
  f.set(lev.geom, [&](const std::array<double, D>& x, int) { return m.rhs(x, alpha, beta); });
  reused.solve(phi0, f, 0.0);
  f.set(lev.geom, [&](const std::array<double, D>& x, int) { return 2 * m.rhs(x, alpha, beta); });
  const SolveInfo a = reused.solve(phi1, f, 1.0);
  CellPoisson<D> other(lev, alpha, beta, bc, {}, 1.0);
  const SolveInfo b = other.solve(fresh, f, 1.0);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_LE(max_diff(phi1, fresh), 1e-14);
  // Linear in the data: the t = 1 solution is twice the t = 0 one, to solver tolerance.
  LevelData<D> twice(lev.layout, lev.owners, 1, 0);
  twice.copy_from(phi0, 0, 0, 1);
  for (int li = 0; li < twice.num_local(); ++li)
    for_each_cell(twice.patch(li).box(), [&](const IntVect<D>& i) { twice.patch(li)(i) *= 2; });
  EXPECT_LE(max_diff(phi1, twice), 1e-8);
  EXPECT_GT(max_diff(phi1, phi0), 0.1);
}

TEST(CellPoisson, BoundaryTypeChangedSinceSetupThrows) {
  constexpr int D = 3;
  const auto lev = unit_level<D>(8, {}, 4);
  const ScalarBc<D> bc = [](int a, int, const std::array<double, D>&, double t) {
    return FaceBc{a == 2 && t > 0.5 ? BcType::neumann : BcType::dirichlet, 0.0};
  };
  CellPoisson<D> solver(lev, 0, 1, bc);
  LevelData<D> phi(lev.layout, lev.owners, 1, 0), f(lev.layout, lev.owners, 1, 0);
  f.fill(1.0);
  EXPECT_NO_THROW(solver.solve(phi, f, 0.25));
  try {
    solver.solve(phi, f, 1.0);
    ADD_FAILURE() << "a changed boundary type was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("changed type"), std::string::npos) << e.what();
  }
}

// A solve that cannot reach the tolerance throws, and says how far it got.
TEST(CellPoisson, UnconvergedSolveThrowsWithResidualAndHistory) {
  constexpr int D = 2;
  PoissonOptions opt;
  opt.rel_tol = 1e-14;
  opt.max_iter = 1;
  try {
    solve_case<D>(Sides::mixed, 32, 0, 1, opt);
    ADD_FAILURE() << "an unconverged solve returned";
  } catch (const Error& e) {
    const std::string msg = e.what();
    const std::string key = "final relative residual ||b - A phi|| / ||b|| = ";
    const auto at = msg.find(key);
    ASSERT_NE(at, std::string::npos) << msg;
    const double r = std::stod(msg.substr(at + key.size()));
    EXPECT_GT(r, 1e-14) << msg;
    EXPECT_LT(r, 1.0) << msg;
    EXPECT_NE(msg.find("history: 1:"), std::string::npos) << msg;
  }
}

namespace {
// Applies the operator to q = Σ_d (a_d x_d² + b_d x_d) + c with exact boundary data, and returns the
// max deviation from α q − β Σ 2 a_d. Neumann ghosts φ + h ∂φ/∂n are exact for quadratics, Dirichlet
// ghosts 2g − φ for linear functions.
template <int D>
double apply_defect(BcType type, bool quadratic) {
  const auto lev = unit_level<D>(16, {}, 6);
  const double alpha = 2, beta = 0.5, c = 0.7;
  std::array<double, D> a, b;
  for (int d = 0; d < D; ++d) {
    a[d] = quadratic ? 0.3 + 0.2 * d : 0.0;
    b[d] = -0.4 + 0.5 * d;
  }
  auto q = [&](const std::array<double, D>& x) {
    double v = c;
    for (int d = 0; d < D; ++d) v += a[d] * x[d] * x[d] + b[d] * x[d];
    return v;
  };
  const ScalarBc<D> bc = [&](int ax, int side, const std::array<double, D>& x, double) {
    if (type == BcType::dirichlet) return FaceBc{type, q(x)};
    return FaceBc{type, (side == 0 ? -1.0 : 1.0) * (2 * a[ax] * x[ax] + b[ax])};
  };
  CellPoisson<D> op(lev, alpha, beta, bc);
  LevelData<D> u(lev.layout, lev.owners, 1, 0), r(lev.layout, lev.owners, 2, 0),
      expect(lev.layout, lev.owners, 1, 0);
  u.set(lev.geom, [&](const std::array<double, D>& x, int) { return q(x); });
  double lap = 0;
  for (int d = 0; d < D; ++d) lap += 2 * a[d];
  expect.set(lev.geom, [&](const std::array<double, D>& x, int) { return alpha * q(x) - beta * lap; });
  op.apply(u, r, 0.0, 0, 1);
  LevelData<D> r1(lev.layout, lev.owners, 1, 0);
  r1.copy_from(r, 1, 0, 1);
  return max_diff(r1, expect);
}
}  // namespace

TEST(CellPoisson, ApplyIsExactForQuadraticsOnNeumannSidesIn2D) {
  EXPECT_LE(apply_defect<2>(BcType::neumann, true), 1e-11);
}
TEST(CellPoisson, ApplyIsExactForQuadraticsOnNeumannSidesIn3D) {
  EXPECT_LE(apply_defect<3>(BcType::neumann, true), 1e-11);
}
TEST(CellPoisson, ApplyIsExactForLinearsOnDirichletSidesIn2D) {
  EXPECT_LE(apply_defect<2>(BcType::dirichlet, false), 1e-11);
}
TEST(CellPoisson, ApplyIsExactForLinearsOnDirichletSidesIn3D) {
  EXPECT_LE(apply_defect<3>(BcType::dirichlet, false), 1e-11);
}
// The Dirichlet ghost is only linear: it is not exact for a quadratic (the check can fail).
TEST(CellPoisson, ApplyDirichletGhostIsNotExactForQuadratics) {
  EXPECT_GT(apply_defect<2>(BcType::dirichlet, true), 1e-3);
}

TEST(CellPoisson, RejectsBadCoefficientsOptionsAndFields) {
  constexpr int D = 2;
  const auto lev = unit_level<D>(8, {}, 4);
  const ScalarBc<D> bc = [](int, int, const std::array<double, D>&, double) {
    return FaceBc{BcType::dirichlet, 0};
  };
  EXPECT_THROW(CellPoisson<D>(lev, -1, 1, bc), InputError);
  EXPECT_THROW(CellPoisson<D>(lev, 1, 0, bc), InputError);
  PoissonOptions opt;
  opt.relax_type = 3;  // unsymmetric red/black: wrong under CG
  EXPECT_THROW(CellPoisson<D>(lev, 0, 1, bc, opt), InputError);
  CellPoisson<D> solver(lev, 0, 1, bc);
  const auto other = unit_level<D>(8, {}, 8);
  LevelData<D> phi(other.layout, other.owners, 1, 0), f(lev.layout, lev.owners, 1, 0);
  EXPECT_THROW(solver.solve(phi, f, 0.0), Error);
}

TEST(CellPoisson, OneVcycleRemovesMostOfTheErrorOnAWholeAndOnAPartialLevel) {
  // r = A φ for a smooth φ that vanishes beyond the boxes; one V-cycle from zero must come close to φ.
  for (bool partial : {false, true}) {
    amr::Level<2> L;
    L.geom = amr::Geometry<2>(amr::Box<2>({0, 0}, {63, 63}), {0, 0}, {1, 1}, {false, false});
    const amr::Box<2> region = partial ? amr::Box<2>({16, 16}, {47, 47}) : L.geom.domain;
    L.layout = amr::Layout<2>(amr::tile(region, 16));
    L.owners.assign(L.layout.size(), 0);
    const ScalarBc<2> bc = [](int, int, const std::array<double, 2>&, double) {
      return FaceBc{BcType::dirichlet, 0.0};
    };
    PoissonOptions o;
    o.preconditioner = PoissonOptions::Preconditioner::pfmg;
    CellPoisson<2> solver(L, 0.0, 1.0, bc, o);
    amr::LevelData<2> phi(L.layout, L.owners, 1, 0, L.comm), r(L.layout, L.owners, 1, 0, L.comm),
        e(L.layout, L.owners, 1, 0, L.comm);
    const double lo = partial ? 0.25 : 0.0, w = partial ? 0.5 : 1.0;
    phi.set(L.geom, [&](const std::array<double, 2>& x, int) {
      return std::sin(M_PI * (x[0] - lo) / w) * std::sin(M_PI * (x[1] - lo) / w);
    });
    // The operator with a zero correction beyond the boxes: the partial level's own matrix.
    amr::LevelData<2> big(L.layout, L.owners, 1, 1, L.comm);
    big.copy_from(phi, 0, 0, 1);
    for (int li = 0; li < big.num_local(); ++li) {
      auto& p = big.patch(li);
      amr::for_each_cell(p.ghost_box(), [&](const amr::IntVect<2>& i) {
        if (!region.contains(i)) p(i) = 0.0;
      });
    }
    big.fill_boundary(L.geom);
    for (int li = 0; li < big.num_local(); ++li) {
      auto& p = big.patch(li);
      amr::for_each_cell(p.ghost_box(), [&](const amr::IntVect<2>& i) {
        if (!L.geom.domain.contains(i)) {
          // Dirichlet 0 at the side: ghost = −inside.
          amr::IntVect<2> in = i;
          for (int d = 0; d < 2; ++d) in[d] = std::clamp(in[d], L.geom.domain.lo[d], L.geom.domain.hi[d]);
          p(i) = -p(in);
        }
      });
    }
    laplacian(big, 0, r, 0, 1, L);
    axpby(-1.0, r, 0, 0.0, r, 0, r, 0, 1);
    solver.vcycle(r, e);
    double err = 0, size = 0;
    for (int li = 0; li < e.num_local(); ++li)
      amr::for_each_cell(e.patch(li).box(), [&](const amr::IntVect<2>& i) {
        err = std::max(err, std::abs(e.patch(li)(i) - phi.patch(li)(i)));
        size = std::max(size, std::abs(phi.patch(li)(i)));
      });
    std::printf("%s level: one V-cycle leaves %.3e of %.3e\n", partial ? "partial" : "whole", err, size);
    EXPECT_LT(err, 0.3 * size);  // measured 0.27 (whole), 0.24 (partial; 24 before the couplings were cut)
  }
}

TEST(CellPoisson, AnLShapedLevelInSmallBoxesSolvesAsInItsTwoLargeOnes) {
  // hypre's grid merges the boxes of a rank where they tile a larger box; the values are still set
  // box by box. The same L-shaped level (Dirichlet sides, no coupling beyond its boxes) in boxes of
  // 8² and in its two rectangles must give the same solution and the same iterations.
  const amr::Box<2> a({0, 0}, {47, 23}), b({0, 24}, {23, 47});
  const auto solve = [&](const amr::BoxList<2>& boxes, int& its) {
    amr::Level<2> L;
    L.geom = amr::Geometry<2>(amr::Box<2>({0, 0}, {63, 63}), {0, 0}, {1, 1}, {false, false});
    L.layout = amr::Layout<2>(boxes);
    L.owners.assign(L.layout.size(), 0);
    const ScalarBc<2> bc = [](int, int, const std::array<double, 2>& x, double) {
      return FaceBc{BcType::dirichlet, x[0] - x[1]};
    };
    PoissonOptions o;
    o.preconditioner = PoissonOptions::Preconditioner::pfmg;
    CellPoisson<2> solver(L, 0.0, 1.0, bc, o);
    amr::LevelData<2> phi(L.layout, L.owners, 1, 0, L.comm), f(L.layout, L.owners, 1, 0, L.comm);
    f.set(L.geom,
          [](const std::array<double, 2>& x, int) { return std::sin(7 * x[0]) * std::cos(5 * x[1]); });
    const SolveInfo info = solver.solve(phi, f, 0.0);
    its = info.iterations;
    EXPECT_LT(solver.relative_residual(phi, f, 0.0), 1e-10);
    std::map<std::pair<int, int>, double> out;
    for (int li = 0; li < phi.num_local(); ++li)
      amr::for_each_cell(phi.patch(li).box(), [&](const amr::IntVect<2>& i) {
        out[{i[0], i[1]}] = phi.patch(li)(i);
      });
    return out;
  };
  amr::BoxList<2> small = amr::tile(a, 8), two = {a, b};
  const amr::BoxList<2> more = amr::tile(b, 8);
  small.insert(small.end(), more.begin(), more.end());
  int its_small = 0, its_two = 0;
  const auto u = solve(small, its_small), v = solve(two, its_two);
  ASSERT_EQ(u.size(), v.size());
  double diff = 0, size = 0;
  for (const auto& [i, x] : u)
    diff = std::max(diff, std::abs(x - v.at(i))), size = std::max(size, std::abs(x));
  std::printf("L-shaped level: %zu boxes against 2, |difference| %.2e of %.2e, iterations %d and %d\n",
              small.size(), diff, size, its_small, its_two);
  EXPECT_LT(diff, 1e-12 * size);
  EXPECT_EQ(its_small, its_two);
}
