// CompositeFAC<D>: a fast adaptive composite (FAC) multigrid preconditioner for the composite operator
// V(α − βL^comp) of CompositePoisson (docs/numerics.md §10; McCormick's FAC as IBAMR's
// FACPreconditioner and AMReX's MLMG arrange it): one application, coarse to fine, is for each level k
//   1. the composite residual r − A e (the assembled composite matrix: refluxing and the quadratic
//      coarse–fine stencils are in it),
//   2. restricted to every cell of level k — an uncovered cell takes its own row, a covered one the
//      average of the finer level's (the fine flux balance of the composite rows over it),
//   3. one PFMG V-cycle of level k's own operator (α − βL_k) over level k's boxes (CellPoisson::vcycle;
//      below level 0 PFMG keeps coarsening, the level-0 correction is the coarse-grid solve) — on a
//      level refined by 2 only its relaxation (`ratio2_pfmg_levels` 1: the coarser levels' correction
//      is its coarse grid; 9–12 GMRES iterations from a zero guess instead of 10–11, at 9 % fewer
//      instructions per solve, and 8.7 % fewer for a 2D hierarchy benchmark run, its uniform steps
//      included; a level refined by 4 so corrected takes 28 instead of 10 iterations, the wavelengths
//      between 2h and 8h left untouched),
//   4. the correction added to the rows of level k and, interpolated (conservative quadratic), of
//      every finer level.
// Level k's operator in step 3 has, beside the coarse–fine interface, the composite matrix's fine rows
// with the coarse correction at zero (`coarse_fine_rows`, PoissonOptions::coarse_fine_ratio: the ghost
// w1 φ_i + w2 φ_{i−n} of the normal quadratic instead of a ghost of zero): 9–10 instead of 14–17 GMRES
// iterations to 1e-10 from zero with a level of ratio 4 (tests/fluid/test_composite_poisson.cpp), and
// in the time step of a 3D hierarchy of ratio 4 6.2 / 5.5 / 6.1 instead of 10.5 / 9.0 / 9.6 iterations
// of the MAC, projection and pressure solves (docs/performance.md).
// A level refined by 4 from the one below takes steps 1–4 `ratio4_passes` times: twice, 11 instead of
// 15–17 GMRES iterations from a zero guess (with zero ghosts; 9–10 instead of 10–11 with the composite
// rows); but in the time step, warm-started, twice was 6 instead of 8 iterations of the MAC solve at
// 16 % more instructions for the whole step (2D 64² + ratio 4, zero ghosts, docs/performance.md), so
// the solves of the time step take it once.
// Level k's solve sees a zero correction beyond its boxes; the composite residual of the next level
// puts the coarse–fine coupling back. `symmetric` adds a sweep back down, levels L−1 … 1 (the residual
// that the finer corrections left on the coarser levels' rows): from zero 9 instead of 11–12 GMRES
// iterations on 3 levels of ratio 2, 14 instead of 17 on 3 of ratio 4, at about the same cost per solve
// (bench_composite_poisson); in the warm-started solves of the time step 3.3–3.5 instead of 3.5–4.2
// iterations, but 16 % more instructions in FAC (2D, 3 levels), so the time step leaves it off. Used as
// the preconditioner of hypre's Krylov methods on the composite matrix (not symmetric: GMRES or
// BiCGSTAB). Iterations to 1e-10 do not grow with the grid (with whole V-cycles on every level: 10 at
// 128² and 256² base grids in 2D, 11 at 32³ and 48³ in 3D; with relaxation alone on the levels refined
// by 2, 8–9 at three scales of the grid in tests/fluid/test_composite_poisson.cpp).
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "amr/Hierarchy.h"
#include "amr/LevelData.h"
#include "fluid/BoundaryConditions.h"
#include "fluid/CellPoisson.h"

namespace valveflow::fluid {

template <int D>
class CompositeFAC {
 public:
  // A local row of the composite system: the uncovered cell `cell` of patch `li` on level `level`.
  struct Row {
    int level, li;
    amr::IntVect<D> cell;
  };
  // out = b − A e over this rank's rows from row0 on (collective), for the e being built: the
  // correction of level k reads the rows of levels k and finer alone (row0 = their first), the
  // other entries of out may be left as they are.
  using Residual = std::function<void(const double* e, double* out, std::size_t row0)>;

  // rows: this rank's rows in the order of the composite vectors. `singular`: the composite problem
  // has a null space of constants (α = 0, no Dirichlet face). Collective.
  CompositeFAC(const amr::Hierarchy<D>& h, double alpha, double beta, const ScalarBc<D>& bc, double time,
               std::vector<Row> rows, bool singular, int ratio4_passes = 1, int ratio2_pfmg_levels = 1,
               bool coarse_fine_rows = true, bool symmetric = false);
  ~CompositeFAC();

  // e = M⁻¹ b on this rank's rows (volume-scaled, as the composite matrix's rows). Collective.
  void apply(const double* b, double* e, const Residual& residual);

 private:
  void correct(int k, const double* res, double* e);

  const amr::Hierarchy<D>* h_;
  std::vector<Row> rows_;
  bool singular_;
  int ratio4_passes_;
  bool symmetric_;
  std::vector<std::unique_ptr<CellPoisson<D>>> level_;  // per level
  std::vector<amr::LevelData<D>> r_, p_;  // per level: restricted residual; correction (interpolated)
  std::vector<bool> covers_domain_;
  std::vector<double> res_;
  // Per row: its cell in r_ and p_ of its level, and its volume; rows are in level order, those of
  // levels ≥ k from first_[k] on.
  std::vector<double*> rcell_, pcell_;
  std::vector<double> inv_vol_;
  std::vector<std::size_t> first_;
  // The rows as runs whose cells follow each other in r_ and p_ (an x-row of a box, or more), each
  // inside one level: rows n0..n0+len−1 at rcell_[n0].., pcell_[n0]..; the runs of levels ≥ k from
  // first_run_[k] on.
  struct Run {
    std::size_t n0, len;
  };
  std::vector<Run> runs_;
  std::vector<std::size_t> first_run_;
};

}  // namespace valveflow::fluid
