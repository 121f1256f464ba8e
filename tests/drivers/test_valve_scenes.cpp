// The 2D valve scenes (drivers/scenes/aortic_valve_2d.toml, mitral_valve_2d.toml, docs/valves.md) and
// what they are built of: a fiber's tether (a cable to an anchor, slack when shorter than its rest
// length) holds the tip of a flap and changes nothing while slack; bad tether keys are refused naming
// the key; the aortic valve closes under the pre-pressurization and holds the aortic pressure, and a
// run restarted mid-way ends the same; the mitral valve opens to the E wave and passes its volume.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "RunOutputs.h"
#include "TempDir.h"
#include "ib/IbamrFiles.h"
#include "ib/StructureFile.h"

namespace {
using namespace valveflow::driver::testing;
namespace fs = std::filesystem;
constexpr double kMmHg = 1333.224;
const std::string scenes = VALVEFLOW_SOURCE_DIR "/drivers/scenes/";
// flap_channel_2d's flap stands at x = 0.5 from y = 0 to 0.4; the tether point is 0.3 upstream of its tip.
const std::string kTether =
    " --set time.end=0.2 --set 'structure.tether=[0.2, 0.4]' --set structure.tether_stiffness=100";
}  // namespace

TEST(Tether, ATautTetherHoldsTheFlapsTipAndASlackOneChangesNothing) {
  TempDir dir;
  const std::string free = run_scene_summary("flap_channel_2d", "--set time.end=0.2", dir / "free");
  const std::string taut = run_scene_summary("flap_channel_2d", kTether, dir / "taut");
  const std::string slack =
      run_scene_summary("flap_channel_2d", kTether + " --set structure.tether_slack=10", dir / "slack");
  // Free, the flap bends downstream and its tip most; tied upstream, the tip stays within the cable's
  // stretch of where it was (the flap bows between its foot and its tip), the cable in tension.
  // Measured at t = 0.2: the free tip 0.0101 downstream, the tied one 0.0007 (the cable 1.0024 long).
  const auto tip_x = [&](const char* run) {
    return valveflow::ib::read_structure_file<2>(dir / run / "structures" / "flap.h5").X[13][0] - 0.5;
  };
  const double moved_free = json_number(free, "flap_centroid_x") - 0.5;
  ASSERT_GT(moved_free, 0.005) << free;
  const auto flap = [](const std::string& s) {  // the centroid of the 14 flap nodes, without the anchor
    return (15 * json_number(s, "flap_centroid_x") - 0.2) / 14 - 0.5;
  };
  ASSERT_GT(tip_x("free"), 0.01);
  EXPECT_LT(std::abs(tip_x("taut")), 0.1 * tip_x("free"));
  const double stretch = json_number(taut, "flap_tether_stretch_max");
  EXPECT_GT(stretch, 1.0);
  EXPECT_NEAR(tip_x("taut"), 0.3 * (stretch - 1), 2e-3);
  // Slack (rest length 3 against 0.3), the cable exerts nothing: the fluid is the free run's to the bit.
  EXPECT_EQ(json_number(slack, "flux_x_lo"), json_number(free, "flux_x_lo"));
  EXPECT_EQ(json_number(slack, "kinetic_energy"), json_number(free, "kinetic_energy"));
  EXPECT_NEAR(flap(slack), moved_free, 1e-12);
  EXPECT_LT(json_number(slack, "flap_tether_stretch_max"), 1.0);

  // The structure the run leaves: the anchor at the tether point, the cable (law 2) of the slack times
  // the first distance, in its own family.
  const auto s = valveflow::ib::read_structure_file<2>(dir / "slack" / "structures" / "flap.h5");
  ASSERT_EQ(s.size(), 15);
  EXPECT_EQ(s.X[14][0], 0.2);
  EXPECT_EQ(s.X[14][1], 0.4);
  EXPECT_NE(std::find(s.anchors.begin(), s.anchors.end(), 14), s.anchors.end());
  const auto& cable = s.springs.back();
  EXPECT_EQ(cable.a, 13);
  EXPECT_EQ(cable.b, 14);
  EXPECT_EQ(cable.law, 2);
  EXPECT_DOUBLE_EQ(cable.k, 100.0);
  EXPECT_NEAR(cable.rest, 10 * 0.3, 1e-12);
  EXPECT_EQ(s.families[static_cast<std::size_t>(cable.family)], "tether");
}

TEST(Tether, BadTetherKeysAreRefusedNamingTheKey) {
  TempDir dir;
  expect_refused("flap_channel_2d", "--set 'structure.tether=[0.2, 0.4]'",
                 {"key 'structure.tether' needs structure.tether_stiffness > 0"}, dir.path());
  expect_refused("flap_channel_2d", "--set structure.tether_stiffness=5",
                 {"key 'structure.tether_stiffness' applies only with structure.tether"}, dir.path());
  expect_refused("flap_channel_2d", "--set structure.tether_slack=2",
                 {"key 'structure.tether_slack' applies only with structure.tether"}, dir.path());
  expect_refused("flap_channel_2d",
                 "--set 'structure.tether=[0.2, 0.4, 0.1]' --set structure.tether_stiffness=5",
                 {"key 'structure.tether' needs 2 numbers (a point), found 3"}, dir.path());
  expect_refused("flap_channel_2d", "--set 'structure.tether=[0.5, 0.4]' --set structure.tether_stiffness=5",
                 {"the tether point is the fiber's last node"}, dir.path());
  expect_refused(
      "membrane_ellipse_2d", "--set 'structure.tether=[0.2, 0.4]' --set structure.tether_stiffness=5",
      {"key 'structure.tether' does not apply to structure.kind = \"ellipse\" (only to fiber)"}, dir.path());
}

TEST(AorticValve2D, TheValveClosesUnderThePressurizationAndARestartEndsTheSame) {
  // Measured over t ∈ [0, 0.1] on 64 × 32: closed (p_down − p_up > 10 mmHg) for 0.087 s at a mean
  // difference of 52.1 mmHg; 4.23 cm² flowed back through the valve plane while the leaflets closed
  // and sealed; leaflet stretch 0.74–1.20, the tethers up to 1.075.
  TempDir dir;
  const std::string a = run_scene_summary(
      "aortic_valve_2d", "--set time.end=0.1 --set output.checkpoint_interval=480", dir / "a");
  EXPECT_GT(json_number(a, "valve.closed_time"), 0.07);
  EXPECT_GT(json_number(a, "valve.closed_pressure_difference"), 40 * kMmHg);
  EXPECT_LT(json_number(a, "valve.regurgitant_volume"), 6.0);
  EXPECT_LT(json_number(a, "valve.stretch.leaflet.max"), 1.3);
  EXPECT_GT(json_number(a, "valve.stretch.tether.max"), 1.0);  // taut: the tethers carry the closed leaflets
  EXPECT_LT(json_number(a, "valve.stretch.tether.max"), 1.15);
  // The Windkessel holds the outlet near 85 mmHg once the pressurization ends (t = 0.05).
  EXPECT_NEAR(json_number(a, "x_hi_model_value"), 81 * kMmHg, 8 * kMmHg);

  const fs::path chk = dir / "a" / "checkpoints" / "chk_00000480.h5";
  ASSERT_TRUE(fs::exists(chk));
  const int rc =
      run_quiet(valveflow_exe +
                " run " VALVEFLOW_SOURCE_DIR
                "/drivers/scenes/aortic_valve_2d.toml --set output.progress_interval=0 --set time.end=0.1 "
                "--out " +
                (dir / "b").string() + " --restart " + chk.string());
  ASSERT_EQ(rc, 0);
  const std::string b = slurp(dir / "b" / "summary.json");
  EXPECT_EQ(json_string(b, "state_digest"), json_string(a, "state_digest"));
  for (const char* k : {"valve.forward_volume", "valve.regurgitant_volume", "valve.closed_time",
                        "valve.closed_pressure_difference", "valve.closed_leak_rate", "x_hi_model_P_Wk"})
    EXPECT_EQ(json_number(b, k), json_number(a, k)) << k;
}

TEST(MitralValve2D, TheEWaveOpensTheValveAndPassesItsVolume) {
  // Measured over the E wave (t ∈ [0, 0.25]) on 96 × 32: 27.449 cm² through x = 8 against the
  // prescribed 449 · 0.25/2 / 2.042 = 27.485 (−0.13 %), peak 219.66 against 219.88 cm²/s; nothing
  // flows back; the upstream pressure peaks at 10.2 mmHg at t = 0.036 s as the leaflets are pushed
  // open, and they end against the pipe's wall (anterior leaflet's nodes at mean y = 1.17).
  TempDir dir;
  const std::string s = run_scene_summary("mitral_valve_2d", "--set time.end=0.25", dir / "e");
  EXPECT_NEAR(json_number(s, "valve.forward_volume"), 449 * 0.25 / 2 / 2.042, 5e-3 * 27.485);
  EXPECT_NEAR(json_number(s, "valve.peak_flow_rate"), 449 / 2.042, 5e-3 * 219.88);
  EXPECT_LT(json_number(s, "valve.regurgitant_volume"), 0.05);
  EXPECT_LT(json_number(s, "valve.peak_upstream_pressure"), 15 * kMmHg);
  EXPECT_GT(json_number(s, "valve.peak_upstream_pressure"), 2 * kMmHg);
  EXPECT_LT(json_number(s, "valve.stretch.leaflet.max"), 1.1);
  // The anterior leaflet's 33 nodes (the centroid has its chord's anchor at (7.25, 0.65) too).
  EXPECT_GT((34 * json_number(s, "anterior_centroid_y") - 0.65) / 33, 1.0);
  EXPECT_LT((24 * json_number(s, "posterior_centroid_y") + 0.65) / 23, -1.0);
}

TEST(AorticValve2D, TwoRanksAgreeWithOneOverThePressurizationAndRestartFromOnesCheckpoint) {
  // Measured over t ∈ [0, 0.1]: the 2-rank run differs from the 1-rank one by 2.3e-5 (relative) in the
  // back flow, 1.0e-4 in the mean closed load and 2.4e-6 in P_Wk: the solvers' sums in another order.
  // Over the whole beat the leaflets' flutter amplifies that to 1–11 % (docs/valves.md).
  TempDir dir;
  const std::string sets =
      " --set time.end=0.1 --set output.checkpoint_interval=480 --set output.progress_interval=0";
  const std::string scene = VALVEFLOW_SOURCE_DIR "/drivers/scenes/aortic_valve_2d.toml";
  ASSERT_EQ(run_quiet(valveflow_exe + " run " + scene + sets + " --out " + (dir / "one").string()), 0);
  ASSERT_EQ(
      run_quiet(clean_mpiexec + valveflow_exe + " run " + scene + sets + " --out " + (dir / "two").string()),
      0);
  ASSERT_EQ(run_quiet(clean_mpiexec + valveflow_exe + " run " + scene + sets + " --restart " +
                      (dir / "one" / "checkpoints" / "chk_00000480.h5").string() + " --out " +
                      (dir / "switched").string()),
            0);
  const std::string one = slurp(dir / "one" / "summary.json");
  for (const char* run : {"two", "switched"}) {
    const std::string s = slurp(dir / run / "summary.json");
    for (const char* k : {"valve.regurgitant_volume", "valve.closed_pressure_difference", "x_hi_model_P_Wk",
                          "leaflet_upper_centroid_y"})
      EXPECT_NEAR(json_number(s, k), json_number(one, k), 1e-3 * std::abs(json_number(one, k)))
          << run << " " << k;
  }
}

TEST(AorticValve3D, TheSceneRunsOnThreeLevelsAndRestartsBitForBit) {
  // The 3D scene at its coarsest (grid.n = 8: finest spacing 0.3125 cm) for two steps, and the same
  // from the checkpoint of step 1: the root and leaflets built, held, recorded and restarted.
  TempDir dir;
  const std::string sets = " --set grid.n=8 --set time.max_steps=2 --set output.checkpoint_interval=1";
  const std::string a = run_scene_summary("aortic_valve_3d", sets, dir / "a");
  EXPECT_EQ(json_number(a, "levels"), 3);
  EXPECT_EQ(json_number(a, "steps"), 2);
  // Little moves yet (the ventricle starts at 0.05 s, the aorta's pressurization at 0): the fibers
  // within 1e-3 of their rest lengths (measured: 1.3e-4).
  for (const char* f : {"circumferential", "radial", "root"}) {
    EXPECT_NEAR(json_number(a, std::string("valve.stretch.") + f + ".min"), 1.0, 1e-3) << f;
    EXPECT_NEAR(json_number(a, std::string("valve.stretch.") + f + ".max"), 1.0, 1e-3) << f;
  }
  const fs::path chk = dir / "a" / "checkpoints" / "chk_00000001.h5";
  ASSERT_TRUE(fs::exists(chk));
  ASSERT_EQ(run_quiet(valveflow_exe + " run " VALVEFLOW_SOURCE_DIR "/drivers/scenes/aortic_valve_3d.toml" +
                      sets + " --set output.progress_interval=0 --out " + (dir / "b").string() +
                      " --restart " + chk.string()),
            0);
  const std::string b = slurp(dir / "b" / "summary.json");
  EXPECT_EQ(json_string(b, "state_digest"), json_string(a, "state_digest"));
}

TEST(AorticValve3D, KeysOfOtherBuildersAndBadGeometryAreRefused) {
  TempDir dir;
  expect_refused("aortic_valve_3d", "--set structure.gap=0.1",
                 {"key 'structure.gap' does not apply to structure.kind = \"aortic_root\" (only to "
                  "aortic_leaflets mitral_leaflets)"},
                 dir.path());
  expect_refused("aortic_valve_3d", "--set 'structure[1].semi_axes=[1, 1, 1]'",
                 {"key 'structure[1].semi_axes' does not apply to structure.kind = \"aortic_leaflets\""},
                 dir.path());
  expect_refused("aortic_valve_3d", "--set structure[1].coaptation_height=2",
                 {"key 'structure[1].coaptation_height' = 2 must be below the sinus height 1.78"},
                 dir.path());
  expect_refused("aortic_valve_3d", "--set structure.stj_radius=4.8",
                 {"key 'structure.center': the root's wall reaches"}, dir.path());
  // A key at its default is reported at its table's kind line.
  int kind_line = 0;
  {
    std::ifstream in(VALVEFLOW_SOURCE_DIR "/drivers/scenes/mitral_valve_3d.toml");
    int n = 0;
    for (std::string line; std::getline(in, line);)
      if (++n, line == "kind = \"mitral_leaflets\"") kind_line = n;
  }
  ASSERT_GT(kind_line, 0);
  expect_refused("mitral_valve_3d", "--set grid.n=16 --set structure[1].gap=0",
                 {"mitral_valve_3d.toml:" + std::to_string(kind_line) +
                  ": the leaflets' gap 1 must be below half the radius 1.3"},
                 dir.path());
  expect_refused(
      "aortic_valve_3d", "--set grid.n=4",
      {"the leaflets' gap, by default a finest cell (0.625), must be below half the junction's radius"},
      dir.path());
}

TEST(MitralValve3D, TheSceneSettlesFromBeforeZeroAndRestartsBitForBit) {
  // The 3D mitral scene at grid.n = 32 (h = 0.5 cm, the leaflets 0.3 apart) for two steps of its
  // settling phase (from t = −0.015), and the same from the checkpoint of step 1.
  TempDir dir;
  const std::string sets =
      " --set grid.n=32 --set structure[1].gap=0.3 --set time.max_steps=2 --set output.checkpoint_interval=1";
  const std::string a = run_scene_summary("mitral_valve_3d", sets, dir / "a");
  EXPECT_EQ(json_number(a, "steps"), 2);
  EXPECT_LT(json_number(a, "t_end"), -0.01);
  for (const char* f : {"radial", "pipe"}) {
    EXPECT_NEAR(json_number(a, std::string("valve.stretch.") + f + ".min"), 1.0, 1e-3) << f;
    EXPECT_NEAR(json_number(a, std::string("valve.stretch.") + f + ".max"), 1.0, 1e-3) << f;
  }
  // The commissural fibers are slack in the closed valve (their rest lengths grow towards the free
  // edge: the posterior's free edge rests at its 2/3 of the annulus, about 1.6–1.8 × its closed
  // length).
  EXPECT_LT(json_number(a, "valve.stretch.circumferential.min"), 0.7);  // measured 0.637 at n = 32
  EXPECT_NEAR(json_number(a, "valve.stretch.circumferential.max"), 1.0, 1e-3);
  const fs::path chk = dir / "a" / "checkpoints" / "chk_00000001.h5";
  ASSERT_TRUE(fs::exists(chk));
  ASSERT_EQ(run_quiet(valveflow_exe + " run " VALVEFLOW_SOURCE_DIR "/drivers/scenes/mitral_valve_3d.toml" +
                      sets + " --set output.progress_interval=0 --out " + (dir / "b").string() +
                      " --restart " + chk.string()),
            0);
  EXPECT_EQ(json_string(slurp(dir / "b" / "summary.json"), "state_digest"), json_string(a, "state_digest"));
}

TEST(MitralValve3D, TheStructuresCommandWritesBothFormatsOfEveryStructure) {
  // `valveflow structures` builds the pipe and the valve as a run would and writes each as
  // valveflow's .h5 (node sets included) and IBAMR's files (families in comments; the chords' links
  // along the radial fibers merged): both read back to the same forces.
  TempDir dir;
  const auto out = dir / "structures";
  ASSERT_EQ(run_quiet(valveflow_exe + " structures " + scenes + "mitral_valve_3d.toml --out " + out.string()),
            0);
  for (const char* f : {"pipe.h5", "pipe.vertex", "pipe.spring", "pipe.target", "pipe.anchor", "valve.h5",
                        "valve.vertex", "valve.spring", "valve.target", "valve.anchor"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const auto h5 = valveflow::ib::read_structure_file<3>(out / "valve.h5");
  const auto ib = valveflow::ib::read_ibamr_structure<3>(out / "valve", "valve");
  EXPECT_EQ(h5.set("chordae_tips").size(), 14u);
  EXPECT_EQ(ib.families, h5.families);
  EXPECT_EQ(ib.size(), h5.size());
  EXPECT_LT(ib.springs.size(), h5.springs.size());  // the merged pairs
  const auto Fh = h5.forces(h5.X, 0.0), Fi = ib.forces(ib.X, 0.0);
  double worst = 0, scale = 0;
  for (int q = 0; q < h5.size(); ++q)
    for (int d = 0; d < 3; ++d) {
      worst = std::max(worst, std::abs(Fi[q][d] - Fh[q][d]));
      scale = std::max(scale, std::abs(Fh[q][d]));
    }
  EXPECT_LE(worst, 1e-9 * std::max(scale, 1.0));
  std::string err;
  EXPECT_EQ(
      run_err(valveflow_exe + " structures " + scenes + "taylor_green_2d.toml --out " + (dir / "x").string(),
              dir / "e", err),
      2);
  EXPECT_NE(err.find("the scene has no structure to write"), std::string::npos) << err;
}
