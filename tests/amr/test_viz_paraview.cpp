// Visualization files have the structure ParaView 5.11 expects (checked with the HDF5 C API), and,
// when pvpython is installed, ParaView's own readers open them and see the expected cells, points,
// blanked (covered) coarse cells, time steps and array ranges.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "amr/Hdf5.h"
#include "amr/VizOutput.h"

using namespace valveflow;
using namespace valveflow::amr;
namespace fs = std::filesystem;

namespace {
// One directory per test, since ctest runs the tests of this file concurrently.
fs::path out_dir(const std::string& test) {
  const fs::path dir = fs::path(VALVEFLOW_BINARY_DIR) / "test_output" / "viz" / test;
  fs::create_directories(dir);
  return dir;
}

template <int D>
Level<D> make_level(const Geometry<D>& g, BoxList<D> boxes, int ratio) {
  Level<D> lev;
  lev.geom = g;
  lev.layout = Layout<D>(std::move(boxes));
  lev.owners.assign(lev.layout.size(), 0);
  lev.ratio = ratio;
  lev.comm = Comm::self();
  return lev;
}

// Two levels on [0,1]^D: level 0 is 16^D (2D) or 8^D (3D) cells in two boxes; level 1 (ratio 2)
// covers the middle half of the domain along every axis.
template <int D>
std::vector<Level<D>> amr_levels() {
  const int n = D == 2 ? 16 : 8;
  std::array<double, D> lo{}, hi{};
  hi.fill(1.0);
  Geometry<D> g0(Box<D>(IntVect<D>::zero(), IntVect<D>::constant(n - 1)), lo, hi);
  Box<D> left = g0.domain, right = g0.domain;
  left.hi[0] = n / 2 - 1;
  right.lo[0] = n / 2;
  Box<D> fine(IntVect<D>::constant(n / 2), IntVect<D>::constant(3 * n / 2 - 1));
  return {make_level(g0, {left, right}, 1), make_level(g0.refine(2), {fine}, 2)};
}

// u = x + 2 y (+ 3 z) at cell centres; vel has D components, vel_c = c + x.
template <int D>
double u_exact(const std::array<double, D>& x) {
  double v = 0;
  for (int d = 0; d < D; ++d) v += (d + 1) * x[d];
  return v;
}

template <int D>
void write_amr(const std::string& path, std::optional<double> time = std::nullopt) {
  const auto levels = amr_levels<D>();
  std::vector<LevelData<D>> u, vel;
  for (const auto& lev : levels) {
    u.emplace_back(lev.layout, lev.owners, 1, 1, lev.comm);
    vel.emplace_back(lev.layout, lev.owners, D, 0, lev.comm);
    u.back().set(lev.geom, [](const std::array<double, D>& x, int) { return u_exact<D>(x); });
    vel.back().set(lev.geom, [](const std::array<double, D>& x, int c) { return c + x[0]; });
  }
  write_vtkhdf_amr<D>(path, levels, {{"u", {&u[0], &u[1]}}, {"vel", {&vel[0], &vel[1]}}}, time);
}

// A uniform grid of nx x ny (x nz) cells with u = i + 10 j + 100 k + offset (cell indices).
template <int D>
void write_uniform(const std::string& path, double offset, double time) {
  const std::array<int, 3> n = {8, 6, 4};
  Box<D> dom;
  std::array<double, D> lo{}, hi{};
  for (int d = 0; d < D; ++d) {
    dom.lo[d] = 0;
    dom.hi[d] = n[d] - 1;
    lo[d] = -1.0 + d;
    hi[d] = lo[d] + 0.25 * n[d];
  }
  Geometry<D> g(dom, lo, hi);
  Box<D> a = dom, b = dom;
  a.hi[1] = 2;
  b.lo[1] = 3;
  const Level<D> lev = make_level(g, {a, b}, 1);
  LevelData<D> u(lev.layout, lev.owners, 1, 2, lev.comm);
  for (int li = 0; li < u.num_local(); ++li)
    for_each_cell(u.patch(li).box(), [&](const IntVect<D>& i) {
      u.patch(li)(i) = i[0] + 10 * i[1] + (D == 3 ? 100 * i[D - 1] : 0) + offset;
    });
  write_xdmf_uniform<D>(path, lev, {{"u", {&u}}}, time);
}

void write_fibers(const std::string& path) {
  std::vector<std::array<double, 3>> pts;
  std::vector<std::array<int, 2>> segs;
  std::vector<double> tension;
  for (int k = 0; k < 10; ++k) {
    pts.push_back({0.5 + 0.25 * std::cos(0.2 * M_PI * k), 0.5 + 0.25 * std::sin(0.2 * M_PI * k), 0.0});
    segs.push_back({k, (k + 1) % 10});
    tension.push_back(k);
  }
  write_xdmf_polylines(path, pts, segs, {{"tension", tension}}, 0.0);
}

struct Written {
  fs::path dir = out_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::string amr2 = (dir / "amr2d.hdf").string(), amr3 = (dir / "amr3d.hdf").string();
  std::string uni2 = (dir / "uniform2d.xmf").string(), uni3 = (dir / "uniform3d.xmf").string();
  std::string step0 = (dir / "step_0000.xmf").string(), step1 = (dir / "step_0001.xmf").string();
  std::string series = (dir / "series.xmf").string(), fibers = (dir / "fibers.xmf").string();
  // Two AMR files with their times, listed by a .series index.
  std::string amr_t0 = (dir / "amr_t0.hdf").string(), amr_t1 = (dir / "amr_t1.hdf").string();
  std::string amr_series = (dir / "amr.hdf.series").string();
  Written() {
    write_amr<2>(amr_t0, 0.0);
    write_amr<2>(amr_t1, 0.5);
    write_file_series(amr_series, {{0.0, amr_t0}, {0.5, amr_t1}});
    write_amr<2>(amr2);
    write_amr<3>(amr3);
    write_uniform<2>(uni2, 0.0, 0.0);
    write_uniform<3>(uni3, 0.0, 0.0);
    write_uniform<2>(step0, 0.0, 0.0);
    write_uniform<2>(step1, 1000.0, 1.0);
    write_xdmf_series(series, {{0.0, step0}, {1.0, step1}});
    write_fibers(fibers);
  }
};
}  // namespace

TEST(VizOutput, VtkHdfAmrFileHasTheOverlappingAmrLayout) {
  Written w;
  for (const auto& [path, dim] : {std::pair{w.amr2, 2}, std::pair{w.amr3, 3}}) {
    h5::File f = h5::open_file_serial(path);
    h5::Group root = h5::open_group(f, "VTKHDF");
    EXPECT_EQ(h5::read_attr_string(root, "Type"), "OverlappingAMR");
    EXPECT_EQ(h5::read_attr_string(root, "GridDescription"), "XYZ");
    EXPECT_EQ(h5::read_attr_ints(root, "Version"), (std::vector<std::int64_t>{1, 0}));
    EXPECT_EQ(h5::read_attr_doubles(root, "Origin"), (std::vector<double>{0, 0, 0}));
    const int n = dim == 2 ? 16 : 8;
    const std::int64_t cells0 = dim == 2 ? 256 : 512;
    for (int l = 0; l < 2; ++l) {
      h5::Group g = h5::open_group(root, "Level" + std::to_string(l));
      const double h = 1.0 / (n << l);
      EXPECT_EQ(h5::read_attr_doubles(g, "Spacing"), (std::vector<double>{h, h, h}));
      h5::Dataset boxes = h5::open_dataset(g, "AMRBox");
      EXPECT_EQ(h5::dataset_dims(boxes), (std::vector<hsize_t>{l == 0 ? 2u : 1u, 6}));
      const auto b = h5::read_vector<int>(g, "AMRBox");
      if (l == 1) {
        // lo_i hi_i lo_j hi_j lo_k hi_k, with k = 0..0 in 2D
        const int m = n / 2, M = 3 * n / 2 - 1;
        EXPECT_EQ(b, (std::vector<int>{m, M, m, M, dim == 3 ? m : 0, dim == 3 ? M : 0}));
      }
      h5::Group cd = h5::open_group(g, "CellData");
      for (const char* a : {"u", "vel_0", "vel_1"})
        EXPECT_EQ(h5::dataset_dims(h5::open_dataset(cd, a)),
                  (std::vector<hsize_t>{static_cast<hsize_t>(cells0)}))
            << path << " " << a;
    }
    // Covered coarse cells (8^2 or 4^3 of them) carry VTK's REFINEDCELL flag, 8; the finest level has
    // the array too (ParaView's reader reports an error for a level without it), all zeros.
    const auto ghost = h5::read_vector<int>(h5::open_group(root, "Level0/CellData"), "vtkGhostType");
    EXPECT_EQ(std::count(ghost.begin(), ghost.end(), 8), 64) << path;
    EXPECT_EQ(std::count(ghost.begin(), ghost.end(), 0), cells0 - 64) << path;
    const auto fine = h5::read_vector<int>(h5::open_group(root, "Level1/CellData"), "vtkGhostType");
    EXPECT_EQ(fine.size(), static_cast<std::size_t>(cells0)) << path;
    EXPECT_EQ(std::count(fine.begin(), fine.end(), 0), cells0) << path;
    // The first value of level 0 is u at the centre of cell 0.
    const double h0 = 1.0 / n;
    const auto u0 = h5::read_vector<double>(h5::open_group(root, "Level0/CellData"), "u");
    EXPECT_DOUBLE_EQ(u0[0], 0.5 * h0 * (dim == 2 ? 3 : 6));
  }
}

TEST(VizOutput, XdmfFilesPointAtDatasetsShapedSlowestAxisFirst) {
  Written w;
  {
    h5::File f = h5::open_file_serial((w.dir / "uniform3d.h5").string());
    EXPECT_EQ(h5::dataset_dims(h5::open_dataset(f, "u")), (std::vector<hsize_t>{4, 6, 8}));
    const auto u = h5::read_vector<double>(f, "u");
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 6; ++j)
        for (int i = 0; i < 8; ++i) ASSERT_EQ(u[(k * 6 + j) * 8 + i], i + 10 * j + 100 * k);
  }
  {
    h5::File f = h5::open_file_serial((w.dir / "uniform2d.h5").string());
    EXPECT_EQ(h5::dataset_dims(h5::open_dataset(f, "u")), (std::vector<hsize_t>{6, 8}));
  }
  {
    h5::File f = h5::open_file_serial((w.dir / "fibers.h5").string());
    EXPECT_EQ(h5::dataset_dims(h5::open_dataset(f, "points")), (std::vector<hsize_t>{10, 3}));
    EXPECT_EQ(h5::dataset_dims(h5::open_dataset(f, "segments")), (std::vector<hsize_t>{10, 2}));
    EXPECT_EQ(h5::read_vector<int>(f, "segments")[19], 0);
  }
  std::ifstream in(w.uni3);
  const std::string xml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(xml.find("TopologyType=\"3DCoRectMesh\" Dimensions=\"5 7 9\""), std::string::npos) << xml;
  EXPECT_NE(xml.find(">1 0 -1</DataItem>"), std::string::npos) << xml;  // origin z y x
  EXPECT_NE(xml.find("Dimensions=\"4 6 8\""), std::string::npos) << xml;
  for (const auto& p : fs::directory_iterator(w.dir)) EXPECT_NE(p.path().extension(), ".tmp") << p.path();
}

TEST(VizOutput, ParaViewOpensEveryFile) {
  if (std::system("command -v pvpython > /dev/null 2>&1") != 0)
    GTEST_SKIP()
        << "pvpython not found; install ParaView with `VALVEFLOW_VIZ=1 scripts/setup.sh` to run this test";
  Written w;
  const fs::path out = w.dir / "pvpython.out";
  const std::string cmd = "pvpython " + std::string(VALVEFLOW_SOURCE_DIR) + "/tests/amr/read_viz.py " +
                          w.amr2 + ":u " + w.amr3 + ":u " + w.amr_series + ":u " + w.uni2 + ":u " + w.uni3 +
                          ":u " + w.series + ":u " + w.fibers + ":tension > " + out.string() + " 2> " +
                          (w.dir / "pvpython.err").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  // No reader reported an error (ParaView prints them in red, "ERR|", and goes on).
  {
    std::ifstream err(w.dir / "pvpython.err");
    for (std::string line; std::getline(err, line);) EXPECT_EQ(line.find("ERR|"), std::string::npos) << line;
  }
  // name -> key -> value
  std::map<std::string, std::map<std::string, std::string>> got;
  std::ifstream in(out);
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string name, kv;
    s >> name;
    while (s >> kv)
      if (auto eq = kv.find('='); eq != std::string::npos) got[name][kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  auto expect = [&](const std::string& file, const std::string& key, const std::string& value) {
    ASSERT_TRUE(got.count(file)) << file << " missing from pvpython output";
    EXPECT_EQ(got[file][key], value) << file << " " << key;
  };
  auto range = [&](const std::string& file, double lo, double hi) {
    double a = NAN, b = NAN;
    ASSERT_EQ(std::sscanf(got[file]["range"].c_str(), "%lf,%lf", &a, &b), 2) << file;
    EXPECT_NEAR(a, lo, 1e-12) << file;
    EXPECT_NEAR(b, hi, 1e-12) << file;
  };
  // 2D: 256 + 256 cells, the 8x8 covered coarse cells blanked; 3D: 512 + 512 cells, 4^3 blanked.
  expect("amr2d.hdf", "levels", "2");
  expect("amr2d.hdf", "cells", "512");
  // ParaView recomputes the blanking (vtkAMRUtilities::BlankCells), which it cannot do for a layer
  // one cell thick: none in 2D, though the file flags the 64 covered cells (checked above).
  expect("amr2d.hdf", "blanked", "0");
  expect("amr2d.hdf", "points", std::to_string(2 * 9 * 17 * 2 + 17 * 17 * 2));  // one cell layer in z
  range("amr2d.hdf", 1.5 / 16, 3 * 15.5 / 16);
  expect("amr3d.hdf", "levels", "2");
  expect("amr3d.hdf", "cells", "1024");
  expect("amr3d.hdf", "blanked", "64");
  expect("amr3d.hdf", "points", std::to_string(2 * 5 * 9 * 9 + 9 * 9 * 9));
  range("amr3d.hdf", 6 * 0.5 / 8, 6 * 7.5 / 8);
  // The series: both files as time steps, read at the last, with all levels.
  expect("amr.hdf.series", "timesteps", "2");
  expect("amr.hdf.series", "times", "0,0.5");
  expect("amr.hdf.series", "levels", "2");
  expect("amr.hdf.series", "cells", "512");
  expect("uniform2d.xmf", "cells", "48");
  expect("uniform2d.xmf", "points", "63");
  range("uniform2d.xmf", 0, 57);
  expect("uniform3d.xmf", "cells", "192");
  expect("uniform3d.xmf", "points", "315");
  range("uniform3d.xmf", 0, 357);
  expect("series.xmf", "timesteps", "2");
  range("series.xmf", 1000, 1057);  // the last step
  expect("fibers.xmf", "cells", "10");
  expect("fibers.xmf", "points", "10");
  range("fibers.xmf", 0, 9);
  // The XDMF2 reader sees the same as the default (Xdmf3) one, except that it reports the one time
  // of a single file as a time step.
  for (const char* f : {"uniform2d.xmf", "uniform3d.xmf", "fibers.xmf"}) {
    auto old = got[std::string(f) + "@xdmf2"];
    EXPECT_EQ(old["timesteps"], "1") << f;
    EXPECT_EQ(old["times"], "0") << f;
    old["timesteps"] = got[f]["timesteps"];
    old.erase("times");
    EXPECT_EQ(old, got[f]) << f;
  }
  EXPECT_EQ(got["series.xmf@xdmf2"], got["series.xmf"]);
}
