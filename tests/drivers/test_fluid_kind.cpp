// The `fluid` scene kind, a flow composed of formulas (the scenes that were C++ kinds give those kinds'
// numbers: test_scene_regression.cpp): a forced flow whose force is a formula converges at second
// order; the formulas see the fluid's rho, mu and nu, so that --set fluid.mu changes the exact solution
// with the flow; the "flux" diagnostic measures the Poiseuille flux; bad formulas, diagnostics, fluid
// constants and closed forms are input errors that name the key.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "RunOutputs.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;

}  // namespace

TEST(FluidKind, AForceGivenAsAFormulaConvergesAtSecondOrder) {
  TempDir dir;
  const std::string a = run_scene_summary("fluid_forced_vortex_2d", "--set grid.n=64", dir / "a"),
                    b = run_scene_summary("fluid_forced_vortex_2d", "--set grid.n=128", dir / "b");
  const double ou = std::log2(json_error(a, "u", "L2") / json_error(b, "u", "L2")),
               op = std::log2(json_error(a, "p", "L2") / json_error(b, "p", "L2"));
  std::printf("forced vortex 64 -> 128: u L2 %.3e -> %.3e (order %.2f), p L2 %.3e -> %.3e (order %.2f)\n",
              json_error(a, "u", "L2"), json_error(b, "u", "L2"), ou, json_error(a, "p", "L2"),
              json_error(b, "p", "L2"), op);
  // Measured (centred advection): u L2 1.45e-4 -> 3.70e-5 (1.97), p L2 2.06e-3 -> 4.98e-4 (2.05); from 32
  // the velocity order is 1.78. With xsPPM7 the periodic vortex is pre-asymptotic on these grids
  // (verification.md, Taylor–Green xsPPM7), here 1.73 for u over 64 -> 128.
  EXPECT_GE(ou, 1.9);
  EXPECT_GE(op, 1.8);
  // Without the force the flow is not the forced one.
  const std::string c =
      run_scene_summary("fluid_forced_vortex_2d", "--set grid.n=64 --set flow.force=[]", dir / "c");
  EXPECT_GT(json_error(c, "u", "L2"), 10 * json_error(a, "u", "L2"));
}

TEST(FluidKind, BadFormulasAreInputErrorsNamingTheKeyAndNothingIsWritten) {
  TempDir dir;
  struct Case {
    std::string set, expect;
  };
  for (const Case& k :
       {Case{"\"flow.u=['sin(x', '0']\"", "flow.u[0]"}, Case{"\"flow.force=['0', 'nuu*x']\"", "did you mean"},
        Case{"\"flow.exact_u=['x', 'z']\"", "flow.exact_u[1]"},
        Case{"flow.exact_boundary=true --set flow.exact_u=[]", "flow.exact_boundary"},
        Case{"\"flow.u=['0', '0', '0']\"", "flow.u"},
        Case{"\"flow.diagnostics=['erors']\"", "did you mean 'errors'"},
        Case{"\"flow.diagnostics=['errors']\" --set flow.exact_u=[] --set flow.exact_p=''",
             "need the exact solution"},
        Case{"\"flow.diagnostics=['ghia']\"", "square cavity"},
        Case{"\"flow.diagnostics=['ghia']\" --set domain.periodic=[false,false] --set flow.speed=2.5",
             "Reynolds number"},
        Case{"\"flow.diagnostics=['centre_lines']\"", "no periodic axis"},
        Case{"\"flow.diagnostics=['z_mirror']\"", "3D flow"},
        Case{"constants.nu=0.01", "constant 'nu' is the scene's own"},
        Case{"constants.rho=2", "set fluid.rho instead"}, Case{"constants.Lx=2", "set domain.hi instead"}}) {
    expect_refused("taylor_green_2d", "--set " + k.set, {k.expect}, dir.path());
  }
}

TEST(FluidKind, TheFluxDiagnosticMeasuresThePoiseuilleFlux) {
  // The channel of poiseuille_channel_2d (pressure drop 2 over length 2, height 1, μ = 1, traction at
  // x = 0 and x = 2), composed: its steady flux is G H³/12μ = 1/12 through both ends, 0 through the walls.
  TempDir dir;
  const auto scene = dir.write(
      "channel.toml",
      "scene = \"fluid\"\ndim = 2\n[domain]\nlo = [0.0, 0.0]\nhi = [2.0, 1.0]\nperiodic = [false, false]\n"
      "[grid]\nn = 32\n[time]\nend = 3.0\ndt = 0.01\n[fluid]\nmu = 1.0\nadvection = \"none\"\n"
      "[flow]\nspeed = 0.25\nsteady_tol = 1e-5\ndiagnostics = [\"flux\"]\n"
      "[boundary.x_lo]\nkind = \"pressure\"\npressure = 2.0\n[boundary.x_hi]\nkind = \"pressure\"\n"
      "pressure = 0.0\n");
  ASSERT_EQ(run_quiet(valveflow_exe + " run " + scene.string() + " --out " + (dir / "out").string()), 0);
  const std::string s = slurp(dir / "out" / "summary.json");
  const double Q = 1.0 / 12;
  // 16 cells across: the flux of the discrete parabola is within 1% of Q (second order, measured in
  // test_boundary_scenes.cpp), the same through both ends to the steady residual.
  EXPECT_NEAR(json_number(s, "flux_x_lo"), Q, 0.01 * Q);
  EXPECT_NEAR(json_number(s, "flux_x_hi"), json_number(s, "flux_x_lo"), 1e-6 * Q);
  EXPECT_NEAR(json_number(s, "flux_y_lo"), 0, 1e-12);
  EXPECT_NEAR(json_number(s, "flux_y_hi"), 0, 1e-12);
}

TEST(FluidKind, AClosedFormThatIsNotTheScenesFlowIsAnInputErrorNamingFlowExact) {
  TempDir dir;
  expect_refused("poiseuille_pipe_3d", "--set flow.exact=dcut", {"did you mean 'duct'", "flow.exact"},
                 dir.path());
  expect_refused("taylor_green_2d", "--set flow.exact=duct --set flow.exact_u=[] --set flow.exact_p=''",
                 {"3D flow", "flow.exact"}, dir.path());
  expect_refused("poiseuille_pipe_3d", "--set boundary.x_hi.kind=wall --set flow.speed=1",
                 {"walls on the others", "flow.exact"}, dir.path());
  expect_refused("poiseuille_pipe_3d", "--set \"flow.exact_u=['0', '0', '0']\"",
                 {"one or the other", "flow.exact"}, dir.path());
}

TEST(FluidKind, FormulasSeeTheFluidsRhoAndNuSoAnotherFluidKeepsTheExactSolutionExact) {
  // The Taylor–Green vortex decays as exp(−2k²νt) with nu = fluid.mu/fluid.rho: at μ = 0.05 (and ρ = 2,
  // so ν = 0.025) the errors stay those of a consistent exact solution, second order under refinement,
  // and far below the decay that a stale ν = 0.01 would miss (e^{−2k²·0.015·0.25} = 0.74).
  TempDir dir;
  const std::string sets = "--set fluid.mu=0.05 --set fluid.rho=2 ";
  const std::string a = run_scene_summary("taylor_green_2d", sets + "--set grid.n=32", dir / "a"),
                    b = run_scene_summary("taylor_green_2d", sets + "--set grid.n=64", dir / "b");
  std::printf("Taylor–Green at nu = 0.025, rho = 2: u L2 %.3e -> %.3e, p L2 %.3e -> %.3e\n",
              json_error(a, "u", "L2"), json_error(b, "u", "L2"), json_error(a, "p", "L2"),
              json_error(b, "p", "L2"));
  EXPECT_LT(json_error(a, "u", "max"), 0.02);
  EXPECT_GE(std::log2(json_error(a, "u", "L2") / json_error(b, "u", "L2")), 1.9);
  // The pressure −¼ρ(cos 2kx + cos 2ky) e^{−4k²νt} has amplitude ½ρ = 1: without its ρ the error would
  // be half of that; it falls at second order instead.
  EXPECT_LT(json_error(a, "p", "max"), 0.05);
  EXPECT_GE(std::log2(json_error(a, "p", "L2") / json_error(b, "p", "L2")), 1.8);
}
