#include "fluid/CompositePoisson.h"

#include <HYPRE.h>
#include <HYPRE_IJ_mv.h>
#include <HYPRE_parcsr_ls.h>
#include <krylov.h>  // hypre_(Flex)GMRESData / hypre_BiCGSTABData: the residual norms hypre logs

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include "amr/BoxSearch.h"
#include "amr/CoarseFineInterp.h"
#include "amr/Composite.h"
#include "amr/Error.h"
#include "amr/Reduce.h"
#include "amr/Transfer.h"
#include "fluid/CompositeFAC.h"
#include "fluid/CsrOperator.h"
#include "fluid/Hypre.h"
#include "fluid/Operators.h"

namespace valveflow::fluid {

using amr::Box;
using amr::IntVect;

namespace {

// A row or a flux under construction: (global column, coefficient) pairs, merged at the end.
using Terms = std::vector<std::pair<HYPRE_BigInt, double>>;

void merge(Terms& t) {
  std::sort(t.begin(), t.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::size_t k = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (k > 0 && t[k - 1].first == t[i].first)
      t[k - 1].second += t[i].second;
    else
      t[k++] = t[i];
  }
  t.resize(k);
}

}  // namespace

template <int D>
struct CompositePoisson<D>::Impl {
  const amr::Hierarchy<D>* h = nullptr;
  double alpha = 0, beta = 1;
  ScalarBc<D> bc;
  CompositePoissonOptions opt;
  Comm comm;
  std::vector<std::uint64_t> layout_ids;
  double setup_s = 0;

  // Numbering: per level, the uncovered regions of every box (box order) with their first global
  // index; first[l][b] is the first region of box b, first[l][b+1] one past its last.
  struct Region {
    Box<D> box;
    HYPRE_BigInt offset;
  };
  std::vector<std::vector<Region>> regions;
  std::vector<std::vector<int>> first;
  std::vector<amr::BoxList<D>> covered;   // per level: the cells under level l+1
  std::vector<amr::BoxSearch<D>> search;  // per level: cell → box
  HYPRE_BigInt ilower = 0, iupper = -1, nglobal = 0;
  std::vector<double> vol;  // per local row: the cell volume (row scale)
  double vol_norm = 0;      // ||V||₂ over all ranks

  // CF ghost stencils per fine level and box, keyed by ghost cell (level 0: none).
  using Stencil = typename amr::CoarseFineInterp<D>::GhostStencil;
  std::vector<std::vector<std::map<IntVect<D>, Stencil>>> ghosts;

  // Boundary faces of local rows: rhs[row] += coeff · value of bc on that face.
  struct BoundaryTerm {
    int row, axis, side;
    std::array<double, D> x;
    BcType type;
    double coeff;
  };
  std::vector<BoundaryTerm> bterms;
  bool singular = false;

  HYPRE_IJMatrix A = nullptr;
  HYPRE_ParCSRMatrix parA = nullptr;
  HYPRE_IJVector vb = nullptr, vx = nullptr, vr = nullptr;
  HYPRE_ParVector parb = nullptr, parx = nullptr, parr = nullptr;
  std::unique_ptr<CompositeFAC<D>> fac;  // Preconditioner::fac
  std::unique_ptr<CsrOperator> op;       // the product of the Krylov solvers and of fac's residuals
  HYPRE_Solver krylov = nullptr, amg = nullptr;
  bool krylov_set_up = false;
  bool jacobi = false;  // diagonal scaling instead of BoomerAMG (CompositePoissonOptions::preconditioner)
  bool jacobi_iteration = false;  // the Jacobi iteration before any Krylov solve (jacobi_iteration_max_ratio)
  std::unique_ptr<CellPoisson<D>> level_solver;  // one level with level_pfmg
  std::int64_t level_cells = 0;

  enum class Kind { uncovered, covered, outside };
  struct Loc {
    Kind kind;
    int box;
    HYPRE_BigInt gid;
    IntVect<D> cell;  // periodic image inside the domain
  };

  std::string describe() const {
    std::ostringstream os;
    os << "CompositePoisson<" << D << "> (" << h->num_levels() << " levels, " << nglobal
       << " unknowns, alpha = " << alpha << ", beta = " << beta << ")";
    return os.str();
  }

  Loc locate(int l, IntVect<D> c, int hint) const {
    const amr::Level<D>& L = h->level(l);
    const Box<D>& dom = L.geom.domain;
    for (int d = 0; d < D; ++d) {
      if (!L.geom.periodic[d]) {
        if (c[d] < dom.lo[d] || c[d] > dom.hi[d]) return {Kind::outside, -1, -1, c};
        continue;
      }
      const int n = dom.size(d);
      c[d] = dom.lo[d] + ((c[d] - dom.lo[d]) % n + n) % n;
    }
    int b = -1;
    if (hint >= 0 && L.layout[hint].contains(c))
      b = hint;
    else
      b = search[l].find(c);
    if (b < 0) return {Kind::outside, -1, -1, c};
    for (int r = first[l][b]; r < first[l][b + 1]; ++r) {
      const Box<D>& B = regions[l][r].box;
      if (!B.contains(c)) continue;
      HYPRE_BigInt k = 0;
      for (int d = D - 1; d >= 0; --d) k = k * B.size(d) + (c[d] - B.lo[d]);
      return {Kind::uncovered, b, regions[l][r].offset + k, c};
    }
    return {Kind::covered, b, -1, c};
  }

  // Adds w·φ(cell of level l) to t: the unknown of an uncovered cell, or the average of the finer
  // cells under a covered one (what average_down leaves there).
  void expand(int l, const IntVect<D>& c, double w, int hint, Terms& t) const {
    const Loc loc = locate(l, c, hint);
    if (loc.kind == Kind::uncovered) {
      t.emplace_back(loc.gid, w);
      return;
    }
    if (loc.kind == Kind::outside || l == h->finest_level()) {
      std::ostringstream os;
      os << describe() << ": cell " << c << " of level " << l
         << " read by a coarse-fine stencil is not a cell of that level; the levels must be properly nested";
      throw Error(os.str());
    }
    const int R = h->ratio(l + 1);
    double wf = w;
    for (int d = 0; d < D; ++d) wf /= R;
    amr::for_each_cell(Box<D>(loc.cell, loc.cell).refine(R),
                       [&](const IntVect<D>& f) { expand(l + 1, f, wf, -1, t); });
  }

  const Stencil& ghost(int l, int b, const IntVect<D>& g) const {
    const auto it = ghosts[l][b].find(g);
    if (it == ghosts[l][b].end()) {
      std::ostringstream os;
      os << describe() << ": no coarse-fine stencil for ghost cell " << g << " of box " << b << " of level "
         << l;
      throw Error(os.str());
    }
    return it->second;
  }

  // k·φ(ghost g of box b on level l) into t, through its CF stencil.
  void add_ghost(int l, int b, const IntVect<D>& g, double k, Terms& t) const {
    const Stencil& s = ghost(l, b, g);
    for (const auto& [c, w] : s.coarse) expand(l - 1, c, k * w, -1, t);
    for (const auto& [c, w] : s.fine) expand(l, c, k * w, b, t);
  }

  // hypre's preconditioner calls for CompositeFAC (the solver handle is this Impl).
  static HYPRE_Int fac_solve(HYPRE_Solver solver, HYPRE_ParCSRMatrix A, HYPRE_ParVector b, HYPRE_ParVector x);
  static HYPRE_Int fac_setup(HYPRE_Solver, HYPRE_ParCSRMatrix, HYPRE_ParVector, HYPRE_ParVector) { return 0; }

  void number();
  void build_ghost_stencils();
  void assemble(double time);
  void setup_solver(double time);
  void setup_amg();
  void create_krylov(HYPRE_PtrToParSolverFcn pre_solve, HYPRE_PtrToParSolverFcn pre_setup);
  void setup_krylov();  // the Krylov solver's Setup (its work vectors), once
  template <typename F>
  void for_each_local_row(F&& f) const;
  // The same rows as runs along x: f(l, li, b, first cell, length, first row).
  template <typename F>
  void for_each_local_run(F&& f) const;
};

// Global indices rank by rank (hypre's rows are contiguous per rank), then level, box, region, cell.
template <int D>
void CompositePoisson<D>::Impl::number() {
  const int L = h->num_levels();
  const auto unc = amr::uncovered_regions(*h);
  search.clear();
  for (int l = 0; l < L; ++l) search.emplace_back(h->level(l).layout.boxes());
  regions.assign(L, {});
  first.assign(L, {});
  covered.assign(L, {});
  for (int l = 0; l + 1 < L; ++l) covered[l] = amr::coarsen(h->level(l + 1).layout.boxes(), h->ratio(l + 1));
  std::vector<std::vector<HYPRE_BigInt>> box_offset(L);
  HYPRE_BigInt next = 0;
  for (int r = 0; r < comm.size(); ++r) {
    if (r == comm.rank()) ilower = next;
    for (int l = 0; l < L; ++l) {
      box_offset[l].resize(h->level(l).size());
      for (int b = 0; b < h->level(l).size(); ++b)
        if (h->level(l).owners[b] == r) {
          box_offset[l][b] = next;
          next += amr::num_cells(unc[l][b]);
        }
    }
    if (r == comm.rank()) iupper = next - 1;
  }
  nglobal = next;
  for (int l = 0; l < L; ++l) {
    first[l].push_back(0);
    for (int b = 0; b < h->level(l).size(); ++b) {
      HYPRE_BigInt o = box_offset[l][b];
      for (const auto& B : unc[l][b]) {
        regions[l].push_back({B, o});
        o += B.num_cells();
      }
      first[l].push_back(static_cast<int>(regions[l].size()));
    }
  }
}

// Every rank needs the stencils of ghosts of boxes it does not own (a coarse row next to a fine box
// of another rank), so each builds all of them from a copy of the levels owned by itself alone.
template <int D>
void CompositePoisson<D>::Impl::build_ghost_stencils() {
  ghosts.assign(h->num_levels(), {});
  for (int l = 1; l < h->num_levels(); ++l) {
    amr::Level<D> coarse = h->level(l - 1), fine = h->level(l);
    coarse.comm = fine.comm = Comm::self();
    coarse.owners.assign(coarse.size(), 0);
    fine.owners.assign(fine.size(), 0);
    const amr::CoarseFineInterp<D> cf(coarse, fine, 1);
    ghosts[l].resize(fine.size());
    for (int b = 0; b < fine.size(); ++b)
      for (auto& s : cf.stencils(b)) ghosts[l][b].emplace(s.cell, std::move(s));
  }
}

// Calls f(l, li, b, first cell, length, first row) for every x-run of uncovered cells this rank owns,
// in row order.
template <int D>
template <typename F>
void CompositePoisson<D>::Impl::for_each_local_run(F&& f) const {
  int row = 0;
  for (int l = 0; l < h->num_levels(); ++l) {
    const amr::Level<D>& L = h->level(l);
    for (int b = 0, li = 0; b < L.size(); ++b) {
      if (!L.owns(b)) continue;
      for (int r = first[l][b]; r < first[l][b + 1]; ++r)
        amr::for_each_row(regions[l][r].box, [&](const IntVect<D>& i, int n) {
          f(l, li, b, i, n, row);
          row += n;
        });
      ++li;
    }
  }
}

// Calls f(l, li, b, cell, row) for every uncovered cell this rank owns, in row order.
template <int D>
template <typename F>
void CompositePoisson<D>::Impl::for_each_local_row(F&& f) const {
  for_each_local_run([&](int l, int li, int b, IntVect<D> i, int n, int row) {
    for (int k = 0; k < n; ++k, ++i[0]) f(l, li, b, i, row + k);
  });
}

// Row i of V·(α I − β L^comp): with O the outward difference through a face (the flux of φ out of
// the cell), (L φ)_i = Σ_faces O / h_d (docs/numerics.md §8.2), where O is
//   (φ_n − φ_i)/h                     between two cells of the composite grid on one level,
//   (φ_g − φ_i)/h, φ_g the CF ghost   on a fine cell at the coarse–fine interface (§8.1),
//   R^{1−D} Σ (φ_f − φ_g)/h_f          on a coarse cell whose neighbour is covered (refluxing),
//   2(g − φ_i)/h or g                  on a Dirichlet or Neumann boundary face.
template <int D>
void CompositePoisson<D>::Impl::assemble(double time) {
  const HYPRE_BigInt nlocal = iupper - ilower + 1;
  const std::size_t nrows = static_cast<std::size_t>(nlocal);
  vol.assign(nrows, 0.0);
  bool dirichlet = false;
  // Each row is formed in one reused list and appended to flat arrays in the order visited; a list
  // per row (with its capacity and heap overhead, 256 B per row in 3D) made the assembly the peak of
  // a 3D step's memory (docs/performance.md, "A step's memory per cell").
  std::vector<HYPRE_Int> diag(nrows), offd(nrows), ncols;
  std::vector<HYPRE_BigInt> rowid, cols;
  std::vector<double> vals;
  ncols.reserve(nrows);
  rowid.reserve(nrows);
  cols.reserve(nrows * (2 * D + 1) + nrows / 8);
  vals.reserve(cols.capacity());
  Terms t;
  for_each_local_row([&](int l, int, int b, const IntVect<D>& i, int row) {
    const amr::Level<D>& L = h->level(l);
    const double V = L.geom.cell_volume();
    vol[row] = V;
    t.clear();
    const HYPRE_BigInt me = ilower + row;
    t.emplace_back(me, alpha * V);
    for (int d = 0; d < D; ++d) {
      const double hd = L.geom.dx(d);
      const double k = -beta * V / hd;  // coefficient of O in the row
      for (int side = 0; side < 2; ++side) {
        const int s = side ? 1 : -1;
        const IntVect<D> n = i + IntVect<D>::unit(d) * s;
        if (!L.geom.periodic[d] && (n[d] < L.geom.domain.lo[d] || n[d] > L.geom.domain.hi[d])) {
          const auto x = face_center(L.geom, i, d, side);
          const FaceBc f = bc(d, side, x, time);
          if (f.type == BcType::dirichlet) {
            dirichlet = true;
            t.emplace_back(me, -2 * k / hd);
            bterms.push_back({row, d, side, x, f.type, -2 * k / hd});
          } else {
            bterms.push_back({row, d, side, x, f.type, -k});
          }
          continue;
        }
        const Loc loc = locate(l, n, b);
        if (loc.kind == Kind::uncovered) {
          t.emplace_back(loc.gid, k / hd);
          t.emplace_back(me, -k / hd);
        } else if (loc.kind == Kind::outside) {
          // Fine side of the interface: n is a CF ghost of box b.
          t.emplace_back(me, -k / hd);
          add_ghost(l, b, n, k / hd, t);
        } else {
          // Coarse side: the average of the fine fluxes through this face.
          const amr::Level<D>& Lf = h->level(l + 1);
          const int R = Lf.ratio;
          double kf = k / Lf.geom.dx(d);
          for (int a = 0; a < D - 1; ++a) kf /= R;
          Box<D> layer = Box<D>(loc.cell, loc.cell).refine(R);
          layer.lo[d] = layer.hi[d] = side ? layer.lo[d] : layer.hi[d];
          amr::for_each_cell(layer, [&](const IntVect<D>& f) {
            const Loc fl = locate(l + 1, f, -1);
            expand(l + 1, f, kf, fl.box, t);
            add_ghost(l + 1, fl.box, f - IntVect<D>::unit(d) * s, -kf, t);
          });
        }
      }
    }
    merge(t);
    rowid.push_back(me);
    ncols.push_back(static_cast<HYPRE_Int>(t.size()));
    for (const auto& [c, w] : t) {
      (c >= ilower && c <= iupper ? diag[row] : offd[row])++;
      cols.push_back(c);
      vals.push_back(w);
    }
  });
  if (rowid.size() != nrows)
    throw Error(describe() + ": the assembly visited " + std::to_string(rowid.size()) + " of its " +
                std::to_string(nrows) + " local rows");
  singular = alpha == 0 && !comm.any(dirichlet);
  double v2 = 0;
  for (double v : vol) v2 += v * v;
  vol_norm = std::sqrt(comm.sum(v2));

  hypre_check(HYPRE_IJMatrixCreate(comm.get(), ilower, iupper, ilower, iupper, &A), "HYPRE_IJMatrixCreate");
  hypre_check(HYPRE_IJMatrixSetObjectType(A, HYPRE_PARCSR), "HYPRE_IJMatrixSetObjectType");
  // Exact counts: hypre crashes on off-diagonal sizes > 0 on a rank without off-process columns.
  hypre_check(HYPRE_IJMatrixSetDiagOffdSizes(A, diag.data(), offd.data()), "HYPRE_IJMatrixSetDiagOffdSizes");
  hypre_check(HYPRE_IJMatrixInitialize(A), "HYPRE_IJMatrixInitialize");
  hypre_check(HYPRE_IJMatrixSetValues(A, static_cast<HYPRE_Int>(nrows), ncols.data(), rowid.data(),
                                      cols.data(), vals.data()),
              "HYPRE_IJMatrixSetValues");
  hypre_check(HYPRE_IJMatrixAssemble(A), "HYPRE_IJMatrixAssemble");
  hypre_check(HYPRE_IJMatrixGetObject(A, reinterpret_cast<void**>(&parA)), "HYPRE_IJMatrixGetObject");
  std::vector<HYPRE_BigInt>().swap(cols);
  std::vector<double>().swap(vals);

  for (HYPRE_IJVector* v : {&vb, &vx, &vr}) {
    hypre_check(HYPRE_IJVectorCreate(comm.get(), ilower, iupper, v), "HYPRE_IJVectorCreate");
    hypre_check(HYPRE_IJVectorSetObjectType(*v, HYPRE_PARCSR), "HYPRE_IJVectorSetObjectType");
    hypre_check(HYPRE_IJVectorInitialize(*v), "HYPRE_IJVectorInitialize");
    std::vector<double> zero(nrows, 0.0);
    hypre_check(HYPRE_IJVectorSetValues(*v, static_cast<HYPRE_Int>(nrows), rowid.data(), zero.data()),
                "HYPRE_IJVectorSetValues");
    hypre_check(HYPRE_IJVectorAssemble(*v), "HYPRE_IJVectorAssemble");
  }
  HYPRE_IJVectorGetObject(vb, reinterpret_cast<void**>(&parb));
  HYPRE_IJVectorGetObject(vx, reinterpret_cast<void**>(&parx));
  HYPRE_IJVectorGetObject(vr, reinterpret_cast<void**>(&parr));
}

template <int D>
HYPRE_Int CompositePoisson<D>::Impl::fac_solve(HYPRE_Solver solver, HYPRE_ParCSRMatrix A, HYPRE_ParVector b,
                                               HYPRE_ParVector x) {
  Impl& s = *reinterpret_cast<Impl*>(solver);
  const double* bd = par_vector_data(b);
  double* xd = par_vector_data(x);
  const std::size_t n = s.vol.size();
  s.fac->apply(bd, xd, [&](const double*, double* out, std::size_t row0) {
    // out = b − A x: x is the correction being built (apply writes into x's data).
    if (s.op) {
      s.op->residual(bd, xd, out, static_cast<int>(row0));
      return;
    }
    HYPRE_ParVectorCopy(b, s.parr);
    HYPRE_ParCSRMatrixMatvec(-1.0, A, x, 1.0, s.parr);
    const double* rd = par_vector_data(s.parr);
    std::copy(rd, rd + n, out);
  });
  return 0;
}

template <int D>
void CompositePoisson<D>::Impl::setup_solver(double time) {
  using O = CompositePoissonOptions;
  double inv_h2 = 0;  // Σ_d h_d⁻² of the finest level: the largest off-diagonal sum of any row
  for (int d = 0; d < D; ++d) {
    const double hd = h->level(h->finest_level()).geom.dx(d);
    inv_h2 += 1.0 / (hd * hd);
  }
  const double kappa = alpha > 0 ? 1 + 4 * beta * inv_h2 / alpha : HUGE_VAL;
  jacobi = !singular &&
           (opt.preconditioner == O::Preconditioner::jacobi ||
            (opt.preconditioner == O::Preconditioner::automatic && kappa <= opt.jacobi_max_condition));
  HYPRE_PtrToParSolverFcn pre_solve = HYPRE_BoomerAMGSolve, pre_setup = HYPRE_BoomerAMGSetup;
  const bool fac_wanted = opt.preconditioner == O::Preconditioner::fac ||
                          (opt.preconditioner == O::Preconditioner::automatic && opt.composite_multigrid);
  if (!jacobi && fac_wanted && h->num_levels() > 1) {
    std::vector<typename CompositeFAC<D>::Row> rows(vol.size());
    for_each_local_row([&](int l, int li, int, const IntVect<D>& i, int row) { rows[row] = {l, li, i}; });
    fac = std::make_unique<CompositeFAC<D>>(*h, alpha, beta, bc, time, std::move(rows), singular,
                                            opt.fac_ratio4_passes, opt.fac_ratio2_pfmg_levels,
                                            opt.fac_coarse_fine_rows, opt.fac_symmetric);
    pre_solve = fac_solve;
    pre_setup = fac_setup;
  } else if (jacobi) {
    pre_solve = CsrOperator::diag_scale;  // HYPRE_ParCSRDiagScale's bits, in one loop
    pre_setup = HYPRE_ParCSRDiagScaleSetup;
    opt.krylov = opt.jacobi_krylov;  // every later dispatch on the Krylov method reads opt.krylov
  } else {
    setup_amg();
  }
  // GMRES and BiCGSTAB multiply by the matrix through our own product (CsrOperator.h), and the
  // diagonal scaling reads its diagonal.
  op = std::make_unique<CsrOperator>(parA);
  jacobi_iteration = jacobi && opt.jacobi_iteration_max_ratio > 0 &&
                     comm.max(op->max_offdiagonal_ratio()) <= opt.jacobi_iteration_max_ratio;
  create_krylov(pre_solve, pre_setup);
  // A solve that the Jacobi iteration usually finishes sets its Krylov solver up (hypre's work vectors)
  // only when it first hands over (solve()). The vectors are calloc'd, so only the pages the set-up
  // writes are resident: 14 B per cell of a 3D step (docs/performance.md).
  if (!jacobi_iteration) setup_krylov();
}

template <int D>
void CompositePoisson<D>::Impl::setup_krylov() {
  using O = CompositePoissonOptions;
  switch (opt.krylov) {
    case O::Krylov::gmres:
      hypre_check(HYPRE_ParCSRGMRESSetup(krylov, parA, parb, parx), "HYPRE_ParCSRGMRESSetup");
      break;
    case O::Krylov::flexgmres:
      hypre_check(HYPRE_ParCSRFlexGMRESSetup(krylov, parA, parb, parx), "HYPRE_ParCSRFlexGMRESSetup");
      break;
    case O::Krylov::bicgstab:
      hypre_check(HYPRE_ParCSRBiCGSTABSetup(krylov, parA, parb, parx), "HYPRE_ParCSRBiCGSTABSetup");
      break;
  }
  krylov_set_up = true;
}

template <int D>
void CompositePoisson<D>::Impl::setup_amg() {
  using O = CompositePoissonOptions;
  hypre_check(HYPRE_BoomerAMGCreate(&amg), "HYPRE_BoomerAMGCreate");
  HYPRE_BoomerAMGSetMaxIter(amg, 1);  // one V-cycle per preconditioner application
  HYPRE_BoomerAMGSetTol(amg, 0.0);
  HYPRE_BoomerAMGSetCoarsenType(amg, opt.coarsening == O::Coarsening::hmis   ? 10
                                     : opt.coarsening == O::Coarsening::pmis ? 8
                                                                             : 6);
  HYPRE_BoomerAMGSetInterpType(amg, opt.interpolation == O::Interpolation::ext_i      ? 6
                                    : opt.interpolation == O::Interpolation::ext_i_cc ? 7
                                                                                      : 8);
  HYPRE_BoomerAMGSetPMaxElmts(amg, opt.interp_max_elements);
  // Down- and up-cycle smoothers.
  int down = 6, up = 6;
  switch (opt.relaxation) {
    case O::Relaxation::hybrid_sym_gs:
      down = up = 6;
      break;
    case O::Relaxation::hybrid_gs:
      down = 3, up = 4;
      break;
    case O::Relaxation::l1_sym_gs:
      down = up = 8;
      break;
    case O::Relaxation::l1_gs:
      down = 13, up = 14;
      break;
    case O::Relaxation::l1_jacobi:
      down = up = 18;
      break;
  }
  HYPRE_BoomerAMGSetRelaxType(amg, down);  // also sets Gaussian elimination on the coarsest level
  HYPRE_BoomerAMGSetCycleRelaxType(amg, down, 1);
  HYPRE_BoomerAMGSetCycleRelaxType(amg, up, 2);
  HYPRE_BoomerAMGSetCycleNumSweeps(amg, opt.sweeps, 1);
  HYPRE_BoomerAMGSetCycleNumSweeps(amg, opt.sweeps, 2);
  HYPRE_BoomerAMGSetRelaxOrder(amg, opt.cf_relax_order ? 1 : 0);
  HYPRE_BoomerAMGSetAggNumLevels(amg, opt.aggressive_levels);
  if (opt.strong_threshold >= 0) HYPRE_BoomerAMGSetStrongThreshold(amg, opt.strong_threshold);
  HYPRE_BoomerAMGSetPrintLevel(amg, 0);
  // A singular coarsest matrix defeats Gaussian elimination: relax there instead.
  if (singular) HYPRE_BoomerAMGSetCycleRelaxType(amg, 6, 3);
}

template <int D>
void CompositePoisson<D>::Impl::create_krylov(HYPRE_PtrToParSolverFcn pre_solve,
                                              HYPRE_PtrToParSolverFcn pre_setup) {
  using O = CompositePoissonOptions;
  HYPRE_Solver pre = jacobi ? reinterpret_cast<HYPRE_Solver>(op.get())
                     : fac  ? reinterpret_cast<HYPRE_Solver>(this)
                            : amg;
  switch (opt.krylov) {
    case O::Krylov::gmres:
      krylov = CsrOperator::create_gmres();
      HYPRE_ParCSRGMRESSetKDim(krylov, opt.gmres_restart);
      HYPRE_ParCSRGMRESSetMaxIter(krylov, opt.max_iter);
      HYPRE_ParCSRGMRESSetTol(krylov, opt.rel_tol);
      HYPRE_ParCSRGMRESSetLogging(krylov, 1);
      // hypre's GMRES stores the residual norm of each iteration (the history of solve()'s Error) only
      // when its print level is positive, whatever the logging level; level 1 prints nothing per
      // iteration (only a rare "false convergence" note), level 2 prints the iterations.
      HYPRE_ParCSRGMRESSetPrintLevel(krylov, std::max(1, opt.print_level));
      HYPRE_ParCSRGMRESSetPrecond(krylov, pre_solve, pre_setup, pre);
      break;
    case O::Krylov::flexgmres:
      hypre_check(HYPRE_ParCSRFlexGMRESCreate(comm.get(), &krylov), "HYPRE_ParCSRFlexGMRESCreate");
      HYPRE_ParCSRFlexGMRESSetKDim(krylov, opt.gmres_restart);
      HYPRE_ParCSRFlexGMRESSetMaxIter(krylov, opt.max_iter);
      HYPRE_ParCSRFlexGMRESSetTol(krylov, opt.rel_tol);
      HYPRE_ParCSRFlexGMRESSetLogging(krylov, 1);
      HYPRE_ParCSRFlexGMRESSetPrintLevel(krylov, std::max(1, opt.print_level));  // as GMRES
      HYPRE_ParCSRFlexGMRESSetPrecond(krylov, pre_solve, pre_setup, pre);
      break;
    case O::Krylov::bicgstab:
      krylov = CsrOperator::create_bicgstab();
      HYPRE_ParCSRBiCGSTABSetMaxIter(krylov, opt.max_iter);
      HYPRE_ParCSRBiCGSTABSetTol(krylov, opt.rel_tol);
      HYPRE_ParCSRBiCGSTABSetLogging(krylov, 1);
      HYPRE_ParCSRBiCGSTABSetPrintLevel(krylov, opt.print_level);
      HYPRE_ParCSRBiCGSTABSetPrecond(krylov, pre_solve, pre_setup, pre);
      break;
  }
}

template <int D>
CompositePoisson<D>::CompositePoisson(const amr::Hierarchy<D>& h, double alpha, double beta, ScalarBc<D> bc,
                                      const CompositePoissonOptions& options, double time)
    : impl_(std::make_unique<Impl>()) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(alpha >= 0)) throw InputError("CompositePoisson: alpha must be >= 0, got " + std::to_string(alpha));
  if (!(beta > 0)) throw InputError("CompositePoisson: beta must be > 0, got " + std::to_string(beta));
  if (!(options.rel_tol > 0) || options.max_iter < 1 || options.gmres_restart < 1)
    throw InputError("CompositePoisson: rel_tol must be > 0, max_iter and gmres_restart >= 1");
  if (!(options.abs_tol >= 0)) throw InputError("CompositePoisson: abs_tol must be >= 0");
  if (!(options.jacobi_max_condition >= 1))
    throw InputError("CompositePoisson: jacobi_max_condition must be >= 1 (a condition number), got " +
                     std::to_string(options.jacobi_max_condition));
  if (options.sweeps < 1 || options.interp_max_elements < 0 || options.aggressive_levels < 0 ||
      options.strong_threshold >= 1)
    throw InputError(
        "CompositePoisson: sweeps must be >= 1, interp_max_elements and aggressive_levels >= 0, "
        "strong_threshold < 1 (or < 0 for the default), got sweeps = " +
        std::to_string(options.sweeps) +
        ", interp_max_elements = " + std::to_string(options.interp_max_elements) +
        ", aggressive_levels = " + std::to_string(options.aggressive_levels) +
        ", strong_threshold = " + std::to_string(options.strong_threshold));
  if (!bc) throw InputError("CompositePoisson: a boundary condition callback is required");
  if (!HypreSession::active()) throw Error("CompositePoisson: create a HypreSession (HYPRE_Init) first");
  Impl& s = *impl_;
  s.h = &h;
  s.alpha = alpha;
  s.beta = beta;
  s.bc = std::move(bc);
  s.opt = options;
  s.comm = h.comm();
  for (int l = 0; l < h.num_levels(); ++l) s.layout_ids.push_back(h.level(l).layout.id());
  // A nearly diagonal operator on one level takes the assembled matrix and the Jacobi iteration
  // (jacobi_iteration_max_ratio) instead of CellPoisson's diagonally scaled PCG: 3.2 against 6.1–6.9 ms
  // for the Helmholtz solves of a 256² IB step (docs/performance.md). The interior rows' ratio bounds
  // every row's: a Dirichlet face moves β/h² from the neighbours to the diagonal, a Neumann face drops it.
  double inv_h2 = 0;
  for (int d = 0; d < D; ++d) inv_h2 += 1.0 / (h.level(0).geom.dx(d) * h.level(0).geom.dx(d));
  const double off = 2 * std::abs(beta) * inv_h2;
  const bool jacobi_iteration_on_one_level =
      alpha > 0 && options.jacobi_iteration_max_ratio > 0 &&
      off / (alpha + off) <= options.jacobi_iteration_max_ratio &&
      (options.preconditioner == CompositePoissonOptions::Preconditioner::automatic ||
       options.preconditioner == CompositePoissonOptions::Preconditioner::jacobi);
  if (h.num_levels() == 1 && options.level_pfmg && !jacobi_iteration_on_one_level) {
    PoissonOptions o;
    o.rel_tol = options.rel_tol;
    o.max_iter = options.max_iter;
    o.print_level = options.print_level;
    o.jacobi_max_condition = options.level_jacobi_max_condition;
    o.preconditioner = options.preconditioner == CompositePoissonOptions::Preconditioner::boomeramg
                           ? PoissonOptions::Preconditioner::pfmg
                       : options.preconditioner == CompositePoissonOptions::Preconditioner::jacobi
                           ? PoissonOptions::Preconditioner::jacobi
                           : PoissonOptions::Preconditioner::automatic;
    s.level_solver = std::make_unique<CellPoisson<D>>(h.level(0), alpha, beta, s.bc, o, time);
    s.level_cells = h.level(0).num_cells();
    s.nglobal = s.level_cells;
    s.singular = s.level_solver->singular();
    s.jacobi = !s.level_solver->uses_pfmg();
    set_abs_tol(options.abs_tol);
    s.setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return;
  }
  s.number();
  s.build_ghost_stencils();
  s.assemble(time);
  s.setup_solver(time);
  set_abs_tol(options.abs_tol);
  s.setup_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <int D>
CompositePoisson<D>::~CompositePoisson() {
  Impl& s = *impl_;
  if (s.krylov) {
    switch (s.opt.krylov) {
      case CompositePoissonOptions::Krylov::gmres:
        HYPRE_ParCSRGMRESDestroy(s.krylov);
        break;
      case CompositePoissonOptions::Krylov::flexgmres:
        HYPRE_ParCSRFlexGMRESDestroy(s.krylov);
        break;
      case CompositePoissonOptions::Krylov::bicgstab:
        HYPRE_ParCSRBiCGSTABDestroy(s.krylov);
        break;
    }
  }
  if (s.amg) HYPRE_BoomerAMGDestroy(s.amg);
  if (s.vb) HYPRE_IJVectorDestroy(s.vb);
  if (s.vx) HYPRE_IJVectorDestroy(s.vx);
  if (s.vr) HYPRE_IJVectorDestroy(s.vr);
  s.op.reset();  // before its matrix
  if (s.A) HYPRE_IJMatrixDestroy(s.A);
}

template <int D>
SolveInfo CompositePoisson<D>::solve(const LevelFields<D>& phi, const LevelFields<D>& f, double time,
                                     int phi_comp, int f_comp) {
  Impl& s = *impl_;
  const amr::Hierarchy<D>& h = *s.h;
  bool same = static_cast<int>(s.layout_ids.size()) == h.num_levels();
  for (int l = 0; same && l < h.num_levels(); ++l) same = s.layout_ids[l] == h.level(l).layout.id();
  if (!same) throw Error(s.describe() + ": the hierarchy was regridded since the set-up; make a new solver");
  if (static_cast<int>(phi.size()) != h.num_levels() || static_cast<int>(f.size()) != h.num_levels())
    throw Error(s.describe() + ": phi and f must be given on every level of the hierarchy");
  if (s.level_solver) return s.level_solver->solve(*phi[0], *f[0], time, phi_comp, f_comp);

  const std::size_t n = s.vol.size();
  // Straight into the local parts of hypre's vectors (row r of this rank is entry r), row by row.
  double* const rhs = par_vector_data(s.parb);
  double* const guess = par_vector_data(s.parx);
  s.for_each_local_run([&](int l, int li, int, const IntVect<D>& i, int len, int row) {
    const amr::CellData<D>& fp = f[l]->patch(li);
    const amr::CellData<D>& pp = phi[l]->patch(li);
    const double* fr = fp.data() + fp.offset(i, f_comp);
    const double* pr = pp.data() + pp.offset(i, phi_comp);
    const double* v = s.vol.data() + row;
    for (int k = 0; k < len; ++k) {
      rhs[row + k] = v[k] * fr[k];
      guess[row + k] = pr[k];
    }
  });
  for (const auto& t : s.bterms) {
    const FaceBc fb = s.bc(t.axis, t.side, t.x, time);
    if (fb.type != t.type)
      throw Error(s.describe() + ": a boundary face changed type since the set-up; make a new solver");
    rhs[t.row] += t.coeff * fb.value;
  }
  if (s.singular) {
    // The rows are volume-scaled and the operator conservative, so the range is Σ rows = 0: remove
    // the volume-weighted mean of the right-hand side (a constant shift of f on every level).
    const double mean = s.comm.sum(amr::sum(rhs, n)) / s.comm.sum(amr::sum(s.vol.data(), n));
    for (std::size_t r = 0; r < n; ++r) rhs[r] -= mean * s.vol[r];
  }

  SolveInfo info;
  HYPRE_Int its = 0, code = 0;
  const double* norms = nullptr;
  const double bnorm = std::sqrt(s.comm.sum(amr::sum_squares(rhs, n)));
  bool done = false;
  if (s.jacobi_iteration) {
    // x ← x + D⁻¹(b − Ax) until ||b − Ax|| meets the Krylov solvers' criterion; the iterate returned
    // is the one whose residual was measured.
    const double target = std::max(s.opt.rel_tol * bnorm, s.opt.abs_tol * s.vol_norm);
    double* const x = par_vector_data(s.parx);
    double* const r = par_vector_data(s.parr);
    double last = HUGE_VAL;
    for (int k = 0;; ++k) {
      s.op->residual(rhs, x, r);
      const double rn = std::sqrt(s.comm.sum(amr::sum_squares(r, n)));
      info.rel_residual = bnorm > 0 ? rn / bnorm : rn;
      if (k > 0) info.history.push_back(info.rel_residual);
      if (rn <= target) {
        info.iterations = k;
        done = true;
        break;
      }
      if (k == s.opt.max_iter || !(rn < 0.9 * last)) {  // stalled: the Krylov solver from here
        info.iterations = k;
        break;
      }
      s.op->jacobi_update(r, x);
      last = rn;
    }
  }
  if (!done && !s.krylov_set_up) s.setup_krylov();
  if (!done) switch (s.opt.krylov) {
      case CompositePoissonOptions::Krylov::gmres:
        code = HYPRE_ParCSRGMRESSolve(s.krylov, s.parA, s.parb, s.parx);
        HYPRE_ParCSRGMRESGetNumIterations(s.krylov, &its);
        HYPRE_ParCSRGMRESGetFinalRelativeResidualNorm(s.krylov, &info.rel_residual);
        norms = reinterpret_cast<const hypre_GMRESData*>(s.krylov)->norms;
        break;
      case CompositePoissonOptions::Krylov::flexgmres:
        code = HYPRE_ParCSRFlexGMRESSolve(s.krylov, s.parA, s.parb, s.parx);
        HYPRE_ParCSRFlexGMRESGetNumIterations(s.krylov, &its);
        HYPRE_ParCSRFlexGMRESGetFinalRelativeResidualNorm(s.krylov, &info.rel_residual);
        norms = reinterpret_cast<const hypre_FlexGMRESData*>(s.krylov)->norms;
        break;
      case CompositePoissonOptions::Krylov::bicgstab:
        code = HYPRE_ParCSRBiCGSTABSolve(s.krylov, s.parA, s.parb, s.parx);
        HYPRE_ParCSRBiCGSTABGetNumIterations(s.krylov, &its);
        HYPRE_ParCSRBiCGSTABGetFinalRelativeResidualNorm(s.krylov, &info.rel_residual);
        norms = reinterpret_cast<const hypre_BiCGSTABData*>(s.krylov)->norms;
        break;
    }
  if (!done) {
    info.iterations += its;
    if (norms)
      for (int k = 1; k <= its; ++k) info.history.push_back(bnorm > 0 ? norms[k] / bnorm : norms[k]);
  }
  if (code != 0) HYPRE_ClearAllErrors();
  const bool converged =
      info.rel_residual <= s.opt.rel_tol || info.rel_residual * bnorm <= s.opt.abs_tol * s.vol_norm;
  if (!converged) {
    std::ostringstream m;
    m << s.describe() << ": "
      << (s.opt.krylov == CompositePoissonOptions::Krylov::gmres       ? "GMRES"
          : s.opt.krylov == CompositePoissonOptions::Krylov::flexgmres ? "FlexGMRES"
                                                                       : "BiCGSTAB")
      << (s.jacobi ? "+diagonal scaling"
          : s.fac  ? "+FAC"
                   : "+BoomerAMG")
      << " did not reach the relative residual " << s.opt.rel_tol << " in " << its
      << " iterations (max_iter = " << s.opt.max_iter
      << "): final ||b - A phi|| / ||b|| = " << info.rel_residual << " (abs_tol " << s.opt.abs_tol
      << " per cell); history:";
    for (std::size_t k = 0; k < info.history.size(); ++k) m << ' ' << k + 1 << ':' << info.history[k];
    m << ". Raise max_iter or loosen rel_tol, or check the problem is well posed.";
    throw Error(m.str());
  }

  const double* const sol = par_vector_data(s.parx);
  double shift = 0;
  if (s.singular) {
    double sv = 0, sw = 0;
    for (std::size_t r = 0; r < n; ++r) {
      sv += s.vol[r] * sol[r];
      sw += s.vol[r];
    }
    shift = s.comm.sum(sv) / s.comm.sum(sw);
  }
  s.for_each_local_run([&](int l, int li, int, const IntVect<D>& i, int len, int row) {
    amr::CellData<D>& pp = phi[l]->patch(li);
    double* pr = pp.data() + pp.offset(i, phi_comp);
    for (int k = 0; k < len; ++k) pr[k] = sol[row + k] - shift;
  });
  for (int l = h.finest_level(); l > 0; --l)
    amr::average_down(*phi[l], h.level(l), *phi[l - 1], h.level(l - 1), phi_comp, 1);
  return info;
}

template <int D>
void CompositePoisson<D>::apply(const LevelFields<D>& phi, const LevelFields<D>& r, double time, int phi_comp,
                                int r_comp) const {
  const Impl& s = *impl_;
  composite_laplacian<D>(*s.h, phi, phi_comp, r, r_comp, s.bc, time);
  for (int l = 0; l < s.h->num_levels(); ++l)
    axpby(s.alpha, *phi[l], phi_comp, -s.beta, *r[l], r_comp, *r[l], r_comp, 1);
}

template <int D>
void CompositePoisson<D>::set_abs_tol(double abs_tol) {
  Impl& s = *impl_;
  if (!(abs_tol >= 0)) throw InputError("CompositePoisson::set_abs_tol: abs_tol must be >= 0");
  s.opt.abs_tol = abs_tol;
  if (s.level_solver) {
    // ||b − Aφ||₂ of the unscaled rows ≤ abs_tol √N: a residual of abs_tol per cell, as below.
    s.level_solver->set_abs_tol(abs_tol * std::sqrt(static_cast<double>(s.level_cells)));
    return;
  }
  const double a = abs_tol * s.vol_norm;  // on the volume-scaled residual hypre sees
  switch (s.opt.krylov) {
    case CompositePoissonOptions::Krylov::gmres:
      HYPRE_ParCSRGMRESSetAbsoluteTol(s.krylov, a);
      break;
    case CompositePoissonOptions::Krylov::flexgmres:
      HYPRE_ParCSRFlexGMRESSetAbsoluteTol(s.krylov, a);
      break;
    case CompositePoissonOptions::Krylov::bicgstab:
      HYPRE_ParCSRBiCGSTABSetAbsoluteTol(s.krylov, a);
      break;
  }
}

template <int D>
bool CompositePoisson<D>::singular() const {
  return impl_->singular;
}
template <int D>
bool CompositePoisson<D>::uses_jacobi() const {
  return impl_->jacobi;
}
template <int D>
bool CompositePoisson<D>::uses_jacobi_iteration() const {
  return impl_->jacobi_iteration;
}
template <int D>
bool CompositePoisson<D>::uses_level_solver() const {
  return impl_->level_solver != nullptr;
}
template <int D>
std::int64_t CompositePoisson<D>::num_unknowns() const {
  return impl_->nglobal;
}
template <int D>
double CompositePoisson<D>::setup_seconds() const {
  return impl_->setup_s;
}

template class CompositePoisson<2>;
template class CompositePoisson<3>;

}  // namespace valveflow::fluid
