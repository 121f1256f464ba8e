#include "fluid/CellPoisson.h"

#include <HYPRE_struct_ls.h>
#include <_hypre_struct_ls.h>  // hypre_StructKrylov*: the PCG's vector functions besides the inner product
#include <_hypre_struct_mv.h>
#include <krylov.h>  // hypre_PCGData: the per-iteration residual norms that hypre logs
#include <mpi.h>

#include <cmath>
#include <sstream>

#include "amr/BoxList.h"
#include "amr/BoxSearch.h"
#include "amr/Error.h"
#include "amr/Loop.h"
#include "amr/Reduce.h"
#include "fluid/Hypre.h"
#include "fluid/Operators.h"

namespace valveflow::fluid {

namespace {

// Stencil entry of the neighbour across face (d, side); entry 0 is the cell itself.
constexpr int neighbour_entry(int d, int side) { return 1 + 2 * d + side; }

template <int D>
std::array<HYPRE_Int, D> hypre_index(const amr::IntVect<D>& i) {
  std::array<HYPRE_Int, D> a;
  for (int d = 0; d < D; ++d) a[d] = i[d];
  return a;
}

// Position of cell i in the x-fastest ordering of box (hypre's box value order).
template <int D>
std::size_t linear_index(const amr::Box<D>& box, const amr::IntVect<D>& i) {
  std::size_t k = 0;
  for (int d = D - 1; d >= 0; --d) k = k * box.size(d) + (i[d] - box.lo[d]);
  return k;
}

// ⟨x, y⟩ over the boxes of a Struct vector (their cells, not the ghosts), box by box and row by row
// in the lanes of amr/Reduce.h, then over the ranks. hypre's hypre_StructInnerProd sums in one chain
// of adds, each waiting for the last; in lanes the uniform 256² step went from 0.43 to 0.36 µs per
// cell (docs/performance.md, eleventh session).
HYPRE_Real struct_inner_prod(void* xv, void* yv) {
  auto* x = static_cast<hypre_StructVector*>(xv);
  auto* y = static_cast<hypre_StructVector*>(yv);
  const hypre_BoxArray* boxes = hypre_StructGridBoxes(hypre_StructVectorGrid(x));
  const int ndim = hypre_StructVectorNDim(x);
  amr::LaneSum s;
  for (int b = 0; b < hypre_BoxArraySize(boxes); ++b) {
    const hypre_Box* box = hypre_BoxArrayBox(boxes, b);
    const hypre_Box* xd = hypre_StructVectorBox(x, b);
    const hypre_Box* yd = hypre_StructVectorBox(y, b);
    const double* xp = hypre_StructVectorBoxData(x, b);
    const double* yp = hypre_StructVectorBoxData(y, b);
    // The cell (i, j, k) of the box at (i − lo0) + n0 ((j − lo1) + n1 (k − lo2)) in each data box.
    const auto at = [&](const hypre_Box* d, int j, int k) {
      std::ptrdiff_t o = hypre_BoxIMin(box)[0] - hypre_BoxIMin(d)[0];
      std::ptrdiff_t row = j - hypre_BoxIMin(d)[1];
      if (ndim == 3) row += static_cast<std::ptrdiff_t>(hypre_BoxSizeD(d, 1)) * (k - hypre_BoxIMin(d)[2]);
      return o + static_cast<std::ptrdiff_t>(hypre_BoxSizeD(d, 0)) * row;
    };
    const int n = hypre_BoxSizeD(box, 0);
    const int k0 = ndim == 3 ? hypre_BoxIMin(box)[2] : 0, k1 = ndim == 3 ? hypre_BoxIMax(box)[2] : 0;
    for (int k = k0; k <= k1; ++k)
      for (int j = hypre_BoxIMin(box)[1]; j <= hypre_BoxIMax(box)[1]; ++j)
        s.add_products(xp + at(xd, j, k), yp + at(yd, j, k), static_cast<std::size_t>(n));
  }
  double local = s.total(), total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_DOUBLE, MPI_SUM, hypre_StructVectorComm(x));
  return total;
}

// HYPRE_StructPCGCreate's solver with struct_inner_prod for hypre's inner product: the HYPRE_StructPCG*
// functions take it as they take theirs (they forward to the generic PCG).
HYPRE_StructSolver create_struct_pcg() {
  hypre_PCGFunctions* f = hypre_PCGFunctionsCreate(
      hypre_StructKrylovCAlloc, hypre_StructKrylovFree, hypre_StructKrylovCommInfo,
      hypre_StructKrylovCreateVector, hypre_StructKrylovDestroyVector, hypre_StructKrylovMatvecCreate,
      hypre_StructKrylovMatvec, hypre_StructKrylovMatvecDestroy, struct_inner_prod,
      hypre_StructKrylovCopyVector, hypre_StructKrylovClearVector, hypre_StructKrylovScaleVector,
      hypre_StructKrylovAxpy, hypre_StructKrylovIdentitySetup, hypre_StructKrylovIdentity);
  return reinterpret_cast<HYPRE_StructSolver>(hypre_PCGCreate(f));
}

}  // namespace

template <int D>
struct CellPoisson<D>::Impl {
  amr::Level<D> level;
  double alpha;
  double beta;
  ScalarBc<D> bc;
  PoissonOptions opt;
  bool singular = false;
  bool use_pfmg = true;
  // Type of every boundary face of every local box, in for_each_boundary_face order, as set up.
  std::vector<std::vector<BcType>> face_types;

  HYPRE_StructGrid grid = nullptr;
  HYPRE_StructStencil stencil = nullptr;
  HYPRE_StructMatrix A = nullptr;
  HYPRE_StructVector b = nullptr;
  HYPRE_StructVector x = nullptr;
  HYPRE_StructSolver pcg = nullptr;
  HYPRE_StructSolver pfmg = nullptr;

  // Scratch fields on the level's layout: right-hand side and solution (no ghosts, so their patches
  // are hypre's box value arrays), φ with one ghost layer for apply(), and a residual.
  mutable amr::LevelData<D> rhs, sol, work, tmp;

  Impl(const amr::Level<D>& lev, double a, double bt, ScalarBc<D> bcond, const PoissonOptions& o,
       double time);
  ~Impl();
  void check_field(const amr::LevelData<D>& u, int comp, const char* what) const;
  double assemble_rhs(const amr::LevelData<D>& f, int fc, double time, amr::LevelData<D>& out) const;
  void apply(const amr::LevelData<D>& phi, int pc, amr::LevelData<D>& r, int rc, double time) const;
  // Component c of u into hypre's v through the staging field `stage` (rhs or sol), and back.
  void to_hypre(const amr::LevelData<D>& u, int c, amr::LevelData<D>& stage, HYPRE_StructVector v) const;
  void from_hypre(HYPRE_StructVector v, amr::LevelData<D>& stage, amr::LevelData<D>& u, int c) const;
  std::string describe() const;
};

template <int D>
void CellPoisson<D>::Impl::to_hypre(const amr::LevelData<D>& u, int c, amr::LevelData<D>& stage,
                                    HYPRE_StructVector v) const {
  for (int li = 0; li < u.num_local(); ++li) {
    auto& p = stage.patch(li);
    p.copy_from(u.patch(li), p.box(), c, 0, 1);
    auto lo = hypre_index(p.box().lo), hi = hypre_index(p.box().hi);
    hypre_check(HYPRE_StructVectorSetBoxValues(v, lo.data(), hi.data(), p.data()),
                "HYPRE_StructVectorSetBoxValues");
  }
  hypre_check(HYPRE_StructVectorAssemble(v), "HYPRE_StructVectorAssemble");
}

template <int D>
void CellPoisson<D>::Impl::from_hypre(HYPRE_StructVector v, amr::LevelData<D>& stage, amr::LevelData<D>& u,
                                      int c) const {
  for (int li = 0; li < u.num_local(); ++li) {
    auto& p = stage.patch(li);
    auto lo = hypre_index(p.box().lo), hi = hypre_index(p.box().hi);
    hypre_check(HYPRE_StructVectorGetBoxValues(v, lo.data(), hi.data(), p.data()),
                "HYPRE_StructVectorGetBoxValues");
    u.patch(li).copy_from(p, p.box(), 0, c, 1);
  }
}

template <int D>
std::string CellPoisson<D>::Impl::describe() const {
  std::ostringstream s;
  s << "CellPoisson<" << D << "> (" << level.num_cells() << " cells in " << level.size()
    << " boxes, alpha = " << alpha << ", beta = " << beta << (singular ? ", singular" : "") << ")";
  return s.str();
}

template <int D>
CellPoisson<D>::Impl::Impl(const amr::Level<D>& lev, double a, double bt, ScalarBc<D> bcond,
                           const PoissonOptions& o, double time)
    : level(lev), alpha(a), beta(bt), bc(std::move(bcond)), opt(o) {
  if (!(alpha >= 0) || !(beta > 0))
    throw InputError("CellPoisson: need alpha >= 0 and beta > 0 for (alpha I - beta L), got alpha = " +
                     std::to_string(alpha) + ", beta = " + std::to_string(beta));
  if (!(opt.rel_tol > 0 && opt.rel_tol < 1))
    throw InputError("CellPoisson: rel_tol must lie in (0, 1), got " + std::to_string(opt.rel_tol));
  if (opt.max_iter < 1) throw InputError("CellPoisson: max_iter must be at least 1");
  if (opt.coarse_fine_ratio < 0 || opt.coarse_fine_ratio == 1)
    throw InputError("CellPoisson: coarse_fine_ratio must be 0 or a refinement ratio of at least 2, got " +
                     std::to_string(opt.coarse_fine_ratio));
  if (opt.relax_type < 0 || opt.relax_type > 2)
    throw InputError(
        "CellPoisson: PFMG relax_type must be 0, 1 or 2 (symmetric smoothers, as CG needs), got " +
        std::to_string(opt.relax_type));
  if (!bc && !level.geom.any_periodic())
    throw InputError("CellPoisson: a boundary condition is needed on the non-periodic sides");
  if (!HypreSession::active())
    throw Error("CellPoisson: hypre is not initialized; create a fluid::HypreSession");

  const MPI_Comm comm = level.comm.get();
  const auto& geom = level.geom;
  const int me = level.comm.rank();

  // Grid: the level's boxes owned here, merged where they tile a larger box (the values below are
  // still set box by box, each a part of a grid box); periodic axes wrap with the domain's length.
  // Every box is a unit of hypre's loops and of its ghost exchange: a 256² level in boxes of 64² took
  // 1.3–1.6× the PFMG time of one box (docs/performance.md, "One hypre box per rectangle of boxes").
  hypre_check(HYPRE_StructGridCreate(comm, D, &grid), "HYPRE_StructGridCreate");
  {
    amr::BoxList<D> mine;
    for (int bi = 0; bi < level.size(); ++bi)
      if (level.owners[bi] == me) mine.push_back(level.layout[bi]);
    for (const amr::Box<D>& box : amr::simplify(std::move(mine))) {
      auto lo = hypre_index(box.lo), hi = hypre_index(box.hi);
      hypre_check(HYPRE_StructGridSetExtents(grid, lo.data(), hi.data()), "HYPRE_StructGridSetExtents");
    }
  }
  std::array<HYPRE_Int, D> period{};
  for (int d = 0; d < D; ++d) period[d] = geom.periodic[d] ? geom.domain.size(d) : 0;
  hypre_check(HYPRE_StructGridSetPeriodic(grid, period.data()), "HYPRE_StructGridSetPeriodic");
  hypre_check(HYPRE_StructGridAssemble(grid), "HYPRE_StructGridAssemble");

  constexpr int nent = 2 * D + 1;
  hypre_check(HYPRE_StructStencilCreate(D, nent, &stencil), "HYPRE_StructStencilCreate");
  {
    std::array<HYPRE_Int, D> off{};
    HYPRE_StructStencilSetElement(stencil, 0, off.data());
    for (int d = 0; d < D; ++d)
      for (int side = 0; side < 2; ++side) {
        off.fill(0);
        off[d] = side == 0 ? -1 : 1;
        HYPRE_StructStencilSetElement(stencil, neighbour_entry(d, side), off.data());
      }
  }

  // Matrix: α + β Σ 2/h² on the diagonal, −β/h² to each neighbour. A boundary face drops its
  // neighbour and changes the diagonal: Dirichlet ghost 2g − φ adds β/h², Neumann ghost φ + hg
  // removes β/h²; only the diagonal changes, so the matrix stays symmetric.
  hypre_check(HYPRE_StructMatrixCreate(comm, grid, stencil, &A), "HYPRE_StructMatrixCreate");
  hypre_check(HYPRE_StructMatrixInitialize(A), "HYPRE_StructMatrixInitialize");
  std::array<double, D> off_diag;
  double diag = alpha;
  for (int d = 0; d < D; ++d) {
    off_diag[d] = -beta / (geom.dx(d) * geom.dx(d));
    diag -= 2 * off_diag[d];
  }
  std::array<HYPRE_Int, nent> entries;
  for (int e = 0; e < nent; ++e) entries[e] = e;
  bool has_dirichlet = false;
  std::vector<double> vals;
  const bool partial = level.num_cells() < geom.domain.num_cells();
  const amr::BoxSearch<D> search(partial ? level.layout.boxes() : amr::BoxList<D>{});
  for (int bi = 0; bi < level.size(); ++bi) {
    if (level.owners[bi] != me) continue;
    const amr::Box<D>& box = level.layout[bi];
    vals.resize(static_cast<std::size_t>(box.num_cells()) * nent);
    for (std::size_t k = 0; k < static_cast<std::size_t>(box.num_cells()); ++k) {
      vals[k * nent] = diag;
      for (int d = 0; d < D; ++d)
        vals[k * nent + neighbour_entry(d, 0)] = vals[k * nent + neighbour_entry(d, 1)] = off_diag[d];
    }
    // A level that does not cover the domain: no coupling to a cell beyond its boxes (hypre's
    // structured multigrid needs those entries zero); there a ghost of zero, or with
    // coarse_fine_ratio the composite operator's coarse–fine ghost w1 φ_i + w2 φ_{i−n}, moved onto the
    // cell's diagonal and its other neighbour along the axis.
    const int R = opt.coarse_fine_ratio;
    const double w1 = R > 0 ? 2.0 * (R - 1) / (R + 1) : 0.0, w2 = R > 0 ? -(R - 1.0) / (R + 3) : 0.0;
    if (partial)
      for (int d = 0; d < D; ++d)
        for (int side = 0; side < 2; ++side) {
          amr::Box<D> layer = box;
          layer.lo[d] = layer.hi[d] = side == 0 ? box.lo[d] - 1 : box.hi[d] + 1;
          amr::for_each_cell(layer, [&](const amr::IntVect<D>& n) {
            amr::IntVect<D> p = n;
            for (int e = 0; e < D; ++e) {
              const int lo = geom.domain.lo[e], len = geom.domain.size(e);
              if (geom.periodic[e]) p[e] = lo + ((p[e] - lo) % len + len) % len;
            }
            if (!geom.domain.contains(p)) return;  // a physical side: the boundary condition below
            if (search.find(p) >= 0) return;
            amr::IntVect<D> in = n;
            in[d] += side == 0 ? 1 : -1;
            const std::size_t k = linear_index(box, in) * nent;
            vals[k + neighbour_entry(d, side)] = 0.0;
            if (R == 0) return;
            vals[k] += off_diag[d] * w1;
            amr::IntVect<D> in2 = in;
            in2[d] += side == 0 ? 1 : -1;
            if (box.contains(in2)) vals[k + neighbour_entry(d, 1 - side)] += off_diag[d] * w2;
          });
        }
    auto& types = face_types.emplace_back();
    for_each_boundary_face(box, geom, [&](int d, int side, const amr::IntVect<D>& i) {
      const BcType t = bc(d, side, face_center(geom, i, d, side), time).type;
      types.push_back(t);
      has_dirichlet |= t == BcType::dirichlet;
      const std::size_t k = linear_index(box, i) * nent;
      vals[k + neighbour_entry(d, side)] = 0.0;
      vals[k] += t == BcType::dirichlet ? -off_diag[d] : off_diag[d];
    });
    auto lo = hypre_index(box.lo), hi = hypre_index(box.hi);
    hypre_check(HYPRE_StructMatrixSetBoxValues(A, lo.data(), hi.data(), nent, entries.data(), vals.data()),
                "HYPRE_StructMatrixSetBoxValues");
  }
  hypre_check(HYPRE_StructMatrixAssemble(A), "HYPRE_StructMatrixAssemble");
  singular = alpha == 0 && !level.comm.any(has_dirichlet);

  for (HYPRE_StructVector* v : {&b, &x}) {
    hypre_check(HYPRE_StructVectorCreate(comm, grid, v), "HYPRE_StructVectorCreate");
    hypre_check(HYPRE_StructVectorInitialize(*v), "HYPRE_StructVectorInitialize");
    hypre_check(HYPRE_StructVectorAssemble(*v), "HYPRE_StructVectorAssemble");
  }

  // PCG on ||r||₂ / ||b||₂, preconditioned by one PFMG V-cycle from a zero guess.
  pcg = create_struct_pcg();
  HYPRE_StructPCGSetTol(pcg, opt.rel_tol);
  HYPRE_StructPCGSetAbsoluteTol(pcg, opt.abs_tol);
  HYPRE_StructPCGSetMaxIter(pcg, opt.max_iter);
  HYPRE_StructPCGSetTwoNorm(pcg, 1);
  HYPRE_StructPCGSetRelChange(pcg, 0);
  HYPRE_StructPCGSetLogging(pcg, 1);
  HYPRE_StructPCGSetPrintLevel(pcg, opt.print_level);
  // Eigenvalues lie in [α, α + 4β Σ 1/h²] (Gershgorin; a Dirichlet face moves β/h² from the
  // neighbour to the diagonal, a Neumann face removes it), whence the bound on κ.
  double inv_h2 = 0;
  for (int d = 0; d < D; ++d) inv_h2 += 1.0 / (geom.dx(d) * geom.dx(d));
  const double kappa = alpha > 0 ? 1 + 4 * beta * inv_h2 / alpha : HUGE_VAL;
  using Pre = PoissonOptions::Preconditioner;
  use_pfmg = opt.preconditioner == Pre::pfmg ||
             (opt.preconditioner == Pre::automatic && !(kappa <= opt.jacobi_max_condition));
  if (use_pfmg) {
    hypre_check(HYPRE_StructPFMGCreate(comm, &pfmg), "HYPRE_StructPFMGCreate");
    HYPRE_StructPFMGSetMaxIter(pfmg, 1);
    HYPRE_StructPFMGSetTol(pfmg, 0.0);
    HYPRE_StructPFMGSetZeroGuess(pfmg);
    HYPRE_StructPFMGSetRelaxType(pfmg, opt.relax_type);
    HYPRE_StructPFMGSetNumPreRelax(pfmg, opt.num_pre_relax);
    HYPRE_StructPFMGSetNumPostRelax(pfmg, opt.num_post_relax);
    if (opt.pfmg_max_levels > 0) HYPRE_StructPFMGSetMaxLevels(pfmg, opt.pfmg_max_levels);
    HYPRE_StructPCGSetPrecond(pcg, HYPRE_StructPFMGSolve, HYPRE_StructPFMGSetup, pfmg);
  } else {
    HYPRE_StructPCGSetPrecond(pcg, HYPRE_StructDiagScale, HYPRE_StructDiagScaleSetup, nullptr);
  }
  hypre_check(HYPRE_StructPCGSetup(pcg, A, b, x), "HYPRE_StructPCGSetup");

  rhs.define(level.layout, level.owners, 1, 0, level.comm);
  sol.define(level.layout, level.owners, 1, 0, level.comm);
  work.define(level.layout, level.owners, 1, 1, level.comm);
  tmp.define(level.layout, level.owners, 1, 0, level.comm);
}

template <int D>
CellPoisson<D>::Impl::~Impl() {
  if (pcg) HYPRE_StructPCGDestroy(pcg);
  if (pfmg) HYPRE_StructPFMGDestroy(pfmg);
  if (x) HYPRE_StructVectorDestroy(x);
  if (b) HYPRE_StructVectorDestroy(b);
  if (A) HYPRE_StructMatrixDestroy(A);
  if (stencil) HYPRE_StructStencilDestroy(stencil);
  if (grid) HYPRE_StructGridDestroy(grid);
}

template <int D>
void CellPoisson<D>::Impl::check_field(const amr::LevelData<D>& u, int comp, const char* what) const {
  if (!u.layout().same_boxes(level.layout) || u.owners() != level.owners)
    throw Error(describe() + ": field `" + what +
                "` lives on another layout or owners than the level the solver was set up for; "
                "make a new solver after a regrid");
  if (comp < 0 || comp >= u.ncomp())
    throw Error(describe() + ": component " + std::to_string(comp) + " of `" + what + "` out of range [0, " +
                std::to_string(u.ncomp()) + ")");
}

// out = f + boundary data moved to the right-hand side (Dirichlet 2βg/h², Neumann βg/h), minus its
// mean m in the singular case; returns m.
template <int D>
double CellPoisson<D>::Impl::assemble_rhs(const amr::LevelData<D>& f, int fc, double time,
                                          amr::LevelData<D>& out) const {
  const auto& geom = level.geom;
  for (int li = 0; li < out.num_local(); ++li) {
    auto& o = out.patch(li);
    o.copy_from(f.patch(li), o.box(), fc, 0, 1);
    const auto& types = face_types[li];
    std::size_t k = 0;
    for_each_boundary_face(o.box(), geom, [&](int d, int side, const amr::IntVect<D>& i) {
      const FaceBc fb = bc(d, side, face_center(geom, i, d, side), time);
      if (fb.type != types[k++])
        throw Error(describe() + ": the boundary condition at the face on side " + std::to_string(side) +
                    " of axis " + std::to_string(d) + " changed type since the set-up; make a new solver");
      const double h = geom.dx(d);
      o(i) += fb.type == BcType::dirichlet ? 2 * beta * fb.value / (h * h) : beta * fb.value / h;
    });
  }
  if (!singular) return 0.0;
  const double m = out.sum(0) / static_cast<double>(level.num_cells());
  for (int li = 0; li < out.num_local(); ++li) {
    auto& o = out.patch(li);
    amr::for_each_cell(o.box(), [&](const amr::IntVect<D>& i) { o(i) -= m; });
  }
  return m;
}

template <int D>
void CellPoisson<D>::Impl::apply(const amr::LevelData<D>& phi, int pc, amr::LevelData<D>& r, int rc,
                                 double time) const {
  check_field(phi, pc, "phi");
  check_field(r, rc, "r");
  const auto& geom = level.geom;
  for (int li = 0; li < work.num_local(); ++li)
    work.patch(li).copy_from(phi.patch(li), work.patch(li).box(), pc, 0, 1);
  work.fill_boundary(geom);
  for (int li = 0; li < work.num_local(); ++li) fill_bc_ghosts(work.patch(li), 0, geom, bc, time);
  laplacian(work, 0, r, rc, 1, level);
  axpby(alpha, work, 0, -beta, r, rc, r, rc, 1);
}

template <int D>
void CellPoisson<D>::vcycle(const amr::LevelData<D>& r, amr::LevelData<D>& e) const {
  const Impl& s = *impl_;
  if (!s.pfmg) throw Error(s.describe() + ": vcycle needs the PFMG preconditioner");
  s.check_field(r, 0, "r");
  s.check_field(e, 0, "e");
  s.to_hypre(r, 0, s.rhs, s.b);
  HYPRE_StructPFMGSolve(s.pfmg, s.A, s.b, s.x);  // one cycle (max_iter 1); "not converged" is expected
  HYPRE_ClearAllErrors();
  s.from_hypre(s.x, s.sol, e, 0);
}

template <int D>
void CellPoisson<D>::apply_matrix(const amr::LevelData<D>& phi, amr::LevelData<D>& r) const {
  const Impl& s = *impl_;
  s.check_field(phi, 0, "phi");
  s.check_field(r, 0, "r");
  s.to_hypre(phi, 0, s.sol, s.x);
  hypre_check(HYPRE_StructMatrixMatvec(1.0, s.A, s.x, 0.0, s.b), "HYPRE_StructMatrixMatvec");
  s.from_hypre(s.b, s.rhs, r, 0);
}

template <int D>
CellPoisson<D>::CellPoisson(const amr::Level<D>& level, double alpha, double beta, ScalarBc<D> bc,
                            const PoissonOptions& options, double time)
    : impl_(std::make_unique<Impl>(level, alpha, beta, std::move(bc), options, time)) {}

template <int D>
CellPoisson<D>::~CellPoisson() = default;

template <int D>
SolveInfo CellPoisson<D>::solve(amr::LevelData<D>& phi, const amr::LevelData<D>& f, double time, int phi_comp,
                                int f_comp) {
  Impl& s = *impl_;
  s.check_field(phi, phi_comp, "phi");
  s.check_field(f, f_comp, "f");
  s.assemble_rhs(f, f_comp, time, s.rhs);
  for (int li = 0; li < s.rhs.num_local(); ++li) {
    auto& p = s.sol.patch(li);
    p.copy_from(phi.patch(li), p.box(), phi_comp, 0, 1);
    auto lo = hypre_index(p.box().lo), hi = hypre_index(p.box().hi);
    hypre_check(HYPRE_StructVectorSetBoxValues(s.b, lo.data(), hi.data(), s.rhs.patch(li).data()),
                "HYPRE_StructVectorSetBoxValues");
    hypre_check(HYPRE_StructVectorSetBoxValues(s.x, lo.data(), hi.data(), p.data()),
                "HYPRE_StructVectorSetBoxValues");
  }
  hypre_check(HYPRE_StructVectorAssemble(s.b), "HYPRE_StructVectorAssemble");
  hypre_check(HYPRE_StructVectorAssemble(s.x), "HYPRE_StructVectorAssemble");

  const int code = HYPRE_StructPCGSolve(s.pcg, s.A, s.b, s.x);
  SolveInfo info;
  HYPRE_Int its = 0;
  HYPRE_StructPCGGetNumIterations(s.pcg, &its);
  HYPRE_StructPCGGetFinalRelativeResidualNorm(s.pcg, &info.rel_residual);
  info.iterations = its;
  if (const auto* data = reinterpret_cast<const hypre_PCGData*>(s.pcg); data->rel_norms)
    info.history.assign(data->rel_norms + 1, data->rel_norms + 1 + its);
  if (code != 0) HYPRE_ClearAllErrors();
  // hypre's relative residual is global, so every rank takes the same branch (the sum is collective).
  double abs_residual = 0;
  if (!(info.rel_residual <= s.opt.rel_tol)) {
    abs_residual = info.rel_residual * std::sqrt(s.rhs.sum_squares(0));
  }
  if (!(info.rel_residual <= s.opt.rel_tol) && !(abs_residual <= s.opt.abs_tol)) {
    std::ostringstream m;
    m << s.describe() << ": PCG+PFMG did not reach the relative residual " << s.opt.rel_tol << " in "
      << info.iterations << " iterations (max_iter = " << s.opt.max_iter
      << "): final relative residual ||b - A phi|| / ||b|| = " << info.rel_residual << " (absolute "
      << abs_residual << ", abs_tol " << s.opt.abs_tol << "); history:";
    for (std::size_t k = 0; k < info.history.size(); ++k) m << ' ' << k + 1 << ':' << info.history[k];
    m << ". Raise max_iter or loosen rel_tol, or check the problem is well posed (a singular problem "
         "needs all-Neumann/periodic sides and alpha = 0).";
    throw Error(m.str());
  }

  for (int li = 0; li < s.sol.num_local(); ++li) {
    auto& p = s.sol.patch(li);
    auto lo = hypre_index(p.box().lo), hi = hypre_index(p.box().hi);
    hypre_check(HYPRE_StructVectorGetBoxValues(s.x, lo.data(), hi.data(), p.data()),
                "HYPRE_StructVectorGetBoxValues");
  }
  // The singular problem fixes the free constant by zero mean.
  const double mean = s.singular ? s.sol.sum(0) / static_cast<double>(s.level.num_cells()) : 0.0;
  for (int li = 0; li < s.sol.num_local(); ++li) {
    auto& p = s.sol.patch(li);
    auto& q = phi.patch(li);
    amr::for_each_cell(p.box(), [&](const amr::IntVect<D>& i) { q(i, phi_comp) = p(i) - mean; });
  }
  return info;
}

template <int D>
void CellPoisson<D>::apply(const amr::LevelData<D>& phi, amr::LevelData<D>& r, double time, int phi_comp,
                           int r_comp) const {
  impl_->apply(phi, phi_comp, r, r_comp, time);
}

// With apply(φ) = Aφ − c (c: boundary data) and b = f + c − m: b − Aφ = f − m − apply(φ).
template <int D>
double CellPoisson<D>::relative_residual(const amr::LevelData<D>& phi, const amr::LevelData<D>& f,
                                         double time, int phi_comp, int f_comp) const {
  const Impl& s = *impl_;
  s.check_field(f, f_comp, "f");
  const double m = s.assemble_rhs(f, f_comp, time, s.rhs);
  s.apply(phi, phi_comp, s.tmp, 0, time);
  for (int li = 0; li < s.tmp.num_local(); ++li) {
    auto& r = s.tmp.patch(li);
    const auto& fp = f.patch(li);
    amr::for_each_cell(r.box(), [&](const amr::IntVect<D>& i) { r(i) = fp(i, f_comp) - m - r(i); });
  }
  const double rr = s.tmp.sum_squares(0), bb = s.rhs.sum_squares(0);
  return bb > 0 ? std::sqrt(rr / bb) : std::sqrt(rr);
}

template <int D>
void CellPoisson<D>::set_abs_tol(double abs_tol) {
  impl_->opt.abs_tol = abs_tol;
  HYPRE_StructPCGSetAbsoluteTol(impl_->pcg, abs_tol);
}

template <int D>
bool CellPoisson<D>::singular() const {
  return impl_->singular;
}
template <int D>
bool CellPoisson<D>::uses_pfmg() const {
  return impl_->use_pfmg;
}
template <int D>
const amr::Level<D>& CellPoisson<D>::level() const {
  return impl_->level;
}
template <int D>
double CellPoisson<D>::alpha() const {
  return impl_->alpha;
}
template <int D>
double CellPoisson<D>::beta() const {
  return impl_->beta;
}

template class CellPoisson<2>;
template class CellPoisson<3>;

}  // namespace valveflow::fluid
