#include "drivers/StructureModule.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "amr/Error.h"
#include "amr/VizOutput.h"
#include "drivers/SceneHierarchy.h"
#include "ib/IBMethod.h"
#include "ib/IbamrFiles.h"

namespace valveflow::driver {

using namespace ib;

std::vector<KeyDecl> structure_keys() {
  return {
      string_key("structure.kind", "",
                 "an immersed structure: ellipse (2D membrane), ellipsoid (3D membrane), ibamr_files; empty: "
                 "none")
          .one_of({"", "ellipse", "ellipsoid", "ibamr_files"}),
      string_key("structure.name", "membrane", "the structure's name (prefix of its time-series columns)"),
      doubles_key("structure.center", {0.5, 0.5, 0.5}, "cm", "ellipse, ellipsoid: centre").axis(),
      doubles_key("structure.semi_axes", {0.25, 0.25, 0.25}, "cm",
                  "ellipse, ellipsoid: semi-axes along x, y (z)")
          .axis(),
      int_key("structure.nodes", 0, "-",
              "ellipse, ellipsoid: number of nodes; 0: spaced half a finest cell on the circle (sphere) of "
              "the same area (volume)")
          .in(Range::at_least(0)),
      double_key(
          "structure.tension", 1.0, "dyn/cm",
          "ellipse, ellipsoid: membrane tension at the spacing of the circle (sphere) of the same area "
          "(volume) (zero-rest-length springs; the ellipsoid's join each node to its 6 nearest)")
          .in(Range::above(0)),
      string_key("structure.files", "", "ibamr_files: BASE of BASE.vertex (.spring, .target, .anchor)")
          .file_path(),
      string_key("structure.kernel", "peskin_4", "delta function of spreading and interpolation")
          .one_of({"peskin_4", "roma_3", "bao_kaye_peskin_6", "piecewise_linear"}),
      int_key("structure.buffer", 2, "cells",
              "finest cells kept around the kernel support of every node; a regrid comes after half of it")
          .in(Range::closed(0, 16)),
  };
}

bool has_structure(const Scene& scene) { return !scene.get_string("structure.kind").empty(); }

namespace {

template <int D>
Structure<D> build(const Scene& scene, double finest_dx) {
  const std::string kind = scene.get_string("structure.kind"), name = scene.get_string("structure.name");
  if (kind == "ellipsoid") {
    if constexpr (D != 3) {
      throw InputError(scene.where("structure.kind") +
                       ": an ellipsoid membrane is 3D; this scene is 2D (ellipse)");
    } else {
      const auto c = scene.get_doubles("structure.center"), ab = scene.get_doubles("structure.semi_axes");
      if (c.size() != 3 || ab.size() != 3 || !(ab[0] > 0) || !(ab[1] > 0) || !(ab[2] > 0))
        throw InputError(scene.where("structure.semi_axes") +
                         ": an ellipsoid needs 3 centre coordinates and 3 positive semi-axes");
      const double R = std::cbrt(ab[0] * ab[1] * ab[2]);
      int n = static_cast<int>(scene.get_int("structure.nodes"));
      if (n == 0) n = static_cast<int>(std::ceil(4 * M_PI * R * R / (0.25 * finest_dx * finest_dx)));
      if (n < 8) throw InputError(scene.where("structure.nodes") + ": an ellipsoid needs at least 8 nodes");
      return ellipsoid(name, {c[0], c[1], c[2]}, {ab[0], ab[1], ab[2]}, n,
                       scene.get_double("structure.tension"));
    }
  }
  if (kind == "ellipse") {
    if constexpr (D != 2) {
      throw InputError(scene.where("structure.kind") +
                       ": an ellipse membrane is 2D; this scene is 3D (ellipsoid)");
    } else {
      const auto c = scene.get_doubles("structure.center"), ab = scene.get_doubles("structure.semi_axes");
      if (c.size() != 2 || ab.size() != 2 || !(ab[0] > 0) || !(ab[1] > 0))
        throw InputError(scene.where("structure.semi_axes") +
                         ": an ellipse needs 2 centre coordinates and 2 positive semi-axes");
      int n = static_cast<int>(scene.get_int("structure.nodes"));
      if (n == 0) n = static_cast<int>(std::ceil(2 * M_PI * std::sqrt(ab[0] * ab[1]) / (0.5 * finest_dx)));
      if (n < 3) throw InputError(scene.where("structure.nodes") + ": an ellipse needs at least 3 nodes");
      return ellipse(name, {c[0], c[1]}, ab[0], ab[1], n, scene.get_double("structure.tension"));
    }
  }
  if (scene.get_string("structure.files").empty())
    throw InputError(scene.where("structure.files") +
                     ": structure.kind = \"ibamr_files\" needs structure.files");
  return read_ibamr_structure<D>(scene.get_file("structure.files"), name);
}

template <int D, class K>
FluidExtras attach(const Scene& scene, RunContext& ctx, fluid::INSHierarchyIntegrator<D>& ins,
                   Structure<D> s) {
  const bool closed = scene.get_string("structure.kind") == "ellipse";
  const std::string name = s.name;
  auto ib = IBMethod<D, K>::attach(ins, std::move(s), static_cast<int>(scene.get_int("structure.buffer")));
  FluidExtras e;
  for (int d = 0; d < D; ++d) e.columns.push_back(fmt::format("{}_centroid_{}", name, "xyz"[d]));
  e.columns.push_back(name + "_energy");
  if (closed) e.columns.push_back(name + "_area");
  e.values = [ib, closed] {
    const auto& X = ib->positions();
    std::vector<double> v(D, 0.0);
    for (const auto& p : X)
      for (int d = 0; d < D; ++d) v[d] += p[d] / static_cast<double>(X.size());
    v.push_back(ib->structure().energy(X));
    if constexpr (D == 2)
      if (closed) v.push_back(enclosed_area(X));
    return v;
  };
  fluid::INSHierarchyIntegrator<D>* p = &ins;
  e.regrid_due = [ib, p] { return p->hierarchy().max_levels() > 1 && ib->needs_regrid(p->hierarchy()); };
  // viz/NAME_<step>.xmf: the nodes as points, the springs as segments, the nodal force; NAME.xmf the
  // time series of them (rank 0 writes: the structure is replicated).
  auto steps = std::make_shared<std::vector<amr::XdmfStep>>();
  e.viz = [ib, steps, &ctx, name](std::int64_t step, double t) {
    if (!ctx.is_root()) return;
    const auto dir = ctx.out_dir() / "viz";
    const auto& X = ib->positions();
    std::vector<std::array<double, 3>> pts;
    for (const auto& q : X) {
      std::array<double, 3> a{};
      for (int d = 0; d < D; ++d) a[d] = q[d];
      pts.push_back(a);
    }
    std::vector<std::array<int, 2>> seg;
    for (const auto& sp : ib->structure().springs) seg.push_back({sp.a, sp.b});
    const auto F = ib->structure().forces(X);
    std::vector<amr::NodeField> fields;
    for (int d = 0; d < D; ++d) {
      amr::NodeField f{fmt::format("force_{}", "xyz"[d]), {}};
      for (const auto& v : F) f.values.push_back(v[d]);
      fields.push_back(std::move(f));
    }
    const auto file = dir / fmt::format("{}_{:08d}.xmf", name, step);
    amr::write_xdmf_polylines(file.string(), pts, seg, fields, t);
    if (steps->empty()) {
      // A restart into the run's directory: the earlier pictures are listed in viz/index.csv (the
      // fluid's, at the same steps), those after the restart's step already removed.
      std::ifstream in(dir / "index.csv");
      std::string line;
      std::getline(in, line);
      while (std::getline(in, line)) {
        std::istringstream row(line);
        long long k = 0;
        double tk = 0;
        char c1 = 0, c2 = 0;
        if (!(row >> k >> c1 >> tk >> c2) || k >= step) continue;
        const auto earlier = dir / fmt::format("{}_{:08d}.xmf", name, k);
        if (std::filesystem::exists(earlier)) steps->push_back({tk, earlier.string()});
      }
    }
    steps->push_back({t, file.string()});
    amr::write_xdmf_series((dir / (name + ".xmf")).string(), *steps);
  };
  return e;
}

}  // namespace

void validate_structure(const Scene& scene) {
  if (!has_structure(scene)) return;
  auto check = [&](auto dim) {
    constexpr int D = decltype(dim)::value;
    const amr::Geometry<D> g = scene_geometry<D>(scene);
    const Structure<D> s = build<D>(scene, g.dx(0));
    try {
      check_inside(s, g);
    } catch (const InputError& e) {
      throw InputError(scene.where("structure.kind") + ": " + e.what());
    }
  };
  if (scene.dim() == 2)
    check(std::integral_constant<int, 2>{});
  else
    check(std::integral_constant<int, 3>{});
}

template <int D>
FluidExtras attach_structure(const Scene& scene, RunContext& ctx, fluid::INSHierarchyIntegrator<D>& ins,
                             double finest_dx) {
  Structure<D> s = build<D>(scene, finest_dx);
  const std::string k = scene.get_string("structure.kernel");
  if (k == "roma_3") return attach<D, Roma3>(scene, ctx, ins, std::move(s));
  if (k == "bao_kaye_peskin_6") return attach<D, BaoKayePeskin6>(scene, ctx, ins, std::move(s));
  if (k == "piecewise_linear") return attach<D, PiecewiseLinear>(scene, ctx, ins, std::move(s));
  return attach<D, Peskin4>(scene, ctx, ins, std::move(s));
}

template FluidExtras attach_structure<2>(const Scene&, RunContext&, fluid::INSHierarchyIntegrator<2>&,
                                         double);
template FluidExtras attach_structure<3>(const Scene&, RunContext&, fluid::INSHierarchyIntegrator<3>&,
                                         double);

}  // namespace valveflow::driver
