// CsrOperator (fluid/CsrOperator.h) on one rank: the product and the Krylov solves through it are
// hypre's (csr_operator_cases.h).
#include "csr_operator_cases.h"

using namespace valveflow::fluid::testing;

TEST(CsrOperator, TheProductIsHypresIn2DAnd3DStencils) {
  expect_same_product(4000, 2, 37, 0);
  expect_same_product(6000, 3, 23, 23 * 19);
}

TEST(CsrOperator, RowsOfOneAsymmetricPatternAreHypresProductToo) {
  expect_same_product(4000, 2, 37, 0, true);
  expect_same_product(6000, 3, 23, 23 * 19, true);
}

TEST(CsrOperator, TheResidualFromARowOnHasTheWholeOnesBitsThereAndLeavesTheRest) {
  expect_residual_from_row(4000, 2, 37, 0, true);
  expect_residual_from_row(6000, 3, 23, 23 * 19, false);
}

TEST(CsrOperator, TheDiagonalScalingHasHypresBits) {
  expect_diag_scale_is_hypres(4000, 2, 37, 0);
  expect_diag_scale_is_hypres(6000, 3, 23, 23 * 19);
}

TEST(CsrOperator, GmresAndBicgstabThroughItTakeHypresIterations) { expect_same_solves(3000, 2, 41, 0); }
