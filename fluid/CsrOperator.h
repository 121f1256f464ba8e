// CsrOperator: y = αAx + βy for an assembled hypre ParCSR matrix (the composite operators of
// CompositePoisson), by our own loop over a copy of its local rows, and hypre's Krylov solvers (GMRES,
// BiCGSTAB) that use it as their matrix–vector product through hypre's Krylov function tables
// (krylov.h), everything else being hypre's ParCSR vector functions. hypre's host CSR product costs
// about 46 instructions per row of the 2D composite matrices (2.26, callgrind: separate passes for β
// and α and a generic multi-vector loop), which made it the largest single cost of a hierarchy step
// (20 % of the instructions, docs/performance.md). This one finds the rows that are a constant-
// coefficient stencil (most of them) and applies those as a stencil, the rest as CSR rows, in one pass
// with α and β folded in.
// Off-rank columns are fetched with the matrix's own communication package, as hypre's product does.
#pragma once

#include <HYPRE.h>
#include <HYPRE_krylov.h>
#include <HYPRE_parcsr_mv.h>

#include <vector>

namespace valveflow::fluid {

class CsrOperator {
 public:
  // Copies A's local rows; hypre's Krylov solvers set up with A find this operator by A's address
  // while it lives. A must outlive it and keep its values.
  explicit CsrOperator(HYPRE_ParCSRMatrix A);
  ~CsrOperator();
  CsrOperator(const CsrOperator&) = delete;
  CsrOperator& operator=(const CsrOperator&) = delete;

  // y = αAx + βy on this rank's rows (x and y local arrays of A's row partition). Collective when A
  // has off-rank columns.
  void apply(double alpha, const double* x, double beta, double* y) const;

  // r = b − Ax in one pass (collective like apply); the bits of copying b into r and applying with β = 1.
  // Rows from row0 on only (the others of r are left as they are): FAC's correction of level k reads
  // the residual of levels k and finer alone, whose rows come last.
  void residual(const double* b, const double* x, double* r, int row0 = 0) const;
  // x += D⁻¹ r, D the diagonal of A: the Jacobi iteration's update.
  void jacobi_update(const double* r, double* x) const;
  // The largest Σ_{j≠r} |a_rj| / |a_rr| of this rank's rows (Gershgorin: D⁻¹A's eigenvalues lie within
  // that distance of 1, and the Jacobi iteration contracts the error by it in the maximum norm).
  double max_offdiagonal_ratio() const { return max_ratio_; }

  // The diagonal scaling preconditioner x = D⁻¹ b of the Krylov solvers (HYPRE_ParCSRDiagScale's
  // arguments and bits: b_r / a_rr) as one loop over a copy of the diagonal; `solver`, the
  // preconditioner's data given to the Krylov solver, is the CsrOperator of A (hypre's own scaling
  // when it is null). hypre's read each row's first entry through the row starts, 5 % of a 2D 3-level
  // hierarchy step's samples.
  static HYPRE_Int diag_scale(HYPRE_Solver solver, HYPRE_ParCSRMatrix A, HYPRE_ParVector b,
                              HYPRE_ParVector x);

  // A GMRES or BiCGSTAB solver (to be used with the HYPRE_ParCSRGMRES* / HYPRE_ParCSRBiCGSTAB*
  // setters, Setup, Solve and Destroy) whose matrix–vector product is the CsrOperator of the matrix
  // it is set up with, or hypre's when there is none, and whose inner products sum in the lanes of
  // amr/Reduce.h (not hypre's order: the iterates differ from hypre's at round-off).
  static HYPRE_Solver create_gmres();
  static HYPRE_Solver create_bicgstab();

  // How this rank's rows are applied: as a symmetric constant stencil, as a run of one entry pattern,
  // or as a CSR row.
  struct Census {
    long long stencil_rows = 0, pattern_rows = 0, csr_rows = 0;
  };
  Census census() const;

 private:
  void find_runs();
  // y = αAx + β yin (yin may be y) on the rows from row0 on.
  void apply_from(double alpha, const double* x, double beta, const double* yin, double* y,
                  int row0 = 0) const;
  // Rows [r0, r1) that are one constant-coefficient stencil: c[0] x_r + Σ_j c[j] (x_{r−s_j} + x_{r+s_j}),
  // j = 1..k (k = 2 in 2D, 3 in 3D): the interior of every box region, run by a loop the compiler
  // vectorises; the other rows (next to box edges, coarse–fine and physical boundaries, off-rank
  // columns) by the pattern runs or the CSR loop.
  struct Run {
    int r0, r1, k;
    int s[3];
    double c[4];
  };
  // Rows [r0, r1) whose entries have one pattern: Σ_q v_q x_{r+o_q}, q = 0..m−1 in the order of the
  // row's entries (the CSR loop's sum, so the same bits): a face of a box beside another box of its
  // level, whose neighbours across that face are numbered in the other box, at an offset of its own.
  struct PatternRun {
    int r0, r1, m, e0;  // the pattern: offsets po_[e0 .. e0 + m), values pv_[e0 .. e0 + m)
  };
  HYPRE_ParCSRMatrix A_;
  int n_ = 0;
  std::vector<Run> runs_;
  std::vector<PatternRun> pattern_runs_;
  std::vector<int> po_;
  std::vector<double> pv_;
  std::vector<int> irregular_;  // rows not in a run, increasing
  std::vector<int> ip_, ic_;    // their entries (diagonal block), row by row: starts, columns
  std::vector<double> iv_;      // and values
  // The diagonal block's rows, hypre's own arrays, read while the runs are found (not copied: at 64³ a
  // copy added 22 MB to the peak); the off-diagonal block's, copied.
  const HYPRE_Int *di_ = nullptr, *dj_ = nullptr;
  const HYPRE_Complex* dv_ = nullptr;
  std::vector<int> oi_, oj_;
  std::vector<double> ov_;
  std::vector<double> inv_diag_;  // 1 / a_rr
  std::vector<double> diag_;      // a_rr
  double max_ratio_ = 0;
  mutable std::vector<double> send_, xo_;  // the values sent to other ranks; the off-rank columns
};

}  // namespace valveflow::fluid
