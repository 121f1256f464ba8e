// valveflow's structure files (ib/StructureFile.h): a structure with every kind of force survives a
// write and a read entry for entry (and with the same forces); each kind of bad file is an InputError
// naming the file and what is wrong.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <cmath>
#include <fstream>
#include <string>

#include "amr/Comm.h"
#include "amr/Error.h"
#include "amr/Hdf5.h"
#include "ib/StructureFile.h"
#include "tests/drivers/TempDir.h"

using namespace valveflow;
using namespace valveflow::ib;

namespace {

Structure<3> every_kind() {
  Structure<3> s;
  s.name = "leaflet";
  for (int q = 0; q < 5; ++q) s.X.push_back({0.1 * q, 0.5 + 0.01 * q * q, 0.3});
  const int chord = s.family("chordae");
  s.springs.push_back({0, 1, 2.0, 0.0});
  s.springs.push_back({1, 2, 3.0, 0.1, 1, {4.0}, chord, 0.12});
  s.beams.push_back({1, 2, 3, 0.5, {0.01, 0.0, -0.02}, chord});
  s.targets.push_back({4, 7.0, 0.25, {0.4, 0.6, 0.3}});
  s.anchors.push_back(0);
  s.check();
  return s;
}

std::string error_of(const std::filesystem::path& f) {
  try {
    read_structure_file<3>(f);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(StructureFile, AStructureSurvivesAWriteAndARead) {
  valveflow::driver::testing::TempDir dir;
  const Structure<3> s = every_kind();
  write_structure_file(dir.path() / "s.h5", s);
  const Structure<3> r = read_structure_file<3>(dir.path() / "s.h5");
  EXPECT_EQ(r.name, "leaflet");
  EXPECT_EQ(r.families, s.families);
  EXPECT_EQ(structure_record(r), structure_record(s));
  EXPECT_EQ(r.forces(r.X, 0.0), s.forces(s.X, 0.0));
  EXPECT_EQ(r.anchors, s.anchors);
}

TEST(StructureFile, BadFilesNameTheFileAndTheProblem) {
  valveflow::driver::testing::TempDir dir;
  const auto text = dir.path() / "text.h5";
  std::ofstream(text) << "not hdf5\n";
  EXPECT_NE(error_of(text).find("text.h5: not an HDF5 file"), std::string::npos) << error_of(text);
  EXPECT_NE(error_of(dir.path() / "none.h5").find("none.h5: cannot read"), std::string::npos);
  Structure<2> flat;
  flat.name = "flat";
  flat.X = {{0.1, 0.2}};
  write_structure_file(dir.path() / "two.h5", flat);
  EXPECT_NE(error_of(dir.path() / "two.h5").find("two.h5: a 2D structure; this scene is 3D"),
            std::string::npos)
      << error_of(dir.path() / "two.h5");
  // Entries edited in place: each breaks one rule.
  const auto edited = [&](const std::string& what, auto&& edit) {
    const auto f = dir.path() / (what + ".h5");
    write_structure_file(f, every_kind());
    {
      const amr::h5::QuietHdf5 quiet;
      hid_t h = H5Fopen(f.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      edit(h);
      H5Fclose(h);
    }
    return error_of(f);
  };
  const auto replace = [](const char* name, std::vector<double> v, std::vector<hsize_t> dims) {
    return [=](hid_t h) {
      H5Ldelete(h, name, H5P_DEFAULT);
      amr::h5::write_vector(h, name, v, dims, true);
    };
  };
  std::string e = edited("format", [](hid_t h) {
    H5Adelete(h, "format");
    amr::h5::write_attr(h, "format", std::string("something-else"));
  });
  EXPECT_NE(e.find("format 'something-else', not valveflow-structure"), std::string::npos) << e;
  e = edited("version", [](hid_t h) {
    H5Adelete(h, "version");
    amr::h5::write_attr(h, "version", 9);
  });
  EXPECT_NE(e.find("version 9 of the structure format; this build reads version 1"), std::string::npos) << e;
  e = edited("missing", [](hid_t h) { H5Ldelete(h, "beam.k", H5P_DEFAULT); });
  EXPECT_NE(e.find("missing.h5: the structure file has no dataset 'beam.k'"), std::string::npos) << e;
  e = edited("size", replace("spring.k", {1.0, 2.0, 3.0}, {3, 1}));
  EXPECT_NE(e.find("entry 'spring.k' holds 3 values, expected 2 × 1"), std::string::npos) << e;
  e = edited("whole", replace("spring.a", {0.5, 1.0}, {2, 1}));
  EXPECT_NE(e.find("entry 'spring.a' holds 0.5, not a whole number"), std::string::npos) << e;
  e = edited("range", replace("anchor", {7.0}, {1, 1}));
  EXPECT_NE(e.find("range.h5: structure 'leaflet': anchor 0 names node 7 of 5"), std::string::npos) << e;
  e = edited("family", replace("beam.family", {3.0}, {1, 1}));
  EXPECT_NE(e.find("beam 0 is of family 3; the structure has 2"), std::string::npos) << e;
  // Numbers that are not numbers and negative stiffnesses, refused before a step is taken.
  const double nan = std::nan("");
  std::vector<double> X;
  for (const auto& x : every_kind().X) X.insert(X.end(), x.begin(), x.end());
  X[4] = nan;
  e = edited("nan_x", replace("X", X, {5, 3}));
  EXPECT_NE(e.find("structure 'leaflet': node 1 has y = nan, not a number"), std::string::npos) << e;
  e = edited("nan_k", replace("spring.k", {2.0, nan}, {2, 1}));
  EXPECT_NE(e.find("spring 1 has k = nan, not a number"), std::string::npos) << e;
  e = edited("nan_rest", replace("spring.rest", {nan, 0.1}, {2, 1}));
  EXPECT_NE(e.find("spring 0 has rest = nan, not a number"), std::string::npos) << e;
  e = edited("negative_k", replace("spring.k", {2.0, -3.0}, {2, 1}));
  EXPECT_NE(e.find("spring 1 has k = -3, which must not be negative"), std::string::npos) << e;
  e = edited("negative_target", replace("target.k", {-7.0}, {1, 1}));
  EXPECT_NE(e.find("target 0 has k = -7, which must not be negative"), std::string::npos) << e;
}

TEST(StructureFile, NodeSetsSurviveAWriteAndAReadAndBadOnesAreRefused) {
  valveflow::driver::testing::TempDir dir;
  Structure<3> s = every_kind();
  s.add_to_set("free_edge", {4, 2, 3, 2});
  s.add_to_set("attachment", {0});
  EXPECT_EQ(s.sets.at("free_edge"), (std::vector<int>{2, 3, 4}));  // sorted, each once
  write_structure_file(dir.path() / "s.h5", s);
  const Structure<3> r = read_structure_file<3>(dir.path() / "s.h5");
  EXPECT_EQ(r.sets, s.sets);
  EXPECT_EQ(r.set("free_edge"), (std::vector<int>{2, 3, 4}));
  try {
    r.set("chordae");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no node set 'chordae' (it has attachment, free_edge)"),
              std::string::npos)
        << e.what();
  }
  // A file of the format before node sets (no "sets" attribute) has none.
  {
    const auto f = dir.path() / "old.h5";
    write_structure_file(f, every_kind());
    hid_t h = H5Fopen(f.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    H5Adelete(h, "sets");
    H5Fclose(h);
  }
  EXPECT_TRUE(read_structure_file<3>(dir.path() / "old.h5").sets.empty());
  // A set naming a node the structure lacks, and a set name that is not one.
  Structure<3> bad = every_kind();
  bad.sets["tips"] = {7};
  EXPECT_THROW(bad.check(), InputError);
  write_structure_file(dir.path() / "bad.h5", bad);
  EXPECT_NE(error_of(dir.path() / "bad.h5").find("node set 'tips' names node 7 of 5"), std::string::npos)
      << error_of(dir.path() / "bad.h5");
  // A set stored out of order or with a node twice reads back sorted, each node once.
  Structure<3> loose = every_kind();
  loose.sets["tips"] = {3, 1, 3};
  write_structure_file(dir.path() / "loose.h5", loose);
  EXPECT_EQ(read_structure_file<3>(dir.path() / "loose.h5").set("tips"), (std::vector<int>{1, 3}));
  Structure<3> named = every_kind();
  named.sets["a b"] = {1};
  EXPECT_THROW(named.check(), InputError);
}
