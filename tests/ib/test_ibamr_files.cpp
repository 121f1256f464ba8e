// IBAMR's structure files (ib/IbamrFiles.h): a circle in regression_data/ibamr reads into the nodes,
// springs and target it holds (and, as a membrane, holds the Laplace pressure jump like the circle
// built in C++); every kind of bad input is an InputError naming the file and the line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "amr/Error.h"
#include "ib/IbamrFiles.h"
#include "tests/drivers/TempDir.h"

using namespace valveflow;
using namespace valveflow::ib;

namespace {
const std::string kCircle = VALVEFLOW_SOURCE_DIR "/regression_data/ibamr/circle64";

std::string error_of(const valveflow::driver::testing::TempDir& dir, const std::string& vertex,
                     const std::string& spring = "", const std::string& target = "",
                     const std::string& anchor = "", const std::string& beam = "") {
  const auto base = dir.path() / "s";
  std::ofstream(base.string() + ".vertex") << vertex;
  for (const auto& [ext, text] :
       {std::pair{".spring", spring}, {".target", target}, {".anchor", anchor}, {".beam", beam}}) {
    const std::string f = base.string() + ext;
    std::filesystem::remove(f);
    if (!text.empty()) std::ofstream(f) << text;
  }
  try {
    read_ibamr_structure<2>(base, "s");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}
}  // namespace

TEST(IbamrFiles, ReadsTheCircleWithItsSpringsAndTarget) {
  const Structure<2> s = read_ibamr_structure<2>(kCircle, "circle");
  ASSERT_EQ(s.size(), 64);
  ASSERT_EQ(s.springs.size(), 64u);
  ASSERT_EQ(s.targets.size(), 1u);
  EXPECT_NEAR(s.X[0][0], 0.75, 1e-15);
  EXPECT_NEAR(s.X[16][1], 0.75, 1e-15);
  EXPECT_EQ(s.springs[63].a, 63);
  EXPECT_EQ(s.springs[63].b, 0);
  EXPECT_NEAR(s.springs[0].k, 64 / (2 * M_PI * 0.25), 1e-12);
  EXPECT_EQ(s.targets[0].node, 0);
  EXPECT_EQ(s.targets[0].k, 100.0);
  EXPECT_EQ(s.targets[0].X0, s.X[0]);
  // The same structure as the C++ builder makes, spring for spring.
  const Structure<2> b = ellipse("b", {0.5, 0.5}, 0.25, 0.25, 64, 1.0);
  for (int q = 0; q < 64; ++q) {
    EXPECT_NEAR(s.X[q][0], b.X[q][0], 1e-15);
    EXPECT_NEAR(s.X[q][1], b.X[q][1], 1e-15);
    EXPECT_NEAR(s.springs[q].k, b.springs[q].k, 1e-12);
  }
  EXPECT_NO_THROW(check_inside(s, amr::Geometry<2>(amr::Box<2>({0, 0}, {15, 15}), {0, 0}, {1, 1})));
  EXPECT_THROW(check_inside(s, amr::Geometry<2>(amr::Box<2>({0, 0}, {15, 15}), {0, 0}, {0.7, 1})),
               InputError);
}

TEST(IbamrFiles, BadInputNamesTheFileAndLine) {
  valveflow::driver::testing::TempDir dir;
  const std::string v3 = "3\n0 0\n0.5 0.5 # c\n1 1\n";
  struct Case {
    std::string vertex, spring, target, anchor, expect, beam = "";
  };
  for (const Case& c : {
           Case{"", "", "", "", "s.vertex:1: the file is empty"},
           Case{"3\n0 0\n1 1\n", "", "", "", "s.vertex:3: the first line says 3 entries, the file has 2"},
           Case{"2\n0 0\n1 1\n2 2\n", "", "", "",
                "s.vertex:4: the first line says 2 entries, the file has 3"},
           Case{"2\n0 0\n1 x\n", "", "", "", "s.vertex:3: coordinate 'x' is not a number"},
           Case{"2\n0 0\n1\n", "", "", "", "s.vertex:3: expected 2 coordinates"},
           Case{"two\n0 0\n", "", "", "", "s.vertex:1: the first line must hold the number"},
           Case{v3, "1\n0 3 1.0 0.0\n", "", "",
                "s.spring:2: node 3 is out of range: the structure has nodes 0 to 2"},
           Case{v3, "1\n0 -1 1.0 0.0\n", "", "", "s.spring:2: node -1 is out of range"},
           Case{v3, "1\n1 1 1.0 0.0\n", "", "", "s.spring:2: the spring joins node 1 to itself"},
           Case{v3, "2\n0 1 1.0 0.0\n1 0 2.0 0.0\n", "", "",
                "s.spring:3: the spring between nodes 1 and 0 is listed twice"},
           Case{v3, "1\n0 1 0.0 0.0\n", "", "", "s.spring:2: the stiffness must be positive"},
           Case{v3, "1\n0 1 -2 0.0\n", "", "", "s.spring:2: the stiffness must be positive"},
           Case{v3, "1\n0 1 1.0 -1\n", "", "", "s.spring:2: the rest length must be ≥ 0"},
           Case{v3, "1\n0 1 1.0 0.0 3\n", "", "",
                "s.spring:2: spring law 3 is not known; the laws are 0 (linear), 1 (exponential), 2 (cable)"},
           Case{v3, "1\n0 1 1.0 0.5 1\n", "", "",
                "s.spring:2: spring law 1 (exponential) takes 1 parameter(s), found 0"},
           Case{v3, "1\n0 1 1.0 0.5 1 -2\n", "", "",
                "s.spring:2: the exponential law's parameter a must be > 0"},
           Case{v3, "1\n0 1 1.0 0.0 1 2\n", "", "",
                "s.spring:2: the exponential law needs a rest length > 0"},
           Case{v3, "1\n0 1 1.0 0.0 0 2\n", "", "",
                "s.spring:2: spring law 0 (linear) takes 0 parameter(s), found 1"},
           Case{v3, "", "", "", "s.beam:2: a beam needs three different nodes", "1\n0 1 1 2.0\n"},
           Case{v3, "", "", "", "s.beam:2: the reference curvature has 2 components, found 1",
                "1\n0 1 2 2.0 0.1\n"},
           Case{v3, "", "", "", "s.beam:2: the stiffness must be positive", "1\n0 1 2 0\n"},
           Case{v3, "", "", "", "s.beam:2: node 4 is out of range", "1\n0 1 4 1\n"},
           Case{v3, "", "", "", "s.beam:3: node 1 is the middle of two beams", "2\n0 1 2 1\n2 1 0 1\n"},
           Case{v3, "1\n0 1 1.0\n", "", "", "s.spring:2: expected a b stiffness rest_length"},
           Case{v3, "1\n0.5 1 1.0 0.0\n", "", "", "s.spring:2: node '0.5' is not a whole number"},
           Case{v3, "", "2\n0 1.0\n0 2.0\n", "", "s.target:3: node 0 is a target twice"},
           Case{v3, "", "1\n0 -1.0\n", "", "s.target:2: the stiffness must be positive"},
           Case{v3, "", "1\n0 1.0 -0.5\n", "", "s.target:2: the damping must be ≥ 0, found -0.5"},
           Case{v3, "", "", "1\n5\n", "s.anchor:2: node 5 is out of range"},
           Case{v3, "", "", "2\n1\n1\n", "s.anchor:3: node 1 is anchored twice"},
       }) {
    const std::string e = error_of(dir, c.vertex, c.spring, c.target, c.anchor, c.beam);
    EXPECT_NE(e.find(c.expect), std::string::npos) << "expected: " << c.expect << "\n got: " << e;
  }
  EXPECT_NE(error_of(dir, "1 ! one\n% only comments and blank lines around\n\n0.5 0.5\n").find("no error"),
            std::string::npos);
  try {
    read_ibamr_structure<2>(dir.path() / "missing", "m");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.vertex: cannot read"), std::string::npos) << e.what();
  }
}

TEST(IbamrFiles, AWrittenStructureReadsBackWithItsFamiliesAndForces) {
  // Every kind a structure file can hold but node sets: springs of two families and three laws,
  // beams (one curved), a damped target, an anchor; and two springs joining the same nodes (the
  // mitral valve's chords run along its radial fibers), merged into one of the summed stiffness.
  valveflow::driver::testing::TempDir dir;
  Structure<3> s;
  s.name = "net";
  for (int q = 0; q < 6; ++q) s.X.push_back({0.1 * q, 0.2 + 0.01 * q * q, 0.3 - 0.02 * q});
  const int chord = s.family("chordae");
  s.springs.push_back({0, 1, 2.0, 0.1});
  s.springs.push_back({1, 2, 3.0, 0.1, 1, {4.0}, chord, 0.1});
  s.springs.push_back({2, 3, 5.0, 0.05, 2, {}, chord, 0.05});
  s.springs.push_back({3, 2, 1.5, 0.05, 2, {}, chord, 0.05});  // the same pair, the same cable
  s.beams.push_back({1, 2, 3, 0.5, {0.01, 0.0, -0.02}, chord});
  s.beams.push_back({3, 4, 5, 0.25, {}, 0});
  s.targets.push_back({4, 7.0, 0.25, s.X[4]});
  s.anchors.push_back(0);
  ASSERT_NO_THROW(s.check());
  write_ibamr_structure<3>(dir.path() / "net", s);
  const Structure<3> r = read_ibamr_structure<3>(dir.path() / "net", "net");
  EXPECT_EQ(r.families, s.families);
  ASSERT_EQ(r.springs.size(), 3u);
  EXPECT_EQ(r.springs[2].k, 6.5);
  EXPECT_EQ(r.springs[2].family, chord);
  EXPECT_EQ(r.beams[0].family, chord);
  EXPECT_EQ(r.anchors, s.anchors);
  const auto Fs = s.forces(s.X, 0.0), Fr = r.forces(r.X, 0.0);
  for (int q = 0; q < s.size(); ++q)
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(Fr[q][d], Fs[q][d], 1e-12 * (1 + std::abs(Fs[q][d]))) << q;
  // What the format cannot hold is refused, naming the structure.
  Structure<3> bad = s;
  bad.springs.push_back({1, 0, 1.0, 0.2});  // the pair (0, 1) again, another rest length
  EXPECT_THROW(write_ibamr_structure<3>(dir.path() / "bad", bad), InputError);
  Structure<3> moved = s;
  moved.X[4][0] += 0.01;  // the target no longer at its node
  EXPECT_THROW(write_ibamr_structure<3>(dir.path() / "moved", moved), InputError);
  // Written again without targets and beams into the same place: the old files go.
  Structure<3> bare = s;
  bare.targets.clear();
  bare.beams.clear();
  write_ibamr_structure<3>(dir.path() / "net", bare);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "net.target"));
  EXPECT_TRUE(read_ibamr_structure<3>(dir.path() / "net", "net").targets.empty());
}
