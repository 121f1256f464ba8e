// CompositePoisson<D>: the composite Helmholtz/Poisson solve (α I − β L^comp) φ = f over all levels of a
// hierarchy at once (never level by level; docs/numerics.md §10), with L^comp the Martin–Colella composite
// Laplacian of CompositeOperators.h (docs/numerics.md §8.2): one unknown per uncovered cell of every level,
// numbered rank by rank; fine rows at the coarse–fine interface read the quadratic CF ghosts of
// amr::CoarseFineInterp as the linear combinations of coarse and fine unknowns they are, and coarse rows next
// to the interface take the average of the fine fluxes through their face (refluxing), so the matrix is
// exactly the matrix-free operator. Physical conditions are folded in as in CellPoisson
// (BoundaryConditions.h). Each row is scaled by its cell volume (the finite-volume form, which makes the
// coefficients of the uniform parts level-independent in 2D).
//
// The matrix is not symmetric (the CF stencils), so it is solved by hypre ParCSR GMRES (FlexGMRES, BiCGSTAB)
// preconditioned by one BoomerAMG V-cycle, or by diagonal scaling when the operator is nearly diagonal
// (CompositePoissonOptions::preconditioner); matrix, preconditioner and Krylov set-up are built once per
// hierarchy layout, α, β and boundary-condition types and reused by every solve. The singular problem
// (α = 0, no Dirichlet face) is solved with the right-hand side projected onto the range (the volume-
// weighted sum of f removed: the composite operator is conservative) and returns the solution of zero
// volume-weighted mean. After the solve, covered cells hold the average of the finer values.
#pragma once

#include <memory>

#include "amr/Hierarchy.h"
#include "fluid/CellPoisson.h"
#include "fluid/CompositeOperators.h"

namespace valveflow::fluid {

// The BoomerAMG settings are hypre's (reference manual, HYPRE_BoomerAMGSet*); the defaults are the
// fastest to 1e-10 of the sweep in docs/performance.md ("Composite Poisson solve").
struct CompositePoissonOptions {
  enum class Krylov { gmres, bicgstab, flexgmres };
  enum class Coarsening { hmis, pmis, falgout };  // hypre coarsen types 10, 8, 6
  // hypre interp types 6 (extended+i), 7 (extended+i, only without a common C point), 8 (standard)
  enum class Interpolation { ext_i, ext_i_cc, standard };
  // Smoother on every level but the coarsest: hybrid symmetric Gauss–Seidel (hypre relax type 6),
  // hybrid Gauss–Seidel forward down / backward up (3 / 4), l1-scaled hybrid symmetric GS (8),
  // l1-scaled GS forward down / backward up (13 / 14), l1-scaled Jacobi (18).
  enum class Relaxation { hybrid_sym_gs, hybrid_gs, l1_sym_gs, l1_gs, l1_jacobi };
  double rel_tol = 1e-10;  // ||b − Aφ||₂ ≤ rel_tol ||b||₂ in the volume-scaled rows
  // ... or ||b − Aφ||₂ ≤ abs_tol ||V||₂ (V the cell volumes): a residual of abs_tol in every cell of the
  // unscaled equation. For right-hand sides that are themselves tiny (the divergence of a nearly
  // divergence-free field), where a relative tolerance asks for less than round-off.
  double abs_tol = 0.0;
  int max_iter = 100;
  Krylov krylov = Krylov::gmres;
  int gmres_restart = 50;
  double strong_threshold = 0.25;  // BoomerAMG strength threshold (< 0: hypre's default, 0.25)
  Coarsening coarsening = Coarsening::hmis;
  Interpolation interpolation = Interpolation::ext_i;
  int interp_max_elements = 6;  // truncation of interpolation rows (P_max); 0: none
  Relaxation relaxation = Relaxation::hybrid_sym_gs;
  int sweeps = 1;               // pre- and post-smoothing sweeps per level
  int aggressive_levels = 0;    // levels of aggressive coarsening (multipass interpolation)
  bool cf_relax_order = false;  // relax C points first on the way down, F first on the way up
  int print_level = 0;          // hypre's Krylov printing
  // Preconditioner of the Krylov solver: one BoomerAMG V-cycle, or diagonal scaling (Jacobi), far
  // cheaper per iteration and faster overall when the operator is nearly diagonal — the Crank–Nicolson
  // operator α − βL at an advective or IB time step. `automatic` takes Jacobi when the estimate
  // κ ≈ 1 + 4β Σ_d h_d⁻² / α of the condition number (h of the finest level; a Gershgorin bound away
  // from the coarse–fine rows, whose quadratic ghost weights are partly negative) is at most
  // jacobi_max_condition (measured: Jacobi + BiCGSTAB the faster up to κ ≈ 8.7 in 2D and 7.7 in 3D,
  // docs/performance.md), and then runs jacobi_krylov instead of krylov, and otherwise the composite
  // multigrid (fac) on 2+ levels when composite_multigrid, BoomerAMG otherwise. A singular problem
  // (α = 0) never takes Jacobi.
  // fac: the geometric composite multigrid of CompositeFAC.h (level solves by PFMG), on 2+ levels.
  enum class Preconditioner { automatic, boomeramg, jacobi, fac };
  Preconditioner preconditioner = Preconditioner::boomeramg;
  double jacobi_max_condition = 8;
  Krylov jacobi_krylov = Krylov::bicgstab;
  // With diagonal scaling on 2+ levels, where every row's off-diagonal sum Σ_{j≠r}|a_rj| is at most
  // this fraction of its diagonal |a_rr| (so the error contracts by that factor per iteration in the
  // maximum norm), the solve is the Jacobi iteration itself, x ← x + D⁻¹(b − Ax): one product and one
  // norm per iteration, against BiCGSTAB's two products and five inner products, which overshoot the
  // tolerance by a whole iteration at a time. It stops on the Krylov solvers' criterion (rel_tol of
  // ||b||, or abs_tol), and hands over to jacobi_krylov from its iterate if it stalls (a residual not
  // below 0.9 of the last) or reaches max_iter. On one level it is taken, instead of level_pfmg's
  // CellPoisson, where the interior rows' ratio 2βΣ_d h_d⁻² / (α + 2βΣ_d h_d⁻²) is at most this. 0: never.
  double jacobi_iteration_max_ratio = 0.5;
  bool composite_multigrid = true;  // what `automatic` takes where it does not take Jacobi
  // fac: how many times a level refined by 4 takes its multigrid step per application (CompositeFAC.h):
  // 1 for the warm-started solves of a time step (16 % fewer instructions per step than 2), 2 for
  // solves from a zero guess (9–10 instead of 10–11 iterations with fac_coarse_fine_rows, 11–13
  // instead of 15–21 without).
  int fac_ratio4_passes = 1;
  // fac: the PFMG levels of the correction of a level refined by 2 (CompositeFAC.h): 1, its
  // relaxation alone (fewest instructions per solve); 2, one semicoarsening more (9–10 instead of 9–12
  // iterations from zero, at 1.3× the cost of each, slower per solve); 0, a whole V-cycle of its own.
  int fac_ratio2_pfmg_levels = 1;
  // fac: a level's own operator has, beside the coarse–fine interface, the composite matrix's fine rows
  // with the coarse correction at zero (PoissonOptions::coarse_fine_ratio) instead of a zero ghost:
  // 10–11 instead of 15–17 GMRES iterations to 1e-10 from zero on 2 levels of ratio 4.
  bool fac_coarse_fine_rows = true;
  // fac: after the sweep from coarse to fine, one back down from level L−1 to 1 (CompositeFAC.h):
  // fewer iterations from zero on 3+ levels (9 instead of 11–12 with ratio 2), not worth its cost in
  // the warm-started solves of a time step.
  bool fac_symmetric = false;
  // A hierarchy of one level is a uniform grid: with `level_pfmg` its solve is CellPoisson's (hypre
  // Struct PCG with a PFMG V-cycle, or diagonal scaling when κ ≤ level_jacobi_max_condition), the
  // solver of a uniform grid, 3–8× cheaper per iteration than BoomerAMG on the same matrix; the
  // tolerances keep their meaning (abs_tol per cell). Off: the assembled composite matrix with the
  // options above, on one level too (for comparisons).
  bool level_pfmg = true;
  double level_jacobi_max_condition = 4;
};

template <int D>
class CompositePoisson {
 public:
  // Numbers the uncovered cells of h's levels, assembles the matrix and sets up the solver; bc gives
  // the types (and values) of every boundary face at `time`. Throws InputError for α < 0, β ≤ 0 or
  // options out of range, Error when the levels are not properly nested. Collective.
  CompositePoisson(const amr::Hierarchy<D>& h, double alpha, double beta, ScalarBc<D> bc,
                   const CompositePoissonOptions& options = {}, double time = 0.0);
  ~CompositePoisson();
  CompositePoisson(const CompositePoisson&) = delete;
  CompositePoisson& operator=(const CompositePoisson&) = delete;

  // Solves for component phi_comp of phi on every level (uncovered valid cells on entry: the initial
  // guess) with right-hand side f_comp of f and bc's values at `time`; covered cells then get the
  // average of the finer level. Throws Error, with the residual history, when rel_tol is not reached
  // in max_iter iterations, and when the hierarchy's layouts or a boundary face's type changed.
  SolveInfo solve(const LevelFields<D>& phi, const LevelFields<D>& f, double time, int phi_comp = 0,
                  int f_comp = 0);

  // r = (α I − β L^comp) φ matrix-free (composite_laplacian with bc at `time`); fills phi's ghosts.
  void apply(const LevelFields<D>& phi, const LevelFields<D>& r, double time, int phi_comp = 0,
             int r_comp = 0) const;

  // Changes abs_tol for the following solves.
  void set_abs_tol(double abs_tol);

  bool singular() const;
  // True when the solver is preconditioned by diagonal scaling rather than BoomerAMG or PFMG.
  bool uses_jacobi() const;
  bool uses_jacobi_iteration() const;  // CompositePoissonOptions::jacobi_iteration_max_ratio
  // True when the solve is CellPoisson's on the one level (level_pfmg).
  bool uses_level_solver() const;
  std::int64_t num_unknowns() const;  // uncovered cells of all levels
  double setup_seconds() const;       // wall time of the constructor on this rank

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace valveflow::fluid
