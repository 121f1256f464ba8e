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

TEST(BoundaryKeys, SineAndTableWaveformsScaleTheInflow) {
  testing::TempDir dir;
  dir.write("w.csv", "t,value\n0, 0\n0.5, 1\n1.0, 0.5\n");
  const std::string sine = kDiscIn + "waveform = \"sine\"\nsine = [1.0, 0.5, 2.0]\n" + kDiscOut;
  const Scene s1 = Scene::parse(box3(sine), (dir.path() / "a.toml").string());
  const auto b1 = scene_boundary<3>(s1, scene_geometry<3>(s1));
  EXPECT_NEAR(b1.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 0.5), 2.0 * 1.5, 1e-14);  // sin(π/2) = 1
  const std::string table = kDiscIn + "waveform = \"table\"\ntable = \"w.csv\"\n" + kDiscOut;
  const Scene s2 = Scene::parse(box3(table), (dir.path() / "a.toml").string());
  const auto b2 = scene_boundary<3>(s2, scene_geometry<3>(s2));
  EXPECT_NEAR(b2.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 0.25), 2.0 * 0.5, 1e-14);
  EXPECT_NEAR(b2.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 0.75), 2.0 * 0.75, 1e-14);
  EXPECT_NEAR(b2.velocity(0, 0, {0.0, 0.5, 0.5}, 0, 3.0), 2.0 * 0.5, 1e-14);  // end value held
  // A pressure waveform too.
  const std::string pw = kDiscIn + kDiscOut + "waveform = \"sine\"\nsine = [0.0, 1.0, 4.0]\n";
  const Scene s3 = Scene::parse(box3(pw), "scene.toml");
  const auto b3 = scene_boundary<3>(s3, scene_geometry<3>(s3));
  EXPECT_NEAR(b3.pressure(0, 1, {2.0, 0.5, 0.5}, 1.0), 5.0, 1e-14);
}

TEST(BoundaryKeys, TheResolvedSceneNamesTheWaveformTableByItsAbsolutePath) {
  // A run writes DIR/scene.toml; run again from DIR (another folder), it must read the same table.
  testing::TempDir dir;
  dir.write("w.csv", "t,value\n0, 0\n1.0, 1\n");
  const std::string table = kDiscIn + "waveform = \"table\"\ntable = \"w.csv\"\n" + kDiscOut;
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
  const std::string m = error_of(box3(kDiscIn + "waveform = \"table\"\ntable = \"nosuch.csv\"\n" + kDiscOut),
                                 "/tmp/x/scene.toml");
  EXPECT_TRUE(has(m, "/tmp/x/scene.toml:17: key 'boundary.x_lo.table': cannot read the waveform table")) << m;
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
