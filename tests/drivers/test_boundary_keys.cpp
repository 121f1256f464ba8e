// The boundary.* scene keys: what they build (regions, profiles, waveforms, the flux of a parabolic
// disc inflow at second order in h) and the message of each kind of bad input, with its key and line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "amr/Error.h"
#include "drivers/BoundaryKeys.h"
#include "drivers/Scene.h"
#include "drivers/SceneHierarchy.h"
#include "tests/drivers/TempDir.h"
#include "tests/support/input_error.h"

namespace valveflow::driver {
namespace {

using valveflow::testing::input_error;

// A 3D box [0,2]×[0,1]×[0,1] taking boundary keys, with `extra` appended.
std::string box3(const std::string& extra, int n = 32) {
  return "scene = \"fluid\"\ndim = 3\n[domain]\nlo = [0.0, 0.0, 0.0]\nhi = [2.0, 1.0, 1.0]\n"
         "periodic = [false, false, false]\n[grid]\nn = " +
         std::to_string(n) + "\n" + extra;
}

const std::string kDiscIn =
    "[boundary.x_lo]\nkind = \"velocity\"\nregion = \"disc\"\ncenter = [0.5, 0.5]\nradius = 0.3\n"
    "speed = 2.0\nprofile = \"parabolic\"\n";
const std::string kDiscOut =
    "[boundary.x_hi]\nkind = \"pressure\"\nregion = \"disc\"\ncenter = [0.5, 0.5]\nradius = 0.3\n"
    "pressure = 5.0\n";

std::string error_of(const std::string& text, const std::string& source = "scene.toml") {
  return input_error([&] { Scene::parse(text, source); });
}

bool has(const std::string& msg, const std::string& part) { return msg.find(part) != std::string::npos; }

}  // namespace

TEST(BoundaryKeys, DiscInflowAndPressureDiscBuildTheirRegionsWithWallsAround) {
  const Scene s = Scene::parse(box3(kDiscIn + kDiscOut), "scene.toml");
  const auto g = scene_geometry<3>(s);
  const auto bc = scene_boundary<3>(s, g);
  using fluid::BoundaryKind;
  EXPECT_EQ(bc.kind(0, 0, {0.0, 0.5, 0.5}), BoundaryKind::velocity);
  EXPECT_EQ(bc.kind(0, 0, {0.0, 0.9, 0.5}), BoundaryKind::wall);
  EXPECT_EQ(bc.kind(0, 1, {2.0, 0.5, 0.6}), BoundaryKind::traction);
  EXPECT_EQ(bc.kind(1, 0, {1.0, 0.0, 0.5}), BoundaryKind::wall);
  // Peak 2 at the centre, 2 (1 − (0.15/0.3)²) = 1.5 at r = 0.15, along +x into the domain.
  EXPECT_DOUBLE_EQ(bc.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 0.0), 2.0);
  EXPECT_DOUBLE_EQ(bc.velocity(0, 0, {0.0, 0.65, 0.5}, 0, 0.0), 1.5);
  EXPECT_DOUBLE_EQ(bc.velocity(0, 0, {0.0, 0.65, 0.5}, 1, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(bc.pressure(0, 1, {2.0, 0.5, 0.5}, 0.0), 5.0);
  EXPECT_TRUE(bc.has_traction());
}

TEST(BoundaryKeys, ParabolicDiscInflowFluxConvergesAtSecondOrderToHalfPeakTimesArea) {
  // ∫ U (1 − r²/R²) dA = π R² U / 2 over the disc; the face sum is the midpoint rule on the cells.
  const double exact = M_PI * 0.3 * 0.3 * 2.0 / 2.0;
  std::vector<double> err;
  for (int n : {32, 64, 128, 256}) {
    const Scene s = Scene::parse(box3(kDiscIn + kDiscOut, n), "scene.toml");
    const auto bc = scene_boundary<3>(s, scene_geometry<3>(s));
    err.push_back(std::abs(-bc.net_outflow(0.0) - exact));
  }
  std::printf("disc flux errors %.3e %.3e %.3e %.3e\n", err[0], err[1], err[2], err[3]);
  // h = 1/16 … 1/128 on the face. The midpoint rule's leading error is (h²/24) ∫ ∇²f dA = π U h²/6
  // for f = U (1 − r²/R²); the cells the rim cuts add an error of the same order but of irregular sign,
  // so single ratios scatter (measured 2.7e-4, 3.0e-4, 3.5e-5, 2.9e-7): the test bounds every error by
  // that O(h²) estimate instead of fitting an order.
  for (std::size_t k = 0; k < err.size(); ++k) {
    const double h = (1.0 / 16) / std::pow(2.0, static_cast<double>(k));
    EXPECT_LT(err[k], M_PI * 2.0 * h * h / 6) << k;
  }
}

TEST(BoundaryKeys, FormulaAndTableTimeFactorsScaleTheInflowAndRepeatEveryPeriod) {
  testing::TempDir dir;
  dir.write("w.csv", "t,value\n0, 0\n0.5, 1\n1.0, 0.5\n");
  const std::string sine = kDiscIn + "waveform = \"1 + 0.5*sin(2*pi*t/2)\"\n" + kDiscOut;
  const Scene s1 = Scene::parse(box3(sine), (dir.path() / "a.toml").string());
  const auto b1 = scene_boundary<3>(s1, scene_geometry<3>(s1));
  EXPECT_NEAR(b1.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 0.5), 2.0 * 1.5, 1e-14);  // sin(π/2) = 1
  const std::string table = kDiscIn + "table = \"w.csv\"\n" + kDiscOut;
  const Scene s2 = Scene::parse(box3(table), (dir.path() / "a.toml").string());
  const auto b2 = scene_boundary<3>(s2, scene_geometry<3>(s2));
  EXPECT_NEAR(b2.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 0.25), 2.0 * 0.5, 1e-14);
  EXPECT_NEAR(b2.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 0.75), 2.0 * 0.75, 1e-14);
  EXPECT_NEAR(b2.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 3.0), 2.0 * 0.5, 1e-14);  // end value held
  // The same table every 1.2 s: t = 1.45 is 0.25 into the second period.
  const Scene s4 = Scene::parse(box3(kDiscIn + "table = \"w.csv\"\nperiod = 1.2\n" + kDiscOut),
                                (dir.path() / "a.toml").string());
  const auto b4 = scene_boundary<3>(s4, scene_geometry<3>(s4));
  EXPECT_NEAR(b4.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 1.45), 2.0 * 0.5, 1e-12);
  // A pressure time factor too, with the scene's own functions and mmHg.
  const std::string pw = kDiscIn + kDiscOut + "waveform = \"ramp(t, 0, 2)*mmHg\"\n";
  const Scene s3 = Scene::parse(box3(pw), "scene.toml");
  const auto b3 = scene_boundary<3>(s3, scene_geometry<3>(s3));
  EXPECT_NEAR(b3.pressure(0, 1, {2.0, 0.5, 0.5}, 1.0), 5.0 * 0.5 * 1333.224, 1e-9);
}

TEST(BoundaryKeys, AFlowRateScalesTheProfileToCarryIt) {
  // 3 cm^3/s through the parabolic disc, times a ramp: the discrete inflow is exactly that.
  const std::string q =
      "[boundary.x_lo]\nkind = \"velocity\"\nregion = \"disc\"\ncenter = [0.5, 0.5]\n"
      "radius = 0.3\nflow_rate = 3.0\nprofile = \"parabolic\"\nwaveform = \"ramp(t, 0, 1)\"\n";
  for (int n : {16, 32}) {
    const Scene s = Scene::parse(box3(q + kDiscOut, n), "scene.toml");
    const auto bc = scene_boundary<3>(s, scene_geometry<3>(s));
    EXPECT_NEAR(-bc.net_outflow(0.5), 1.5, 1e-12) << n;
    EXPECT_NEAR(-bc.net_outflow(2.0), 3.0, 1e-12) << n;
  }
  // The whole face, uniform, in 2D: speed = Q / height.
  const std::string two =
      "scene = \"fluid\"\n[domain]\nlo = [0.0, 0.0]\nhi = [4.0, 2.0]\nperiodic = [false, false]\n"
      "[grid]\nn = 16\n[boundary.x_lo]\nkind = \"velocity\"\nflow_rate = 6.0\n"
      "[boundary.x_hi]\nkind = \"pressure\"\n";
  const Scene s2 = Scene::parse(two, "scene.toml");
  const auto b2 = scene_boundary<2>(s2, scene_geometry<2>(s2));
  EXPECT_NEAR(b2.velocity(0, 0, {0.0, 1.0}, 0, 0.0), 3.0, 1e-12);
}

TEST(BoundaryKeys, AVelocityFormulaGivesTheVelocityInXAndT) {
  const std::string f =
      "[boundary.x_lo]\nkind = \"velocity\"\nregion = \"disc\"\ncenter = [0.5, 0.5]\nradius = 0.3\n"
      "velocity_formula = [\"2*ramp(t, 0, 1)\", \"0.1*sin(2*pi*y)\", \"0\"]\n";
  const Scene s = Scene::parse(box3(f + kDiscOut), "scene.toml");
  const auto bc = scene_boundary<3>(s, scene_geometry<3>(s));
  EXPECT_NEAR(bc.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 0.25), 0.5, 1e-14);
  EXPECT_NEAR(bc.velocity(0, 0, {0.0, 0.625, 0.5}, 1, 0.25), 0.1 * std::sin(2 * M_PI * 0.625), 1e-14);
  std::string m = error_of(box3(f + "profile = \"parabolic\"\n" + kDiscOut));
  EXPECT_TRUE(has(m, "key 'boundary.x_lo.profile' does not apply with 'boundary.x_lo.velocity_formula'"))
      << m;
  m = error_of(box3(kDiscIn + "flow_rate = 2.0\n" + kDiscOut));
  EXPECT_TRUE(has(m, "keys 'boundary.x_lo.speed' and 'boundary.x_lo.flow_rate' both set")) << m;
}

TEST(BoundaryKeys, OldWaveformNamesAndBadTimeFactorsAreErrorsNamingTheKey) {
  std::string m = error_of(box3(kDiscIn + "waveform = \"sine\"\n" + kDiscOut));
  EXPECT_TRUE(has(m, "scene.toml:16: key 'boundary.x_lo.waveform' is a formula in t now")) << m;
  m = error_of(box3(kDiscIn + "waveform = \"sinn(t)\"\n" + kDiscOut));
  EXPECT_TRUE(has(m, "key 'boundary.x_lo.waveform': unknown function 'sinn'")) << m;
  m = error_of(box3(kDiscIn + "period = 0.8\n" + kDiscOut));
  EXPECT_TRUE(has(m, "key 'boundary.x_lo.period' repeats the time factor")) << m;
  m = error_of(box3(kDiscIn + "waveform = \"t\"\ntable = \"w.csv\"\n" + kDiscOut));
  EXPECT_TRUE(has(m, "keys 'boundary.x_lo.waveform' and 'boundary.x_lo.table' both set")) << m;
}

TEST(BoundaryKeys, TheResolvedSceneNamesTheWaveformTableByItsAbsolutePath) {
  // A run writes DIR/scene.toml; run again from DIR (another folder), it must read the same table.
  testing::TempDir dir;
  dir.write("w.csv", "t,value\n0, 0\n1.0, 1\n");
  const std::string table = kDiscIn + "table = \"w.csv\"\n" + kDiscOut;
  const Scene first = Scene::parse(box3(table), (dir.path() / "a.toml").string());
  const std::string resolved = first.to_toml();
  EXPECT_TRUE(has(resolved, "table = \"" + (dir.path() / "w.csv").string() + "\"")) << resolved;
  const Scene again = Scene::parse(resolved, (dir.path() / "run" / "scene.toml").string());
  EXPECT_EQ(again.get_file("boundary.x_lo.table"), dir.path() / "w.csv");
  const auto b = scene_boundary<3>(again, scene_geometry<3>(again));
  EXPECT_NEAR(b.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 0.5), 2.0 * 0.5, 1e-14);
}

TEST(BoundaryKeys, RegionOutsideItsFaceIsAnErrorNamingKeyAndLine) {
  const std::string bad =
      "[boundary.x_lo]\nkind = \"velocity\"\nregion = \"disc\"\ncenter = [0.9, 0.5]\nradius = 0.3\nspeed = "
      "1.0\n" +
      kDiscOut;
  const std::string m = error_of(box3(bad));
  EXPECT_TRUE(has(m, "scene.toml:10: key 'boundary.x_lo'")) << m;
  EXPECT_TRUE(has(m, "not a non-empty part of its side")) << m;
}

TEST(BoundaryKeys, UnknownFaceNameIsAnErrorWithASuggestion) {
  const std::string m = error_of(box3("[boundary.x_low]\nkind = \"wall\"\n"));
  EXPECT_TRUE(has(m, "scene.toml:9: unknown table [boundary.x_low]")) << m;
  EXPECT_TRUE(has(m, "did you mean [boundary.x_lo]")) << m;
}

TEST(BoundaryKeys, ZFaceInTwoDimensionsIsAnError) {
  const std::string text =
      "scene = \"fluid\"\n[domain]\nperiodic = [false, false]\n[boundary.z_hi]\nkind = \"velocity\"\n";
  const std::string m = error_of(text);
  EXPECT_TRUE(has(m, "scene.toml:5: key 'boundary.z_hi.kind': face z_hi does not exist in 2D")) << m;
}

TEST(BoundaryKeys, NetInflowThroughAClosedBoxIsAnError) {
  const std::string m = error_of(box3(kDiscIn));
  EXPECT_TRUE(has(m, "scene.toml:10: key 'boundary.x_lo'")) << m;
  EXPECT_TRUE(has(m, "net outflow")) << m;
  // Balanced inflow and outflow through two velocity discs is accepted.
  const std::string out =
      "[boundary.x_hi]\nkind = \"velocity\"\nregion = \"disc\"\ncenter = [0.5, 0.5]\n"
      "radius = 0.3\nspeed = -2.0\nprofile = \"parabolic\"\n";
  EXPECT_EQ(error_of(box3(kDiscIn + out)), "");
}

TEST(BoundaryKeys, MissingWaveformFileIsAnErrorNamingTheKey) {
  const std::string m = error_of(box3(kDiscIn + "table = \"nosuch.csv\"\n" + kDiscOut), "/tmp/x/scene.toml");
  EXPECT_TRUE(has(m, "/tmp/x/scene.toml:16: key 'boundary.x_lo.table': cannot read the table")) << m;
  EXPECT_TRUE(has(m, "nosuch.csv")) << m;
}

TEST(BoundaryKeys, KeysThatDoNotApplyAreErrors) {
  // A pressure face has no speed.
  std::string m = error_of(box3(kDiscIn + kDiscOut + "speed = 1.0\n"));
  EXPECT_TRUE(has(m, "key 'boundary.x_hi.speed' does not apply to a face of kind \"pressure\"")) << m;
  // A disc needs two tangential coordinates in 3D.
  m = error_of(
      box3("[boundary.x_lo]\nkind = \"pressure\"\nregion = \"disc\"\ncenter = [0.5]\nradius = 0.2\n"));
  EXPECT_TRUE(has(m, "scene.toml:12: key 'boundary.x_lo.center' must have 2 entries")) << m;
  // A scene kind that builds its own boundaries takes no boundary keys.
  m = error_of("scene = \"demo_blob\"\n[boundary.x_lo]\nkind = \"pressure\"\n");
  EXPECT_TRUE(
      has(m, "scene.toml:3: key 'boundary.x_lo.kind': scene kind 'demo_blob' sets its own boundaries"))
      << m;
}

TEST(BoundaryKeys, BadBoundaryThroughTheExecutableExitsTwoAndWritesNothing) {
  testing::TempDir dir;
  const auto file = dir.write("bad.toml", box3(kDiscIn));
  const auto out = dir.path() / "out";
  const std::string cmd = std::string(VALVEFLOW_BINARY_DIR "/valveflow run ") + file.string() + " --out " +
                          out.string() + " > " + (dir.path() / "log").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  EXPECT_FALSE(std::filesystem::exists(out));
}

}  // namespace valveflow::driver

namespace valveflow::driver {

TEST(BoundaryKeys, OutsidePressureMakesTheRestOfTheFaceTractionFreeWithAWallBandAroundTheRegion) {
  const std::string in =
      "[boundary.x_lo]\nkind = \"velocity\"\nregion = \"rectangle\"\nlo = [0.25, 0.25]\nhi = [0.75, 0.75]\n"
      "speed = 1.0\noutside = \"pressure\"\nwall_band = 0.1\n";
  const Scene s = Scene::parse(box3(in), "scene.toml");
  const auto bc = scene_boundary<3>(s, scene_geometry<3>(s));
  using fluid::BoundaryKind;
  EXPECT_EQ(bc.kind(0, 0, {0.0, 0.5, 0.5}), BoundaryKind::velocity);
  EXPECT_EQ(bc.kind(0, 0, {0.0, 0.8, 0.5}), BoundaryKind::wall);  // in the band
  EXPECT_EQ(bc.kind(0, 0, {0.0, 0.5, 0.2}), BoundaryKind::wall);  // in the band
  EXPECT_EQ(bc.kind(0, 0, {0.0, 0.9, 0.5}), BoundaryKind::traction);
  EXPECT_EQ(bc.kind(0, 0, {0.0, 0.05, 0.05}), BoundaryKind::traction);
  EXPECT_EQ(bc.kind(0, 1, {2.0, 0.5, 0.5}), BoundaryKind::wall);  // the other faces as before
  EXPECT_DOUBLE_EQ(bc.pressure(0, 0, {0.0, 0.9, 0.5}, 0.0), 0.0);
  EXPECT_TRUE(bc.has_traction());
  // No band: the region meets zero pressure directly.
  const Scene s2 = Scene::parse(box3(in.substr(0, in.find("wall_band"))), "scene.toml");
  const auto bc2 = scene_boundary<3>(s2, scene_geometry<3>(s2));
  EXPECT_EQ(bc2.kind(0, 0, {0.0, 0.8, 0.5}), BoundaryKind::traction);
}

TEST(BoundaryKeys, WallBandNeedsOutsidePressureAndOutsideNeedsARegion) {
  std::string m = error_of(box3(
      "[boundary.x_lo]\nkind = \"velocity\"\nregion = \"rectangle\"\nlo = [0.25, 0.25]\nhi = [0.75, 0.75]\n"
      "speed = 1.0\nwall_band = 0.1\n[boundary.x_hi]\nkind = \"pressure\"\n"));
  EXPECT_TRUE(has(m, "key 'boundary.x_lo.wall_band' applies only with boundary.x_lo.outside = \"pressure\""))
      << m;
  m = error_of(box3("[boundary.x_lo]\nkind = \"velocity\"\nspeed = 1.0\noutside = \"pressure\"\n"));
  EXPECT_TRUE(has(m, "key 'boundary.x_lo.outside' does not apply to region \"whole\"")) << m;
}

}  // namespace valveflow::driver
