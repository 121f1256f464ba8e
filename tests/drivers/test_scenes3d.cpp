// The 3D scenes through the executable: Ethier–Steinman at second order in u and p over 8³/16³/32³,
// the pressure-driven square duct against its exact series, and the lid-driven cube's mirror symmetry
// and centre-line profiles; the same scenes on hierarchies over amr.refine_boxes (Ethier–Steinman and
// the duct at second order on 2 levels, the cube on 2 and 3 levels).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "RunOutputs.h"
#include "TempDir.h"

namespace {
using namespace valveflow::driver::testing;
std::string scene(const std::string& name) {
  return VALVEFLOW_SOURCE_DIR "/drivers/scenes/" + name + ".toml";
}
std::string run_scene(const valveflow::driver::testing::TempDir& dir, const std::string& name,
                      const std::string& sets, const std::string& tag) {
  const auto out = dir.path() / tag;
  const std::string cmd = valveflow_exe + " run " + scene(name) + " " + sets + " --out " + out.string() +
                          " > " + (dir.path() / (tag + ".log")).string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(dir.path() / (tag + ".log"));
  return slurp(out / "summary.json");
}
}  // namespace

namespace {
// The duct's flux through x = 0 against the exact series' (instrument flux_exact).
double flux_rel_error(const std::string& s) {
  using valveflow::driver::testing::json_number;
  return std::abs(json_number(s, "flux_x_lo") - json_number(s, "flux_exact")) / json_number(s, "flux_exact");
}
}  // namespace

TEST(EthierSteinmanScene, SecondOrderVelocityAndPressureOn8To32Cubed) {
  valveflow::driver::testing::TempDir dir;
  std::vector<std::string> s;
  for (const char* n : {"8", "16", "32"})
    s.push_back(run_scene(dir, "ethier_steinman_3d", std::string("--set grid.n=") + n, n));
  for (const char* f : {"u", "p"})
    for (const char* norm : {"L1", "L2", "max"})
      std::printf("%s %-3s %.3e %.3e %.3e  orders %.2f %.2f\n", f, norm, json_error(s[0], f, norm),
                  json_error(s[1], f, norm), json_error(s[2], f, norm),
                  std::log2(json_error(s[0], f, norm) / json_error(s[1], f, norm)),
                  std::log2(json_error(s[1], f, norm) / json_error(s[2], f, norm)));
  const auto order = [&](const char* f, const char* norm) {
    return std::log2(json_error(s[1], f, norm) / json_error(s[2], f, norm));
  };
  EXPECT_GE(order("u", "L1"), 1.9);
  EXPECT_GE(order("u", "L2"), 1.9);
  EXPECT_GE(order("u", "max"), 1.8);
  // p: 1.77 (L1), 1.66 (L2), 1.15 (max) here, 1.64 / 1.64 / 1.17 over 32→64. At ν = 1 the pressure's
  // normal derivative on the faces is large (viscous) and (2.55)–(2.56) have ∂φ̃/∂n = 0: the
  // pressure-correction boundary layer, worst on the edges and corners (max order ~1), limits the L2
  // order to about 1.5 (Guermond & Shen 2004, O(Δt^{3/2})). At ν = 0.1 (next test) the bands hold.
  EXPECT_GE(order("p", "L1"), 1.7);
  EXPECT_GE(order("p", "L2"), 1.6);
}

TEST(EthierSteinmanScene, PressureSecondOrderInL1AndL2AtNu01) {
  // μ = 0.1 (the cube's Reynolds number ~ 50): measured u 2.21 / 1.99 / 1.56, p 1.89 / 1.85 / 1.17 over
  // 16→32 and u 2.35 / 2.21 / 1.73, p 2.11 / 1.99 / 0.73 over 32→64 (L1 / L2 / max).
  valveflow::driver::testing::TempDir dir;
  const std::string a = run_scene(dir, "ethier_steinman_3d", "--set grid.n=16 --set fluid.mu=0.1", "a"),
                    b = run_scene(dir, "ethier_steinman_3d", "--set grid.n=32 --set fluid.mu=0.1", "b");
  const auto order = [&](const char* f, const char* norm) {
    return std::log2(json_error(a, f, norm) / json_error(b, f, norm));
  };
  std::printf("nu 0.1, 16->32: u %.2f %.2f %.2f  p %.2f %.2f %.2f\n", order("u", "L1"), order("u", "L2"),
              order("u", "max"), order("p", "L1"), order("p", "L2"), order("p", "max"));
  EXPECT_GE(order("u", "L1"), 1.9);
  EXPECT_GE(order("u", "L2"), 1.9);
  EXPECT_GE(order("p", "L1"), 1.8);
  EXPECT_GE(order("p", "L2"), 1.8);
}

TEST(PoiseuillePipeScene, SquareDuctMatchesTheExactSeriesAtSecondOrder) {
  valveflow::driver::testing::TempDir dir;
  const std::string a = run_scene(dir, "poiseuille_pipe_3d", "--set grid.n=16", "16");
  const std::string b = run_scene(dir, "poiseuille_pipe_3d", "--set grid.n=32", "32");
  std::printf("duct flux rel error %.3e %.3e  u L2 %.3e %.3e  p max %.3e %.3e\n", flux_rel_error(a),
              flux_rel_error(b), json_error(a, "u", "L2"), json_error(b, "u", "L2"),
              json_error(a, "p", "max"), json_error(b, "p", "max"));
  EXPECT_GE(std::log2(flux_rel_error(a) / flux_rel_error(b)), 1.8);
  EXPECT_GE(std::log2(json_error(a, "u", "L2") / json_error(b, "u", "L2")), 1.8);
  EXPECT_LT(flux_rel_error(b), 0.02);
  // What enters leaves: the fluxes through the two x faces agree (measured 1.7e-5 relative at t = 0.5,
  // the remaining transient).
  EXPECT_NEAR(json_number(b, "flux_x_lo"), json_number(b, "flux_x_hi"),
              1e-4 * std::abs(json_number(b, "flux_x_lo")));
}

TEST(LidCavityScene, CubeFlowIsMirrorSymmetricAboutMidZAndReturnsUnderTheLid) {
  valveflow::driver::testing::TempDir dir;
  const std::string s = run_scene(dir, "lid_cavity_3d", "--set grid.n=16 --set time.end=0.5", "a");
  std::printf("z asymmetry %.3e  centre-line u min %.4f\n", json_number(s, "z_mirror_asymmetry"),
              json_number(s, "centerline_u_min"));
  EXPECT_LT(json_number(s, "z_mirror_asymmetry"), 1e-8);
  EXPECT_LT(json_number(s, "centerline_u_min"), -0.05);  // the primary vortex returns along the bottom
  const std::string u = slurp(dir.path() / "a" / "probe_u_vertical.csv");
  EXPECT_EQ(u.rfind("y,u\n", 0), 0u);
  EXPECT_NE(u.find("1.000000,1.00000000e+00"), std::string::npos);  // the lid value at y = 1
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "a" / "probe_v_horizontal.csv"));
}

TEST(EthierSteinmanScene, OnTwoLevelsAtThreeFacesVelocityFallsAtSecondOrder) {
  // amr.levels = 2 over the octant [−1,0]³ (touching the faces x, y, z = −1), base 8 and 16: the
  // hierarchy integrator, composite errors over uncovered cells, against the uniform grids of the
  // coarse and the fine spacing of the finer hierarchy.
  valveflow::driver::testing::TempDir dir;
  const std::string amr = "--set amr.levels=2 --set \"amr.refine_boxes=[1, -1, -1, -1, 0, 0, 0]\" ";
  const std::string a = run_scene(dir, "ethier_steinman_3d", amr + "--set grid.n=8", "a8");
  const std::string b = run_scene(dir, "ethier_steinman_3d", amr + "--set grid.n=16", "a16");
  const std::string uc = run_scene(dir, "ethier_steinman_3d", "--set grid.n=16", "u16");
  const std::string uf = run_scene(dir, "ethier_steinman_3d", "--set grid.n=32", "u32");
  for (const char* norm : {"L1", "L2", "max"})
    std::printf("u %-3s AMR %.3e %.3e order %.2f | uniform 16 %.3e 32 %.3e | p AMR %.3e %.3e order %.2f\n",
                norm, json_error(a, "u", norm), json_error(b, "u", norm),
                std::log2(json_error(a, "u", norm) / json_error(b, "u", norm)), json_error(uc, "u", norm),
                json_error(uf, "u", norm), json_error(a, "p", norm), json_error(b, "p", norm),
                std::log2(json_error(a, "p", norm) / json_error(b, "p", norm)));
  EXPECT_EQ(json_number(b, "levels"), 2.0);
  EXPECT_GE(std::log2(json_error(a, "u", "L1") / json_error(b, "u", "L1")), 1.9);
  EXPECT_GE(std::log2(json_error(a, "u", "L2") / json_error(b, "u", "L2")), 1.9);
  // Refining an eighth of the box lowers the error of the coarse grid, not to the fine grid's.
  EXPECT_LT(json_error(b, "u", "L1"), json_error(uc, "u", "L1"));
  EXPECT_GT(json_error(b, "u", "L1"), json_error(uf, "u", "L1"));
}

TEST(PoiseuillePipeScene, SquareDuctOnTwoLevelsFluxFallsAtSecondOrder) {
  // Level 1 over the lower half z ≤ ½ (on the walls y = 0, 1 and z = 0 and both traction faces).
  valveflow::driver::testing::TempDir dir;
  // Blocks of 4 cells, so that the half box is one on the coarsest grid (8 × 4 × 4 cells).
  const std::string amr =
      "--set amr.levels=2 --set amr.blocking_factor=4 --set \"amr.refine_boxes=[1, 0, 0, 0, 2, 1, 0.5]\" ";
  const std::string a = run_scene(dir, "poiseuille_pipe_3d", amr + "--set grid.n=8", "8");
  const std::string b = run_scene(dir, "poiseuille_pipe_3d", amr + "--set grid.n=16", "16");
  std::printf(
      "2 levels: duct flux rel error %.3e %.3e order %.2f  u L2 %.3e %.3e order %.2f  in/out %.6e %.6e\n",
      flux_rel_error(a), flux_rel_error(b), std::log2(flux_rel_error(a) / flux_rel_error(b)),
      json_error(a, "u", "L2"), json_error(b, "u", "L2"),
      std::log2(json_error(a, "u", "L2") / json_error(b, "u", "L2")), json_number(b, "flux_x_lo"),
      json_number(b, "flux_x_hi"));
  EXPECT_EQ(json_number(b, "levels"), 2.0);
  EXPECT_GE(std::log2(flux_rel_error(a) / flux_rel_error(b)), 1.8);
  EXPECT_GE(std::log2(json_error(a, "u", "L2") / json_error(b, "u", "L2")), 1.8);
  // What enters leaves, through end faces that are half fine, half coarse (measured 9e-6 relative at
  // t = 0.5, the remaining transient, as on one level).
  EXPECT_NEAR(json_number(b, "flux_x_lo"), json_number(b, "flux_x_hi"),
              1e-4 * std::abs(json_number(b, "flux_x_lo")));
}

TEST(LidCavityScene, CubeOnTwoAndThreeLevelsUnderTheLidStaysMirrorSymmetric) {
  // Levels over the slab under the lid, across the whole z range (so mirror-symmetric about z = ½).
  valveflow::driver::testing::TempDir dir;
  const std::string two = run_scene(dir, "lid_cavity_3d",
                                    "--set grid.n=8 --set time.end=0.25 --set amr.levels=2 "
                                    "--set \"amr.refine_boxes=[1, 0, 0.5, 0, 1, 1, 1]\"",
                                    "two");
  const std::string three =
      run_scene(dir, "lid_cavity_3d",
                "--set grid.n=8 --set time.end=0.125 --set amr.levels=3 "
                "--set \"amr.refine_boxes=[1, 0, 0.5, 0, 1, 1, 1, 2, 0, 0.75, 0, 1, 1, 1]\"",
                "three");
  for (const std::string* s : {&two, &three})
    std::printf("levels %.0f cells %.0f  z asymmetry %.3e  centre-line u min %.4f\n",
                json_number(*s, "levels"), json_number(*s, "cells"), json_number(*s, "z_mirror_asymmetry"),
                json_number(*s, "centerline_u_min"));
  EXPECT_EQ(json_number(two, "levels"), 2.0);
  EXPECT_EQ(json_number(three, "levels"), 3.0);
  EXPECT_LT(json_number(two, "z_mirror_asymmetry"), 1e-8);
  EXPECT_LT(json_number(three, "z_mirror_asymmetry"), 1e-8);
  EXPECT_LT(json_number(two, "centerline_u_min"), -0.01);
  const std::string u = slurp(dir.path() / "three" / "probe_u_vertical.csv");
  EXPECT_NE(u.find("1.000000,1.00000000e+00"), std::string::npos);
}
