// The cases of test_csr_operator.cpp (1 rank) and mpi_test_csr_operator.cpp (2 ranks): CsrOperator's
// y = αAx + βy against hypre's ParCSR product, for a matrix whose rows are partly constant-coefficient
// stencils (runs, 5- and 7-point), partly irregular (other patterns, unequal pairs, short runs), with
// columns on the other rank when there are two; and a GMRES and a BiCGSTAB solve through it that
// reach their tolerance in hypre's own iteration counts (to one: the sums run in another order).
#pragma once

#include <HYPRE.h>
#include <HYPRE_IJ_mv.h>
#include <HYPRE_parcsr_ls.h>
#include <_hypre_parcsr_mv.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "amr/Comm.h"
#include "fluid/CsrOperator.h"
#include "hypre_env.h"

namespace valveflow::fluid::testing {

struct TestMatrix {
  HYPRE_IJMatrix A = nullptr;
  HYPRE_IJVector x = nullptr, y = nullptr;
  HYPRE_ParCSRMatrix parA = nullptr;
  HYPRE_ParVector parx = nullptr, pary = nullptr;
  int ilower = 0, n = 0;
  ~TestMatrix() {
    HYPRE_IJMatrixDestroy(A);
    HYPRE_IJVectorDestroy(x);
    HYPRE_IJVectorDestroy(y);
  }
};

// N global rows over the ranks in equal blocks. Row r: in blocks of 3 of every 8 rows irregular
// (random columns and values), else a stencil with strides 1, s1 (and s2 when k = 3); every row
// diagonally dominant, whose coefficients change every 40 rows (so that runs end); out-of-range columns
// dropped (those rows become irregular). With `asymmetric`, in every other band of 40 rows the stencil's +s1
// neighbour is at +s1 + 3 (a box face whose neighbours are numbered in another box): runs of one
// entry pattern that is not a symmetric stencil.
inline void build(TestMatrix& m, int N, int k, int s1, int s2, const Comm& comm, bool asymmetric = false) {
  const int per = N / comm.size();
  m.ilower = comm.rank() * per;
  m.n = comm.rank() == comm.size() - 1 ? N - m.ilower : per;
  const int iupper = m.ilower + m.n - 1;
  HYPRE_IJMatrixCreate(comm.get(), m.ilower, iupper, m.ilower, iupper, &m.A);
  HYPRE_IJMatrixSetObjectType(m.A, HYPRE_PARCSR);
  HYPRE_IJMatrixInitialize(m.A);
  std::mt19937 rng(7 + comm.rank());
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> col(0, N - 1);
  for (int r = m.ilower; r <= iupper; ++r) {
    std::vector<HYPRE_BigInt> cols;
    std::vector<double> vals;
    if (r % 8 < 3) {
      cols = {r, col(rng), col(rng), col(rng)};
      std::sort(cols.begin() + 1, cols.end());
      cols.erase(std::unique(cols.begin() + 1, cols.end()), cols.end());
      cols.erase(std::remove(cols.begin() + 1, cols.end(), r), cols.end());
      for (std::size_t q = 0; q < cols.size(); ++q) vals.push_back(q == 0 ? 8.0 : u(rng));
    } else {
      const double c = 1.0 + (r / 40) % 3;
      const int s[3] = {1, s1, s2};
      cols.push_back(r), vals.push_back(2.6 * k * c + 1);
      for (int j = 0; j < k; ++j)
        for (int sg : {-1, 1}) {
          const int q = r + sg * s[j] + (asymmetric && j == 1 && sg > 0 && (r / 40) % 2 == 1 ? 3 : 0);
          if (q >= 0 && q < N) cols.push_back(q), vals.push_back(-c * (1 + 0.1 * j));
        }
    }
    HYPRE_Int nc = static_cast<HYPRE_Int>(cols.size());
    HYPRE_BigInt row = r;
    HYPRE_IJMatrixSetValues(m.A, 1, &nc, &row, cols.data(), vals.data());
  }
  HYPRE_IJMatrixAssemble(m.A);
  HYPRE_IJMatrixGetObject(m.A, reinterpret_cast<void**>(&m.parA));
  for (HYPRE_IJVector* v : {&m.x, &m.y}) {
    HYPRE_IJVectorCreate(comm.get(), m.ilower, iupper, v);
    HYPRE_IJVectorSetObjectType(*v, HYPRE_PARCSR);
    HYPRE_IJVectorInitialize(*v);
    HYPRE_IJVectorAssemble(*v);
  }
  HYPRE_IJVectorGetObject(m.x, reinterpret_cast<void**>(&m.parx));
  HYPRE_IJVectorGetObject(m.y, reinterpret_cast<void**>(&m.pary));
}

inline double* local(HYPRE_ParVector v) {
  return hypre_VectorData(hypre_ParVectorLocalVector(reinterpret_cast<hypre_ParVector*>(v)));
}

inline void expect_same_product(int N, int k, int s1, int s2, bool asymmetric = false) {
  const Comm comm;
  TestMatrix m;
  build(m, N, k, s1, s2, comm, asymmetric);
  CsrOperator op(m.parA);
  // Every row is applied one way, and each way has rows: the symmetric bands by stencil runs, the
  // asymmetric ones (when asked for) by pattern runs, the random rows by the CSR loop. Without
  // asymmetric bands, only the rows at the ends whose columns were dropped form pattern runs.
  const CsrOperator::Census c = op.census();
  EXPECT_EQ(c.stencil_rows + c.pattern_rows + c.csr_rows, m.n);
  EXPECT_GT(c.stencil_rows, m.n / 5);
  EXPECT_GT(c.csr_rows, m.n / 4);
  if (asymmetric)
    EXPECT_GT(c.pattern_rows, m.n / 5);
  else
    EXPECT_LT(c.pattern_rows, m.n / 10);
  std::mt19937 rng(3 + comm.rank());
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> x(m.n), y0(m.n), mine(m.n);
  for (auto& v : x) v = u(rng);
  for (auto& v : y0) v = u(rng);
  for (const auto& [alpha, beta] : {std::pair{1.0, 0.0}, std::pair{-1.0, 1.0}, std::pair{0.5, 2.0}}) {
    std::copy(x.begin(), x.end(), local(m.parx));
    std::copy(y0.begin(), y0.end(), local(m.pary));
    HYPRE_ParCSRMatrixMatvec(alpha, m.parA, m.parx, beta, m.pary);
    mine = y0;
    if (beta == 0) std::fill(mine.begin(), mine.end(), NAN);  // β = 0 must not read y
    op.apply(alpha, x.data(), beta, mine.data());
    double err = 0, scale = 0;
    for (int r = 0; r < m.n; ++r) {
      err = std::max(err, std::abs(mine[r] - local(m.pary)[r]));
      scale = std::max(scale, std::abs(local(m.pary)[r]));
    }
    EXPECT_LE(comm.max(err), 1e-14 * comm.max(scale)) << "alpha " << alpha << " beta " << beta << " k " << k;
  }
}

// r = b − Ax from row0 on: the rows from row0 have the bits of the whole residual, the rows before it
// are left as they were — for row0 at the start, inside stencil runs, pattern runs and irregular rows,
// and at the end (FAC's corrections of the finer levels read only their rows, which come last).
inline void expect_residual_from_row(int N, int k, int s1, int s2, bool asymmetric) {
  const Comm comm;
  TestMatrix m;
  build(m, N, k, s1, s2, comm, asymmetric);
  const CsrOperator op(m.parA);
  std::mt19937 rng(5 + comm.rank());
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> x(m.n), b(m.n), whole(m.n);
  for (auto& v : x) v = u(rng);
  for (auto& v : b) v = u(rng);
  op.residual(b.data(), x.data(), whole.data());
  int checked = 0;
  for (const int row0 : {0, 1, 2, 3, 5, 17, 41, 42, 85, 121, m.n / 3, m.n / 2 + 7, m.n - 3, m.n - 1, m.n}) {
    std::vector<double> r(m.n, 1234.5);
    op.residual(b.data(), x.data(), r.data(), row0);
    int wrong = 0;
    for (int q = 0; q < m.n; ++q) wrong += q < row0 ? r[q] != 1234.5 : r[q] != whole[q];
    EXPECT_EQ(comm.max(wrong), 0) << "row0 " << row0 << " k " << k;
    ++checked;
  }
  EXPECT_EQ(checked, 15);
  // The whole residual is b − Ax (hypre's product).
  std::copy(x.begin(), x.end(), local(m.parx));
  std::copy(b.begin(), b.end(), local(m.pary));
  HYPRE_ParCSRMatrixMatvec(-1.0, m.parA, m.parx, 1.0, m.pary);
  double err = 0;
  for (int q = 0; q < m.n; ++q) err = std::max(err, std::abs(whole[q] - local(m.pary)[q]));
  EXPECT_LE(comm.max(err), 1e-13);
}

// CsrOperator::diag_scale has HYPRE_ParCSRDiagScale's bits (x = b / a_rr), and falls back to it when
// given no operator.
inline void expect_diag_scale_is_hypres(int N, int k, int s1, int s2) {
  const Comm comm;
  TestMatrix m;
  build(m, N, k, s1, s2, comm);
  std::mt19937 rng(11 + comm.rank());
  std::uniform_real_distribution<double> u(-1, 1);
  for (int r = 0; r < m.n; ++r) local(m.pary)[r] = u(rng);
  std::vector<double> theirs(m.n), ours(m.n), fallback(m.n);
  HYPRE_ParCSRDiagScale(nullptr, m.parA, m.pary, m.parx);
  std::copy(local(m.parx), local(m.parx) + m.n, theirs.begin());
  CsrOperator::diag_scale(nullptr, m.parA, m.pary, m.parx);  // no operator: hypre's
  std::copy(local(m.parx), local(m.parx) + m.n, fallback.begin());
  {
    CsrOperator op(m.parA);
    std::fill(local(m.parx), local(m.parx) + m.n, NAN);
    CsrOperator::diag_scale(reinterpret_cast<HYPRE_Solver>(&op), m.parA, m.pary, m.parx);
    std::copy(local(m.parx), local(m.parx) + m.n, ours.begin());
  }
  int wrong = 0;
  for (int r = 0; r < m.n; ++r) wrong += (ours[r] != theirs[r]) + (fallback[r] != theirs[r]);
  EXPECT_EQ(comm.max(wrong), 0);
  EXPECT_NE(theirs[0], 0.0);
}

// GMRES and BiCGSTAB with diagonal scaling through the operator and through hypre's own product: the
// same iterations and solutions to round-off.
inline void expect_same_solves(int N, int k, int s1, int s2) {
  const Comm comm;
  for (int method = 0; method < 2; ++method) {
    std::vector<double> sol[2];
    int its[2] = {0, 0};
    for (int ours = 0; ours < 2; ++ours) {
      TestMatrix m;
      build(m, N, k, s1, s2, comm);
      std::unique_ptr<CsrOperator> op;
      if (ours) op = std::make_unique<CsrOperator>(m.parA);
      HYPRE_Solver s = nullptr;
      if (method == 0) {
        if (ours)
          s = CsrOperator::create_gmres();
        else
          HYPRE_ParCSRGMRESCreate(comm.get(), &s);
        HYPRE_ParCSRGMRESSetTol(s, 1e-10);
        HYPRE_ParCSRGMRESSetMaxIter(s, 200);
        HYPRE_ParCSRGMRESSetKDim(s, 50);
        HYPRE_ParCSRGMRESSetPrecond(s, HYPRE_ParCSRDiagScale, HYPRE_ParCSRDiagScaleSetup, nullptr);
      } else {
        if (ours)
          s = CsrOperator::create_bicgstab();
        else
          HYPRE_ParCSRBiCGSTABCreate(comm.get(), &s);
        HYPRE_ParCSRBiCGSTABSetTol(s, 1e-10);
        HYPRE_ParCSRBiCGSTABSetMaxIter(s, 200);
        HYPRE_ParCSRBiCGSTABSetPrecond(s, HYPRE_ParCSRDiagScale, HYPRE_ParCSRDiagScaleSetup, nullptr);
      }
      for (int r = 0; r < m.n; ++r) local(m.pary)[r] = std::sin(0.1 * (m.ilower + r));  // b
      std::fill(local(m.parx), local(m.parx) + m.n, 0.0);
      HYPRE_Int it = 0;
      double res = 1;
      if (method == 0) {
        HYPRE_ParCSRGMRESSetup(s, m.parA, m.pary, m.parx);
        HYPRE_ParCSRGMRESSolve(s, m.parA, m.pary, m.parx);
        HYPRE_ParCSRGMRESGetNumIterations(s, &it);
        HYPRE_ParCSRGMRESGetFinalRelativeResidualNorm(s, &res);
        HYPRE_ParCSRGMRESDestroy(s);
      } else {
        HYPRE_ParCSRBiCGSTABSetup(s, m.parA, m.pary, m.parx);
        HYPRE_ParCSRBiCGSTABSolve(s, m.parA, m.pary, m.parx);
        HYPRE_ParCSRBiCGSTABGetNumIterations(s, &it);
        HYPRE_ParCSRBiCGSTABGetFinalRelativeResidualNorm(s, &res);
        HYPRE_ParCSRBiCGSTABDestroy(s);
      }
      EXPECT_LE(res, 1e-10) << (method == 0 ? "GMRES" : "BiCGSTAB") << (ours ? " ours" : " hypre's");
      its[ours] = it;
      sol[ours].assign(local(m.parx), local(m.parx) + m.n);
    }
    // The sums run in another order (the stencil rows), so round-off may move the last iteration.
    EXPECT_LE(std::abs(its[0] - its[1]), 1) << (method == 0 ? "GMRES" : "BiCGSTAB");
    EXPECT_GT(its[1], 3);
    double d = 0, scale = 0;
    for (int r = 0; r < static_cast<int>(sol[0].size()); ++r) {
      d = std::max(d, std::abs(sol[0][r] - sol[1][r]));
      scale = std::max(scale, std::abs(sol[0][r]));
    }
    EXPECT_LE(comm.max(d), 1e-9 * comm.max(scale)) << (method == 0 ? "GMRES" : "BiCGSTAB");
  }
}

}  // namespace valveflow::fluid::testing
