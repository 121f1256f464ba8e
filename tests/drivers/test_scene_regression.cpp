// The scenes that were C++ kinds (taylor_green, taylor_green_dirichlet, advected_vortex, lid_cavity,
// poiseuille_channel, poiseuille_pipe, ethier_steinman) are scene files of the `fluid` kind: each gives
// the numbers its C++ kind gave, kept in regression_data/scenes/ (the summary.json and centre-line
// profiles of the C++ kinds' runs at commit c3e6c34, with the settings below). When the files were
// converted, each run gave its kind's state_digest to the last bit (the advected vortex to round-off:
// its formulas round differently); here the errors and instruments are compared to 1e-6 relative: a
// change of a solver within its tolerance (relative residual 1e-10) moves them far less (the composite
// multigrid's relaxation-only correction of levels refined by 2 moved the 2-level Taylor–Green errors
// by 7.7e-9 to 1.5e-8), a change of the scheme by 1e-3 and more. Errors that are zero but for the
// solver's residual and round-off — the square duct's pressure, linear along the duct, which the scheme
// reproduces: errors below 1e-10 — move by ulps of the field itself with any change of summation order
// (1.1e-16 when the Krylov inner products went to eight lanes), so the comparison has a floor of 1e-14
// absolute, a few hundred ulps of these O(1) fields; every other recorded error is above 3e-4, where
// the relative 1e-6 is the larger.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "RunOutputs.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;

const std::string kData = VALVEFLOW_SOURCE_DIR "/regression_data/scenes/";

std::string recorded(const std::string& name) { return slurp(kData + name + ".summary.json"); }

void expect_close(double now, double then, const std::string& what) {
  EXPECT_NEAR(now, then, 1e-6 * std::abs(then) + 1e-300) << what;
}

// An error against an exact solution: as expect_close, with the floor of round-off in the field.
void expect_close_error(double now, double then, const std::string& what) {
  EXPECT_NEAR(now, then, 1e-6 * std::abs(then) + 1e-14) << what;
}

// `at_tolerance`: a field that is exact but for the solvers' tolerance (rel_tol 1e-10), whose errors
// depend on where the solves start (the duct's linear pressure: 6.1e-11 from p = 0, 3.3e-11 since the
// initial pressure starts from the traction faces' data): they must stay there and not grow.
void same_errors(const std::string& now, const std::string& then, const std::string& at_tolerance = "") {
  for (const char* f : {"u", "p"})
    for (const char* n : {"L1", "L2", "max"}) {
      ASSERT_GT(json_error(then, f, n), 0) << f << " " << n;
      const std::string what = std::string(f) + " " + n;
      if (f == at_tolerance) {
        EXPECT_LT(json_error(now, f, n), 1e-9) << what;
        EXPECT_LE(json_error(now, f, n), json_error(then, f, n) * (1 + 1e-6)) << what;
      } else {
        expect_close_error(json_error(now, f, n), json_error(then, f, n), what);
      }
    }
  EXPECT_EQ(json_number(now, "steps"), json_number(then, "steps"));
  EXPECT_EQ(json_number(now, "cells"), json_number(then, "cells"));
}

// The columns of a recorded centre-line CSV (x or y, then u or v) against those of a run.
void same_profile(const std::string& now, const std::string& then) {
  std::istringstream a(now), b(then);
  std::string la, lb;
  int rows = 0;
  while (std::getline(b, lb)) {
    ASSERT_TRUE(std::getline(a, la)) << "row " << rows;
    if (rows++ == 0) {
      EXPECT_EQ(la, lb);
      continue;
    }
    const double sa = std::stod(la), sb = std::stod(lb);
    const double va = std::stod(la.substr(la.find(',') + 1)), vb = std::stod(lb.substr(lb.find(',') + 1));
    EXPECT_EQ(sa, sb) << "row " << rows;
    EXPECT_NEAR(va, vb, 1e-6 * std::abs(vb) + 1e-12) << "row " << rows;
  }
  EXPECT_FALSE(std::getline(a, la)) << "more rows than recorded";
  EXPECT_GT(rows, 4);
}
}  // namespace

TEST(SceneRegression, TaylorGreen2DGivesTheErrorsOfItsFormerKind) {
  TempDir dir;
  same_errors(run_scene_summary("taylor_green_2d", "--set grid.n=32", dir / "a"),
              recorded("taylor_green_2d"));
}

TEST(SceneRegression, TaylorGreenOnTwoLevelsGivesTheErrorsOfItsFormerKind) {
  TempDir dir;
  same_errors(run_scene_summary("taylor_green_2d_amr", "--set grid.n=16", dir / "a"),
              recorded("taylor_green_2d_amr"));
}

TEST(SceneRegression, TaylorGreen3DGivesTheKineticEnergyOfItsFormerKind) {
  TempDir dir;
  const std::string now =
                        run_scene_summary("taylor_green_3d", "--set grid.n=16 --set time.end=0.5", dir / "a"),
                    then = recorded("taylor_green_3d");
  ASSERT_GT(json_number(then, "kinetic_energy"), 0);
  expect_close(json_number(now, "kinetic_energy"), json_number(then, "kinetic_energy"), "kinetic_energy");
  expect_close(json_number(now, "max_div_u"), json_number(then, "max_div_u"), "max_div_u");
  EXPECT_EQ(json_number(now, "steps"), json_number(then, "steps"));
}

TEST(SceneRegression, DirichletTaylorGreenGivesTheErrorsOfItsFormerKind) {
  TempDir dir;
  same_errors(run_scene_summary("taylor_green_dirichlet_2d", "--set grid.n=32", dir / "a"),
              recorded("taylor_green_dirichlet_2d"));
}

TEST(SceneRegression, AdvectedVortexGivesTheErrorsOfItsFormerKind) {
  TempDir dir;
  same_errors(run_scene_summary("advected_vortex_2d", "--set grid.n=64", dir / "a"),
              recorded("advected_vortex_2d"));
}

TEST(SceneRegression, EthierSteinmanGivesTheErrorsOfItsFormerKind) {
  TempDir dir;
  same_errors(run_scene_summary("ethier_steinman_3d", "--set grid.n=8", dir / "a"),
              recorded("ethier_steinman_3d"));
}

TEST(SceneRegression, PoiseuilleChannelGivesTheFluxOfItsFormerKind) {
  TempDir dir;
  const std::string now = run_scene_summary("poiseuille_channel_2d", "--set grid.n=32", dir / "a"),
                    then = recorded("poiseuille_channel_2d");
  // The kind reported no error norms; its "flux" was the mean flux over the length, which at the steady
  // state is the flux through x = 0, the fluid kind's flux_x_lo (equal to 1e-9 here).
  ASSERT_GT(json_number(then, "flux"), 0);
  expect_close(json_number(now, "flux_x_lo"), json_number(then, "flux"), "flux");
  EXPECT_EQ(json_number(now, "steps"), json_number(then, "steps"));
}

TEST(SceneRegression, SquareDuctGivesTheErrorsAndFluxOfItsFormerKind) {
  TempDir dir;
  const std::string now = run_scene_summary("poiseuille_pipe_3d", "--set grid.n=8", dir / "a"),
                    then = recorded("poiseuille_pipe_3d");
  same_errors(now, then, "p");
  expect_close(json_number(now, "flux_exact"), json_number(then, "flux_exact"), "flux_exact");
  // The kind's flux_in was the flux through x = 0 (its flux_mid the mean over the length, equal to it but
  // for the remaining transient).
  expect_close(json_number(now, "flux_x_lo"), json_number(then, "flux_in"), "flux_in");
}

TEST(SceneRegression, LidCavityGivesTheGhiaDeviationsAndProfilesOfItsFormerKind) {
  TempDir dir;
  const std::string now = run_scene_summary("lid_cavity_2d", "--set grid.n=32 --set time.end=2", dir / "a"),
                    then = recorded("lid_cavity_2d");
  for (const char* k : {"ghia_max_dev_u", "ghia_max_dev_v", "ghia_rms_dev_u", "ghia_rms_dev_v"}) {
    ASSERT_GT(json_number(then, k), 0) << k;
    expect_close(json_number(now, k), json_number(then, k), k);
  }
  EXPECT_EQ(json_number(now, "steps"), json_number(then, "steps"));
  same_profile(slurp(dir / "a" / "probe_u_vertical.csv"),
               slurp(kData + "lid_cavity_2d.probe_u_vertical.csv"));
  same_profile(slurp(dir / "a" / "probe_v_horizontal.csv"),
               slurp(kData + "lid_cavity_2d.probe_v_horizontal.csv"));
}

TEST(SceneRegression, LidCavityCubeGivesTheSymmetryAndProfilesOfItsFormerKind) {
  TempDir dir;
  const std::string now = run_scene_summary("lid_cavity_3d", "--set grid.n=8 --set time.end=0.5", dir / "a"),
                    then = recorded("lid_cavity_3d");
  expect_close(json_number(now, "centerline_u_min"), json_number(then, "centerline_u_min"),
               "centerline_u_min");
  // Round-off on both sides: the asymmetry is below 1e-8 of max|u|, not a number to match.
  EXPECT_LT(json_number(now, "z_mirror_asymmetry"), 1e-8);
  EXPECT_EQ(json_number(now, "steps"), json_number(then, "steps"));
  same_profile(slurp(dir / "a" / "probe_u_vertical.csv"),
               slurp(kData + "lid_cavity_3d.probe_u_vertical.csv"));
  same_profile(slurp(dir / "a" / "probe_v_horizontal.csv"),
               slurp(kData + "lid_cavity_3d.probe_v_horizontal.csv"));
}
