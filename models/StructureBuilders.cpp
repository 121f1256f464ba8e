#include "models/StructureBuilders.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "amr/Error.h"
#include "amr/Registry.h"
#include "ib/IbamrFiles.h"
#include "ib/StructureFile.h"
#include "models/AorticValve.h"
#include "models/MitralValve.h"

namespace valveflow::models {

using ib::Structure;
using ib::Vec;

bool StructureBuilderInfo::reads_key(const std::string& leaf) const {
  if (std::find(reads.begin(), reads.end(), leaf) != reads.end()) return true;
  return std::any_of(keys.begin(), keys.end(), [&](const BuilderKey& k) { return k.leaf == leaf; });
}

namespace {

template <int D>
Vec<D> point(const StructureInput& in, const char* leaf) {
  Vec<D> c{};
  for (int d = 0; d < D; ++d) c[d] = in.numbers(leaf)[static_cast<std::size_t>(d)];
  return c;
}

const std::vector<double>& positive_axes(const StructureInput& in, const char* what) {
  const auto& ab = in.numbers("semi_axes");
  for (double x : ab)
    if (!(x > 0)) throw InputError(in.where("semi_axes") + ": " + what + " needs positive semi-axes");
  return ab;
}

// structure.nodes of an ellipse, or half a finest cell apart on the circle of the same area.
int ellipse_nodes(const StructureInput& in, const std::vector<double>& ab) {
  int n = static_cast<int>(in.integer("nodes"));
  if (n == 0)
    n = static_cast<int>(std::ceil(2 * M_PI * std::sqrt(ab[0] * ab[1]) / (0.5 * in.finest_spacing())));
  if (n < 3) throw InputError(in.where("nodes") + ": an ellipse needs at least 3 nodes");
  return n;
}

StructureBuilderInfo ellipse_info() {
  StructureBuilderInfo b;
  b.name = "ellipse";
  b.doc = "a closed 2D membrane of zero-rest-length springs (ib::ellipse)";
  b.dims = {2};
  b.reads = {"center", "semi_axes", "nodes", "tension"};
  b.build2 = [](const StructureInput& in) {
    const auto& ab = positive_axes(in, "an ellipse");
    const int n = ellipse_nodes(in, ab);
    Structure<2> s = ib::ellipse(in.name(), point<2>(in, "center"), ab[0], ab[1], n, in.number("tension"));
    s.families[0] = "membrane";
    return s;
  };
  return b;
}

StructureBuilderInfo thick_ellipse_info() {
  StructureBuilderInfo b;
  b.name = "thick_ellipse";
  b.doc = "a 2D elliptical shell of finite thickness (ib::thick_ellipse)";
  b.dims = {2};
  b.reads = {"center", "semi_axes", "nodes", "tension", "width", "layers"};
  b.build2 = [](const StructureInput& in) {
    const auto& ab = positive_axes(in, "a thick ellipse");
    const int n = ellipse_nodes(in, ab);
    const double w = in.number("width");
    if (!(w < 2 * std::min(ab[0], ab[1])))
      throw InputError(
          fmt::format("{}: the shell's thickness {} must be below twice the smaller semi-axis {}",
                      in.where("width"), w, std::min(ab[0], ab[1])));
    Structure<2> s = ib::thick_ellipse(in.name(), point<2>(in, "center"), ab[0], ab[1], w,
                                       static_cast<int>(in.integer("layers")), n, in.number("tension"));
    s.families[0] = "membrane";
    return s;
  };
  return b;
}

StructureBuilderInfo ellipsoid_info() {
  StructureBuilderInfo b;
  b.name = "ellipsoid";
  b.doc = "a closed 3D membrane, each node joined to its 6 nearest (ib::ellipsoid)";
  b.dims = {3};
  b.reads = {"center", "semi_axes", "nodes", "tension"};
  b.build3 = [](const StructureInput& in) {
    const auto& ab = positive_axes(in, "an ellipsoid");
    const double R = std::cbrt(ab[0] * ab[1] * ab[2]), h = in.finest_spacing();
    int n = static_cast<int>(in.integer("nodes"));
    if (n == 0) n = static_cast<int>(std::ceil(4 * M_PI * R * R / (0.25 * h * h)));
    if (n < 8) throw InputError(in.where("nodes") + ": an ellipsoid needs at least 8 nodes");
    return ib::ellipsoid(in.name(), point<3>(in, "center"), {ab[0], ab[1], ab[2]}, n, in.number("tension"));
  };
  return b;
}

StructureBuilderInfo wall_info() {
  StructureBuilderInfo b;
  b.name = "wall";
  b.doc = "a 2D channel wall y = f(x), at rest in its shape (ib::curved_fiber)";
  b.dims = {2};
  b.reads = {"wall", "start", "end", "nodes", "stretch_stiffness", "bend_stiffness", "anchor"};
  b.build2 = [](const StructureInput& in) {
    if (in.text("wall").empty())
      throw InputError(in.where("wall") +
                       ": structure.kind = \"wall\" needs structure.wall, the formula y(x)");
    const double x0 = in.numbers("start")[0], x1 = in.numbers("end")[0];
    if (!(x1 > x0))
      throw InputError(
          fmt::format("{}: the wall runs in x from structure.start[0] = {} to structure.end[0] = {}, which "
                      "must be larger",
                      in.where("end"), x0, x1));
    const auto y = in.curve("wall");
    int n = static_cast<int>(in.integer("nodes"));
    if (n == 0) {
      // half a finest cell apart along the arc
      const auto P = ib::graph_points(y, x0, x1, 256);
      double L = 0;
      for (std::size_t q = 1; q < P.size(); ++q)
        L += std::hypot(P[q][0] - P[q - 1][0], P[q][1] - P[q - 1][1]);
      n = 1 + static_cast<int>(std::ceil(L / (0.5 * in.finest_spacing())));
    }
    if (n < 3) throw InputError(in.where("nodes") + ": a wall needs at least 3 nodes");
    const std::string& a = in.text("anchor");
    Structure<2> s = ib::curved_fiber<2>(in.name(), ib::graph_points(y, x0, x1, n),
                                         in.number("stretch_stiffness"), in.number("bend_stiffness"),
                                         a == "start" || a == "both", a == "end" || a == "both");
    s.families[0] = "wall";
    return s;
  };
  return b;
}

// The fiber, with its optional tether: a cable (law 2) from the last node to an anchor at the tether
// point.
template <int D>
Structure<D> build_fiber(const StructureInput& in) {
  const Vec<D> A = point<D>(in, "start"), B = point<D>(in, "end");
  double L = 0;
  for (int d = 0; d < D; ++d) L += (B[d] - A[d]) * (B[d] - A[d]);
  L = std::sqrt(L);
  if (!(L > 0)) throw InputError(in.where("end") + ": the fiber's end must differ from its start");
  int n = static_cast<int>(in.integer("nodes"));
  if (n == 0) n = 1 + static_cast<int>(std::ceil(L / (0.5 * in.finest_spacing())));
  if (n < 3) throw InputError(in.where("nodes") + ": a fiber needs at least 3 nodes");
  const std::string& a = in.text("anchor");
  Structure<D> s =
      ib::fiber<D>(in.name(), A, B, n, in.number("stretch_stiffness"), in.number("bend_stiffness"),
                   a == "start" || a == "both", a == "end" || a == "both");
  s.families[0] = in.text("family").empty() ? "fiber" : in.text("family");
  if (const auto& P = in.numbers("tether"); !P.empty()) {
    if (P.size() != static_cast<std::size_t>(D))
      throw InputError(fmt::format("{}: key '{}' needs {} numbers (a point), found {}", in.where("tether"),
                                   in.key("tether"), D, P.size()));
    if (!(in.number("tether_stiffness") > 0))
      throw InputError(fmt::format("{}: key '{}' needs {} > 0", in.where("tether"), in.key("tether"),
                                   in.key("tether_stiffness")));
    const int tip = s.size() - 1;
    Vec<D> t{};
    double l = 0;
    for (int d = 0; d < D; ++d) {
      t[d] = P[static_cast<std::size_t>(d)];
      l += (t[d] - s.X[tip][d]) * (t[d] - s.X[tip][d]);
    }
    l = std::sqrt(l);
    if (!(l > 0))
      throw InputError(fmt::format("{}: key '{}': the tether point is the fiber's last node",
                                   in.where("tether"), in.key("tether")));
    s.X.push_back(t);
    s.anchors.push_back(tip + 1);
    ib::Spring cable{tip, tip + 1, in.number("tether_stiffness"), in.number("tether_slack") * l, 2};
    cable.family = s.family("tether");
    cable.ref = cable.rest;
    s.springs.push_back(cable);
  } else if (in.number("tether_stiffness") != 0 || in.number("tether_slack") != 1) {
    const char* leaf = in.number("tether_stiffness") != 0 ? "tether_stiffness" : "tether_slack";
    throw InputError(
        fmt::format("{}: key '{}' applies only with {}", in.where(leaf), in.key(leaf), in.key("tether")));
  }
  return s;
}

StructureBuilderInfo fiber_info() {
  StructureBuilderInfo b;
  b.name = "fiber";
  b.doc = "a straight elastic fiber resisting stretch and bend, with an optional tether (ib::fiber)";
  b.reads = {"start",          "end",    "nodes",  "stretch_stiffness",
             "bend_stiffness", "anchor", "tether", "tether_stiffness",
             "tether_slack"};
  b.build2 = build_fiber<2>;
  b.build3 = build_fiber<3>;
  return b;
}

template <int D>
Structure<D> read_valveflow_file(const StructureInput& in) {
  if (in.text("files").empty())
    throw InputError(in.where("files") + ": structure.kind = \"structure_file\" needs structure.files");
  Structure<D> s;
  try {
    s = ib::read_structure_file<D>(in.file("files"));
  } catch (const InputError& e) {
    throw InputError(in.where("files") + ": " + e.what());
  }
  s.name = in.name();
  return s;
}

template <int D>
Structure<D> read_ibamr_files(const StructureInput& in) {
  if (in.text("files").empty())
    throw InputError(in.where("files") + ": structure.kind = \"ibamr_files\" needs structure.files");
  Structure<D> s = ib::read_ibamr_structure<D>(in.file("files"), in.name());
  s.families[0] = "springs";
  return s;
}

StructureBuilderInfo structure_file_info() {
  StructureBuilderInfo b;
  b.name = "structure_file";
  b.doc = "valveflow's HDF5 structure format (ib/StructureFile.h)";
  b.reads = {"files"};
  b.build2 = read_valveflow_file<2>;
  b.build3 = read_valveflow_file<3>;
  return b;
}

StructureBuilderInfo ibamr_files_info() {
  StructureBuilderInfo b;
  b.name = "ibamr_files";
  b.doc = "IBAMR's .vertex, .spring, .beam, .target and .anchor files (ib/IbamrFiles.h)";
  b.reads = {"files"};
  b.build2 = read_ibamr_files<2>;
  b.build3 = read_ibamr_files<3>;
  return b;
}

Registry<StructureBuilderInfo>& registry() {
  static Registry<StructureBuilderInfo> r([](auto& m) {
    for (StructureBuilderInfo b :
         {ellipse_info(), thick_ellipse_info(), ellipsoid_info(), wall_info(), fiber_info(),
          structure_file_info(), ibamr_files_info(), aortic_root_info(), aortic_leaflets_info(), pipe_info(),
          mitral_leaflets_info()})
      m[b.name] = std::move(b);
  });
  return r;
}

}  // namespace

std::vector<StructureBuilderInfo> structure_builders() { return registry().all(); }

bool find_structure_builder(const std::string& name, StructureBuilderInfo& out) {
  return registry().find(name, out);
}

void register_structure_builder(StructureBuilderInfo info) {
  const std::string name = info.name;
  registry().add(name, std::move(info));
}

template <int D>
ib::Structure<D> build_structure(const std::string& kind, const StructureInput& in) {
  StructureBuilderInfo b;
  if (!find_structure_builder(kind, b))
    throw InputError(
        fmt::format("{}: key '{}': no structure builder '{}'", in.where("kind"), in.key("kind"), kind));
  const auto& build = [&]() -> const std::function<Structure<D>(const StructureInput&)>& {
    if constexpr (D == 2)
      return b.build2;
    else
      return b.build3;
  }();
  if (!build) {
    std::string dims;
    for (int d : b.dims) dims += (dims.empty() ? "" : " or ") + std::to_string(d) + "D";
    throw InputError(fmt::format("{}: key '{}': a structure of kind '{}' is {}; this scene is {}D",
                                 in.where("kind"), in.key("kind"), kind, dims, D));
  }
  return build(in);
}

template ib::Structure<2> build_structure<2>(const std::string&, const StructureInput&);
template ib::Structure<3> build_structure<3>(const std::string&, const StructureInput&);

}  // namespace valveflow::models
