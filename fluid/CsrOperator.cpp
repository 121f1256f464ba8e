#include "fluid/CsrOperator.h"

#include <_hypre_parcsr_ls.h>
#include <_hypre_parcsr_mv.h>
#include <krylov.h>
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <type_traits>
#include <utility>

#include "amr/Error.h"
#include "amr/Reduce.h"
#include "fluid/Hypre.h"

namespace valveflow::fluid {

namespace {

// The live operators by the address of their matrix, for the Krylov solvers' MatvecCreate(A, x).
struct Registry {
  std::mutex mutex;
  std::map<const void*, const CsrOperator*> ops;
};
Registry& registry() {
  static Registry r;
  return r;
}

void* matvec_create(void* A, void* /*x*/) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  const auto it = r.ops.find(A);
  return it == r.ops.end() ? nullptr : const_cast<CsrOperator*>(it->second);
}

HYPRE_Int matvec(void* data, HYPRE_Complex alpha, void* A, void* x, HYPRE_Complex beta, void* y) {
  if (!data) return hypre_ParKrylovMatvec(data, alpha, A, x, beta, y);
  static_cast<const CsrOperator*>(data)->apply(alpha, par_vector_data(x), beta, par_vector_data(y));
  return 0;
}

HYPRE_Int matvec_destroy(void*) { return 0; }

// ⟨x, y⟩ of hypre's Krylov solvers: the local sum in the eight lanes of amr/Reduce.h, then the sum over
// the vector's ranks. hypre's own (hypre_SeqVectorInnerProdHost) is one chain of adds, each waiting for
// the last: 12.5 % of a 2D 3-level hierarchy step's samples, the largest single cost, in the
// Helmholtz solves' BiCGSTAB (five inner products per iteration) and GMRES's orthogonalisation.
HYPRE_Real inner_prod(void* x, void* y) {
  auto* px = static_cast<hypre_ParVector*>(x);
  const hypre_Vector* lx = hypre_ParVectorLocalVector(px);
  const hypre_Vector* ly = hypre_ParVectorLocalVector(static_cast<hypre_ParVector*>(y));
  const std::size_t n = static_cast<std::size_t>(hypre_VectorSize(lx)) * hypre_VectorNumVectors(lx);
  double local = amr::dot(hypre_VectorData(lx), hypre_VectorData(ly), n), total = 0;
  MPI_Allreduce(&local, &total, 1, MPI_DOUBLE, MPI_SUM, hypre_ParVectorComm(px));
  return total;
}

}  // namespace

CsrOperator::CsrOperator(HYPRE_ParCSRMatrix A) : A_(A) {
  auto* M = reinterpret_cast<hypre_ParCSRMatrix*>(A);
  const hypre_CSRMatrix* d = hypre_ParCSRMatrixDiag(M);
  const hypre_CSRMatrix* o = hypre_ParCSRMatrixOffd(M);
  n_ = static_cast<int>(hypre_CSRMatrixNumRows(d));
  const auto copy = [&](const hypre_CSRMatrix* m, std::vector<int>& I, std::vector<int>& J,
                        std::vector<double>& V) {
    const HYPRE_Int* mi = hypre_CSRMatrixI(m);
    const HYPRE_Int* mj = hypre_CSRMatrixJ(m);
    const HYPRE_Complex* mv = hypre_CSRMatrixData(m);
    I.assign(n_ + 1, 0);
    if (!mi) return;  // an empty off-diagonal block
    for (int r = 0; r <= n_; ++r) I[r] = static_cast<int>(mi[r]);
    J.assign(mj, mj + I[n_]);
    V.assign(mv, mv + I[n_]);
  };
  di_ = hypre_CSRMatrixI(d);
  dj_ = hypre_CSRMatrixJ(d);
  dv_ = hypre_CSRMatrixData(d);
  copy(o, oi_, oj_, ov_);
  inv_diag_.assign(n_, 0.0);
  diag_.assign(n_, 0.0);
  for (int r = 0; r < n_; ++r) {
    double diag = 0, off = 0;
    for (int k = di_[r]; k < di_[r + 1]; ++k) (dj_[k] == r ? diag : off) += std::abs(dv_[k]);
    for (int k = oi_[r]; k < oi_[r + 1]; ++k) off += std::abs(ov_[k]);
    for (int k = di_[r]; k < di_[r + 1]; ++k)
      if (dj_[k] == r) inv_diag_[r] = 1.0 / dv_[k], diag_[r] = dv_[k];
    max_ratio_ = std::max(max_ratio_, diag > 0 ? off / diag : HUGE_VAL);
  }
  find_runs();
  const int ncols_offd = static_cast<int>(hypre_CSRMatrixNumCols(o));
  if (ncols_offd > 0) {
    if (!hypre_ParCSRMatrixCommPkg(M)) hypre_MatvecCommPkgCreate(M);
    const hypre_ParCSRCommPkg* pkg = hypre_ParCSRMatrixCommPkg(M);
    send_.resize(hypre_ParCSRCommPkgSendMapStart(pkg, hypre_ParCSRCommPkgNumSends(pkg)));
    xo_.resize(ncols_offd);
  }
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.ops[A_] = this;
}

void CsrOperator::find_runs() {
  // The stencil of row r, if it is one: k symmetric pairs of offsets ±s_j (s_1 < s_2 < s_3) with equal
  // coefficients around the diagonal, and no off-rank column.
  const auto stencil = [&](int r, Run& w) {
    const int m = di_[r + 1] - di_[r];
    if (oi_[r + 1] != oi_[r] || (m != 5 && m != 7)) return false;
    w.k = (m - 1) / 2;
    std::pair<int, double> e[7];
    for (int q = 0; q < m; ++q) e[q] = {dj_[di_[r] + q] - r, dv_[di_[r] + q]};
    std::sort(e, e + m);
    if (e[w.k].first != 0) return false;
    w.c[0] = e[w.k].second;
    for (int j = 1; j <= w.k; ++j) {
      const auto &lo = e[w.k - j], &hi = e[w.k + j];
      if (lo.first != -hi.first || lo.second != hi.second) return false;
      w.s[j - 1] = hi.first;
      w.c[j] = hi.second;
    }
    return true;
  };
  const auto same = [](const Run& a, const Run& b) {
    if (a.k != b.k || a.c[0] != b.c[0]) return false;
    for (int j = 0; j < a.k; ++j)
      if (a.s[j] != b.s[j] || a.c[j + 1] != b.c[j + 1]) return false;
    return true;
  };
  constexpr int kMinRun = 4;  // shorter runs go to the CSR loop
  const auto close = [&](Run& w, int end) {
    w.r1 = end;
    if (w.r1 - w.r0 >= kMinRun) {
      runs_.push_back(w);
    } else {
      for (int q = w.r0; q < w.r1; ++q) irregular_.push_back(q);
    }
  };
  Run cur{};
  bool open = false;
  for (int r = 0; r < n_; ++r) {
    Run w{};
    w.r0 = r;
    if (!stencil(r, w)) {
      if (open) close(cur, r), open = false;
      irregular_.push_back(r);
      continue;
    }
    if (open && same(cur, w)) continue;
    if (open) close(cur, r);
    cur = w, open = true;
  }
  if (open) close(cur, n_);
  std::sort(irregular_.begin(), irregular_.end());
  // Consecutive rows with one entry pattern become pattern runs: in 3D boxes of 14³ beside each other,
  // 37 % of a level's rows lie on a box face, and on the faces across the rows' axis whole rows of cells
  // share one pattern (their neighbours in the other box are consecutive too).
  const auto same_pattern = [&](int a, int b) {
    const int m = di_[a + 1] - di_[a];
    if (di_[b + 1] - di_[b] != m || oi_[a + 1] != oi_[a] || oi_[b + 1] != oi_[b]) return false;
    for (int q = 0; q < m; ++q)
      if (dj_[di_[a] + q] - a != dj_[di_[b] + q] - b || dv_[di_[a] + q] != dv_[di_[b] + q]) return false;
    return true;
  };
  std::vector<int> rest;
  for (std::size_t q0 = 0; q0 < irregular_.size();) {
    const int r0 = irregular_[q0];
    std::size_t q1 = q0 + 1;
    while (q1 < irregular_.size() && irregular_[q1] == irregular_[q1 - 1] + 1 &&
           same_pattern(r0, irregular_[q1]))
      ++q1;
    if (static_cast<int>(q1 - q0) >= kMinRun && oi_[r0 + 1] == oi_[r0]) {
      PatternRun w{r0, r0 + static_cast<int>(q1 - q0), di_[r0 + 1] - di_[r0], static_cast<int>(po_.size())};
      for (int k = di_[r0]; k < di_[r0 + 1]; ++k) po_.push_back(dj_[k] - r0), pv_.push_back(dv_[k]);
      pattern_runs_.push_back(w);
    } else {
      rest.insert(rest.end(), irregular_.begin() + q0, irregular_.begin() + q1);
    }
    q0 = q1;
  }
  irregular_.swap(rest);
  // The irregular rows' entries, contiguous and in their order: read where they lie among all the
  // rows' entries, the product spent 70 % of its time on the 9 % of the rows that are irregular
  // (3D, 8³ + 2 levels of ratio 4: 725 056 entries, 15 per row at the coarse–fine interface, read at
  // 4.7 ns each; contiguous, 1.6 ns). The sums are in the same order as before.
  ip_.assign(1, 0);
  for (const int r : irregular_) {
    for (int k = di_[r]; k < di_[r + 1]; ++k) ic_.push_back(dj_[k]), iv_.push_back(dv_[k]);
    ip_.push_back(static_cast<int>(ic_.size()));
  }
  // The runs and the compact rows are all the product reads of the diagonal block.
  di_ = dj_ = nullptr;
  dv_ = nullptr;
}

CsrOperator::~CsrOperator() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  const auto it = r.ops.find(A_);
  if (it != r.ops.end() && it->second == this) r.ops.erase(it);
}

void CsrOperator::apply(double alpha, const double* x, double beta, double* y) const {
  apply_from(alpha, x, beta, y, y);
}

void CsrOperator::apply_from(double alpha, const double* x, double beta, const double* yin, double* y,
                             int row0) const {
  const bool offd = !xo_.empty();
  if (offd) {
    auto* M = reinterpret_cast<hypre_ParCSRMatrix*>(A_);
    hypre_ParCSRCommPkg* pkg = hypre_ParCSRMatrixCommPkg(M);
    const HYPRE_Int* elmts = hypre_ParCSRCommPkgSendMapElmts(pkg);
    for (std::size_t j = 0; j < send_.size(); ++j) send_[j] = x[elmts[j]];
    hypre_ParCSRCommHandle* handle = hypre_ParCSRCommHandleCreate(1, pkg, send_.data(), xo_.data());
    hypre_ParCSRCommHandleDestroy(handle);
  }
  // β = 0 must not read yin (it may hold anything).
  // The runs, the pattern runs and the irregular rows are each in increasing row order: start each at
  // the first that ends after row0.
  const auto first_run = [row0](const auto& runs) {
    return std::partition_point(runs.begin(), runs.end(), [row0](const auto& w) { return w.r1 <= row0; });
  };
  const auto stencils = [&](auto with_beta) {
    for (auto it = first_run(runs_); it != runs_.end(); ++it) {
      const Run& w = *it;
      const int s1 = w.s[0], s2 = w.s[1], s3 = w.k == 3 ? w.s[2] : 0;
      const double c0 = w.c[0], c1 = w.c[1], c2 = w.c[2], c3 = w.k == 3 ? w.c[3] : 0.0;
      const auto run = [&](auto three) {
        for (int r = std::max(w.r0, row0); r < w.r1; ++r) {
          double s = c0 * x[r] + c1 * (x[r - s1] + x[r + s1]) + c2 * (x[r - s2] + x[r + s2]);
          if constexpr (decltype(three)::value) s += c3 * (x[r - s3] + x[r + s3]);
          if constexpr (decltype(with_beta)::value)
            y[r] = alpha * s + beta * yin[r];
          else
            y[r] = alpha * s;
        }
      };
      if (w.k == 3)
        run(std::true_type{});
      else
        run(std::false_type{});
    }
  };
  // The pattern runs: the CSR loop's sum with the row's offsets and values taken from the pattern.
  const auto patterns = [&](auto with_beta) {
    for (auto it = first_run(pattern_runs_); it != pattern_runs_.end(); ++it) {
      const PatternRun& w = *it;
      const int r0 = std::max(w.r0, row0);
      const int* o = po_.data() + w.e0;
      const double* v = pv_.data() + w.e0;
      const auto run = [&](auto m) {
        constexpr int M = decltype(m)::value;
        for (int r = r0; r < w.r1; ++r) {
          double s = 0;
          for (int q = 0; q < M; ++q) s += v[q] * x[r + o[q]];
          if constexpr (decltype(with_beta)::value)
            y[r] = alpha * s + beta * yin[r];
          else
            y[r] = alpha * s;
        }
      };
      switch (w.m) {
        case 5:
          run(std::integral_constant<int, 5>{});
          break;
        case 7:
          run(std::integral_constant<int, 7>{});
          break;
        default:
          for (int r = r0; r < w.r1; ++r) {
            double s = 0;
            for (int q = 0; q < w.m; ++q) s += v[q] * x[r + o[q]];
            if constexpr (decltype(with_beta)::value)
              y[r] = alpha * s + beta * yin[r];
            else
              y[r] = alpha * s;
          }
      }
    }
  };
  const auto rows = [&](auto with_beta, auto with_offd) {
    stencils(with_beta);
    patterns(with_beta);
    const int* ip = ip_.data();
    const int* ic = ic_.data();
    const double* iv = iv_.data();
    const int m = static_cast<int>(irregular_.size());
    const int q0 =
        static_cast<int>(std::lower_bound(irregular_.begin(), irregular_.end(), row0) - irregular_.begin());
    for (int q = q0; q < m; ++q) {
      const int r = irregular_[q];
      double s = 0;
      for (int k = ip[q]; k < ip[q + 1]; ++k) s += iv[k] * x[ic[k]];
      if constexpr (decltype(with_offd)::value)
        for (int j = oi_[r]; j < oi_[r + 1]; ++j) s += ov_[j] * xo_[oj_[j]];
      if constexpr (decltype(with_beta)::value)
        y[r] = alpha * s + beta * yin[r];
      else
        y[r] = alpha * s;
    }
  };
  using T = std::true_type;
  using F = std::false_type;
  if (beta != 0) {
    if (offd)
      rows(T{}, T{});
    else
      rows(T{}, F{});
  } else {
    if (offd)
      rows(F{}, T{});
    else
      rows(F{}, F{});
  }
}

CsrOperator::Census CsrOperator::census() const {
  Census c;
  for (const Run& w : runs_) c.stencil_rows += w.r1 - w.r0;
  for (const PatternRun& w : pattern_runs_) c.pattern_rows += w.r1 - w.r0;
  c.csr_rows = static_cast<long long>(irregular_.size());
  return c;
}

void CsrOperator::residual(const double* b, const double* x, double* r, int row0) const {
  apply_from(-1.0, x, 1.0, b, r, row0);
}

void CsrOperator::jacobi_update(const double* r, double* x) const {
  const double* w = inv_diag_.data();
  for (int i = 0; i < n_; ++i) x[i] += w[i] * r[i];
}

HYPRE_Int CsrOperator::diag_scale(HYPRE_Solver solver, HYPRE_ParCSRMatrix A, HYPRE_ParVector b,
                                  HYPRE_ParVector x) {
  const auto* op = reinterpret_cast<const CsrOperator*>(solver);
  if (!op) return HYPRE_ParCSRDiagScale(nullptr, A, b, x);
  const double* bd = par_vector_data(b);
  double* xd = par_vector_data(x);
  const double* d = op->diag_.data();
  for (int i = 0; i < op->n_; ++i) xd[i] = bd[i] / d[i];
  return 0;
}

namespace {

std::size_t local_size(void* v) {
  const hypre_Vector* l = hypre_ParVectorLocalVector(static_cast<hypre_ParVector*>(v));
  return static_cast<std::size_t>(hypre_VectorSize(l)) * hypre_VectorNumVectors(l);
}

// y += αx and x *= α of hypre's Krylov solvers, with hypre's arithmetic (the same bits): hypre's loops
// (hypre_SeqVectorAxpyHost, ScaleHost) are not vectorised, since x and y might overlap there; ours
// say they do not. 5 % and 1 % of a 2D 3-level hierarchy step's samples.
HYPRE_Int axpy(HYPRE_Complex alpha, void* x, void* y) {
  const std::size_t n = local_size(x);
  const double* __restrict xd = par_vector_data(x);
  double* __restrict yd = par_vector_data(y);
  for (std::size_t i = 0; i < n; ++i) yd[i] += alpha * xd[i];
  return 0;
}

HYPRE_Int scale(HYPRE_Complex alpha, void* x) {
  const std::size_t n = local_size(x);
  double* __restrict xd = par_vector_data(x);
  if (alpha == 1.0) return 0;  // as hypre_SeqVectorScale: untouched for 1, zeroed for 0
  if (alpha == 0.0) {
    std::fill(xd, xd + n, 0.0);
    return 0;
  }
  for (std::size_t i = 0; i < n; ++i) xd[i] *= alpha;
  return 0;
}

}  // namespace

HYPRE_Solver CsrOperator::create_gmres() {
  hypre_GMRESFunctions* f = hypre_GMRESFunctionsCreate(
      hypre_ParKrylovCAlloc, hypre_ParKrylovFree, hypre_ParKrylovCommInfo, hypre_ParKrylovCreateVector,
      hypre_ParKrylovCreateVectorArray, hypre_ParKrylovDestroyVector, matvec_create, matvec, matvec_destroy,
      inner_prod, hypre_ParKrylovCopyVector, hypre_ParKrylovClearVector, scale, axpy,
      hypre_ParKrylovIdentitySetup, hypre_ParKrylovIdentity);
  return static_cast<HYPRE_Solver>(hypre_GMRESCreate(f));
}

HYPRE_Solver CsrOperator::create_bicgstab() {
  hypre_BiCGSTABFunctions* f = hypre_BiCGSTABFunctionsCreate(
      hypre_ParKrylovCreateVector, hypre_ParKrylovDestroyVector, matvec_create, matvec, matvec_destroy,
      inner_prod, hypre_ParKrylovCopyVector, hypre_ParKrylovClearVector, scale, axpy, hypre_ParKrylovCommInfo,
      hypre_ParKrylovIdentitySetup, hypre_ParKrylovIdentity);
  return static_cast<HYPRE_Solver>(hypre_BiCGSTABCreate(f));
}

}  // namespace valveflow::fluid
