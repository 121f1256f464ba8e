// CellPoisson<D>: the cell-centred Helmholtz/Poisson solve (α I − β L) φ = f on one amr::Level, with
// L the standard 2D+1-point Laplacian and physical boundary conditions folded into the matrix and the
// right-hand side at second order (BoundaryConditions.h). α = 0 is Poisson, the projection's solve
// (paper 2.53, 2.55); α = 1, β = μΔt/(2ρ) is the Crank–Nicolson momentum solve (2.52) and the
// pressure update of docs/numerics.md §9.1.
//
// The solve runs in hypre's Struct interface: PCG preconditioned by one symmetric PFMG V-cycle. The
// grid, matrix and preconditioner are set up once, in the constructor, and reused by every solve while
// α, β, the boundary-condition types and the layout stay the same; the boundary values may change from
// one solve to the next. The singular problem (α = 0 with no Dirichlet face: all periodic and/or all
// Neumann) is solved after projecting the right-hand side onto the range (subtracting its mean) and
// returns the solution of zero mean.
#pragma once

#include <memory>
#include <vector>

#include "amr/Level.h"
#include "amr/LevelData.h"
#include "fluid/BoundaryConditions.h"

namespace valveflow::fluid {

struct PoissonOptions {
  double rel_tol = 1e-10;  // stop when ||b − Aφ||₂ ≤ rel_tol ||b||₂ (b: right-hand side with BC data)
  // ... or when ||b − Aφ||₂ ≤ abs_tol: for right-hand sides that are themselves tiny (the divergence
  // of a nearly divergence-free field), where a relative tolerance asks for less than round-off.
  double abs_tol = 0.0;
  int max_iter = 100;
  // PFMG smoother: 1 weighted Jacobi, 2 red/black Gauss–Seidel with black/red post-smoothing. Both
  // keep the preconditioner symmetric, which CG needs (hypre's type 3 does not). Jacobi needs one or
  // two more iterations in 2D but solves as fast or faster (bench/bench_cell_poisson,
  // docs/performance.md).
  int relax_type = 1;
  int num_pre_relax = 1;
  int num_post_relax = 1;
  int pfmg_max_levels = 0;  // PFMG's levels (0: as many as it coarsens to; 1: relaxation alone)
  int print_level = 0;      // hypre's PCG printing (2: one line per iteration, on rank 0)
  // A level that does not cover the domain (the level solves of CompositeFAC): what stands beyond a
  // face of its boxes that is neither a physical side nor another box's. 0: a ghost of zero. R ≥ 2: the
  // coarse–fine ghost of the composite operator on a level refined by R with a zero coarse value, the
  // normal quadratic of docs/numerics.md §8.1 through the cell and the next one inside,
  //   φ_g = w1 φ_i + w2 φ_{i−n},  w1 = 2(R−1)/(R+1),  w2 = −(R−1)/(R+3)
  // (6/5 and −3/7 at R = 4), so that the level's rows beside the interface are the composite matrix's
  // fine rows with the coarse correction held at zero (not symmetric: for PFMG V-cycles, not PCG).
  int coarse_fine_ratio = 0;
  // Preconditioner of PCG: one PFMG V-cycle, or diagonal scaling (Jacobi), which costs a fraction of a
  // V-cycle and is enough when the operator is well conditioned, as the Crank–Nicolson momentum solve
  // is at advective time steps (ρ/Δt ≫ μ/h²). `automatic` takes diagonal scaling when the bound
  // κ ≤ 1 + 4β Σ_d h_d⁻² / α on the condition number is at most jacobi_max_condition (CG then needs
  // about ½ √κ ln(2/rel_tol) iterations), and PFMG otherwise (always for α = 0).
  enum class Preconditioner { automatic, pfmg, jacobi };
  Preconditioner preconditioner = Preconditioner::automatic;
  double jacobi_max_condition = 4;
};

// What one solve did.
struct SolveInfo {
  int iterations = 0;
  double rel_residual = 0;      // hypre's final ||b − Aφ||₂ / ||b||₂
  std::vector<double> history;  // relative residual after each iteration
};

template <int D>
class CellPoisson {
 public:
  // Sets up grid, matrix and preconditioner for `level`; bc is asked for the types (and values) of
  // every boundary face at `time`. Throws InputError for α < 0, β ≤ 0 or options out of range.
  CellPoisson(const amr::Level<D>& level, double alpha, double beta, ScalarBc<D> bc,
              const PoissonOptions& options = {}, double time = 0.0);
  ~CellPoisson();
  CellPoisson(const CellPoisson&) = delete;
  CellPoisson& operator=(const CellPoisson&) = delete;

  // Solves for component phi_comp of phi (its valid cells on entry are the initial guess) with
  // right-hand side component f_comp of f and the boundary values of bc at `time`. Throws Error,
  // with the final relative residual and the residual history, when the tolerance is not reached
  // within max_iter iterations, and Error when a boundary face changed type since the set-up.
  SolveInfo solve(amr::LevelData<D>& phi, const amr::LevelData<D>& f, double time, int phi_comp = 0,
                  int f_comp = 0);

  // r = (α I − β L) φ with the boundary conditions of bc at `time` (inhomogeneous: with Dirichlet
  // data g the ghost is 2g − φ_inside), matrix-free. Ghosts of phi are not read or written.
  void apply(const amr::LevelData<D>& phi, amr::LevelData<D>& r, double time, int phi_comp = 0,
             int r_comp = 0) const;

  // r = A φ with the assembled matrix (homogeneous boundary conditions; on a level that does not
  // cover the domain, its rows beside the coarse–fine interface as PoissonOptions::coarse_fine_ratio
  // makes them): to check the matrix against the operators it stands for. Collective.
  void apply_matrix(const amr::LevelData<D>& phi, amr::LevelData<D>& r) const;

  // ||b − Aφ||₂ / ||b||₂ computed independently of hypre with apply(), for the same b a solve of f at
  // `time` uses (mean removed in the singular case).
  double relative_residual(const amr::LevelData<D>& phi, const amr::LevelData<D>& f, double time,
                           int phi_comp = 0, int f_comp = 0) const;

  // e = one PFMG V-cycle from a zero guess applied to r, with homogeneous boundary conditions: the
  // level solve of composite multigrid (CompositeFAC.h). On a level that does not cover the domain
  // the stencil reaches no cell beyond its boxes (a zero correction there). Needs the PFMG
  // preconditioner (PoissonOptions::Preconditioner::pfmg). Collective.
  void vcycle(const amr::LevelData<D>& r, amr::LevelData<D>& e) const;

  // Changes the absolute tolerance for the following solves (see PoissonOptions::abs_tol).
  void set_abs_tol(double abs_tol);
  bool singular() const;
  bool uses_pfmg() const;  // the preconditioner chosen at set-up (see PoissonOptions::preconditioner)
  const amr::Level<D>& level() const;
  double alpha() const;
  double beta() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace valveflow::fluid
