#include "amr/VizOutput.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "amr/Hdf5.h"
#include "amr/PatchIo.h"

namespace valveflow::amr {

namespace {
namespace fs = std::filesystem;

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void rename_into_place(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec)
    throw Error("visualization output: renaming '" + tmp + "' to '" + path + "' failed: " + ec.message());
}

// Rank 0 renames, then every rank learns whether it worked.
void rename_collective(const std::string& tmp, const std::string& path, Comm comm) {
  int ok = 1;
  std::string why;
  if (comm.rank() == 0) {
    try {
      rename_into_place(tmp, path);
    } catch (const Error& e) {
      ok = 0;
      why = e.what();
    }
  }
  MPI_Bcast(&ok, 1, MPI_INT, 0, comm.get());
  if (!ok) throw Error(why.empty() ? "visualization output: renaming '" + tmp + "' failed" : why);
}

void write_text_atomic(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.close();
    if (!out) throw Error("visualization output: cannot write '" + tmp + "'");
  }
  rename_into_place(tmp, path);
}

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}

template <int D>
std::vector<std::string> array_names(const VizField<D>& f, int ncomp) {
  if (!f.comp_names.empty()) {
    if (static_cast<int>(f.comp_names.size()) != ncomp)
      throw Error("visualization field '" + f.name + "': " + std::to_string(f.comp_names.size()) +
                  " component names for " + std::to_string(ncomp) + " components");
    return f.comp_names;
  }
  if (ncomp == 1) return {f.name};
  std::vector<std::string> n;
  for (int c = 0; c < ncomp; ++c) n.push_back(f.name + "_" + std::to_string(c));
  return n;
}

template <int D>
const LevelData<D>& field_on(const VizField<D>& f, std::size_t l, const Level<D>& level,
                             const std::string& path) {
  if (l >= f.levels.size() || !f.levels[l])
    throw Error("visualization output '" + path + "': field '" + f.name + "' has no data on level " +
                std::to_string(l));
  const LevelData<D>& d = *f.levels[l];
  if (!d.layout().same_boxes(level.layout))
    throw Error("visualization output '" + path + "': field '" + f.name + "' on level " + std::to_string(l) +
                " is not defined on the level's boxes");
  return d;
}

// VTK's cell ghost flag for a coarse cell covered by a finer level (vtkDataSetAttributes::REFINEDCELL).
constexpr unsigned char kRefinedCell = 8;

// Writes CellData/vtkGhostType on `coarse`: REFINEDCELL where `fine` covers the cell, 0 elsewhere
// (everywhere on the finest level, fine == nullptr, since ParaView's reader reports an error for a
// level without the array). ParaView 5.11 blanks covered cells of 3-D files itself; the flags are
// written for 2-D files too.
template <int D>
void write_blanking(hid_t cell_data, const Level<D>& coarse, const Level<D>* fine, const std::string& path) {
  if (fine && fine->ratio < 2)
    throw Error("visualization output '" + path + "': bad refinement ratio " + std::to_string(fine->ratio));
  const auto off = cell_offsets<D>(coarse.layout.boxes());
  BoxList<D> covered;
  if (fine)
    for (const Box<D>& b : fine->layout) covered.push_back(b.coarsen(fine->ratio));
  std::vector<h5::Run> runs;
  std::vector<unsigned char> flags;
  for (int b = 0; b < coarse.size(); ++b) {
    if (!coarse.owns(b)) continue;
    const Box<D>& box = coarse.layout[b];
    const std::size_t first = flags.size();
    flags.resize(first + box.num_cells(), 0);
    for (const Box<D>& c : covered)
      for_each_cell(c & box, [&](const IntVect<D>& i) {
        std::size_t k = 0;  // position of cell i within the box, x fastest
        for (int d = D - 1; d >= 0; --d) k = k * box.size(d) + (i[d] - box.lo[d]);
        flags[first + k] = kRefinedCell;
      });
    runs.push_back({static_cast<hsize_t>(off[b]), static_cast<hsize_t>(box.num_cells())});
  }
  h5::Dataset ds =
      h5::create_dataset(cell_data, "vtkGhostType", H5T_NATIVE_UCHAR, {static_cast<hsize_t>(off.back())});
  h5::write_runs(ds, runs, flags.data());
}
}  // namespace

// ------------------------------------------------------------------------------------ VTKHDF AMR

template <int D>
void write_vtkhdf_amr(const std::string& path, const std::vector<Level<D>>& levels,
                      const std::vector<VizField<D>>& fields, std::optional<double> time) {
  if (!ends_with(path, ".hdf"))
    throw InputError("visualization output '" + path +
                     "': a VTKHDF AMR file must end in .hdf for ParaView 5.11");
  if (levels.empty()) throw Error("visualization output '" + path + "': no levels");
  const Comm comm = levels[0].comm;
  const std::string tmp = path + ".tmp";
  {
    h5::File file = h5::create_file(tmp, comm);
    h5::Group root = h5::create_group(file, "VTKHDF");
    h5::write_attr(root, "Version", std::vector<int>{1, 0});
    h5::write_attr(root, "Type", std::string("OverlappingAMR"));
    h5::write_attr(root, "GridDescription", std::string("XYZ"));
    std::vector<double> origin(3, 0.0);
    for (int d = 0; d < D; ++d) origin[d] = levels[0].geom.prob_lo[d];
    h5::write_attr(root, "Origin", origin);
    for (std::size_t l = 0; l < levels.size(); ++l) {
      const Level<D>& lev = levels[l];
      h5::Group g = h5::create_group(root, "Level" + std::to_string(l));
      // In 2D the cells are one layer thick in z, with the x spacing as thickness.
      std::vector<double> h(3, lev.geom.dx(0));
      for (int d = 0; d < D; ++d) h[d] = lev.geom.dx(d);
      h5::write_attr(g, "Spacing", h);
      // AMRBox indices count cells from the level's domain corner, which sits at Origin (2D: k = 0,
      // one cell layer). ParaView 5.11 recomputes the blanking of what it reads
      // (vtkAMRUtilities::BlankCells) and cannot for a layer one cell thick, so it draws the covered
      // coarse cells of 2-D files too, in the same plane (docs/visualization.md).
      std::vector<int> amrbox;
      for (const Box<D>& b : lev.layout) {
        for (int d = 0; d < 3; ++d) {
          amrbox.push_back(d < D ? b.lo[d] - lev.geom.domain.lo[d] : 0);
          amrbox.push_back(d < D ? b.hi[d] - lev.geom.domain.lo[d] : 0);
        }
      }
      h5::write_vector(g, "AMRBox", amrbox, {static_cast<hsize_t>(lev.size()), 6}, comm.rank() == 0);
      h5::Group cd = h5::create_group(g, "CellData");
      write_blanking(cd, lev, l + 1 < levels.size() ? &levels[l + 1] : nullptr, path);
      h5::create_group(g, "PointData");
      h5::Group fd = h5::create_group(g, "FieldData");
      // The time of the data, as VTK's TimeValue field array, on every level (ParaView's reader looks
      // for level 0's arrays on each); a series file lists the times for ParaView (write_file_series).
      if (time) h5::write_vector(fd, "TimeValue", std::vector<double>{*time}, {1}, comm.rank() == 0);
      const auto off = cell_offsets<D>(lev.layout.boxes());
      for (const VizField<D>& f : fields) {
        const LevelData<D>& data = field_on(f, l, lev, path);
        const auto names = array_names(f, data.ncomp());
        const auto runs = owned_runs(data, off, 1);
        for (int c = 0; c < data.ncomp(); ++c) {
          h5::Dataset ds =
              h5::create_dataset(cd, names[c], H5T_NATIVE_DOUBLE, {static_cast<hsize_t>(off.back())});
          const auto buf = pack_valid(data, c, 1);
          h5::write_runs(ds, runs, buf.data());
        }
      }
    }
  }
  rename_collective(tmp, path, comm);
}

// ------------------------------------------------------------------------------------ XDMF uniform

template <int D>
void write_xdmf_uniform(const std::string& xmf_path, const Level<D>& level,
                        const std::vector<VizField<D>>& fields, double time) {
  if (!ends_with(xmf_path, ".xmf"))
    throw InputError("visualization output '" + xmf_path + "': an XDMF file must end in .xmf");
  const Box<D>& dom = level.geom.domain;
  for (const Box<D>& b : level.layout)
    if (!dom.contains(b))
      throw Error("write_xdmf_uniform('" + xmf_path + "'): a box lies outside the level's domain");
  if (level.num_cells() != dom.num_cells())
    throw Error("write_xdmf_uniform('" + xmf_path + "'): the level's boxes do not tile its domain (" +
                std::to_string(level.num_cells()) + " of " + std::to_string(dom.num_cells()) + " cells)");
  const Comm comm = level.comm;
  const std::string h5_path = xmf_path.substr(0, xmf_path.size() - 4) + ".h5";
  const std::string h5_name = fs::path(h5_path).filename().string();

  // HDF5 shapes and XDMF lists run slowest axis first: (z,) y, x.
  std::vector<hsize_t> shape(D);
  for (int d = 0; d < D; ++d) shape[D - 1 - d] = static_cast<hsize_t>(dom.size(d));
  std::ostringstream dims, nodes, origin, spacing;
  for (int r = D - 1; r >= 0; --r) {
    const char* sep = r == D - 1 ? "" : " ";
    dims << sep << dom.size(r);
    nodes << sep << dom.size(r) + 1;
    origin << sep << num(level.geom.prob_lo[r]);
    spacing << sep << num(level.geom.dx(r));
  }

  std::ostringstream attrs;
  {
    const std::string tmp = h5_path + ".tmp";
    {
      h5::File file = h5::create_file(tmp, comm);
      for (const VizField<D>& f : fields) {
        const LevelData<D>& data = field_on(f, 0, level, xmf_path);
        const auto names = array_names(f, data.ncomp());
        for (int c = 0; c < data.ncomp(); ++c) {
          h5::Dataset ds = h5::create_dataset(file, names[c], H5T_NATIVE_DOUBLE, shape);
          // One hyperslab per owned box: the box's cells, x fastest, are a C-order block of (z, y, x).
          for (int li = 0; li < data.num_local(); ++li) {
            const CellData<D>& p = data.patch(li);
            std::vector<double> buf;
            buf.reserve(p.box().num_cells());
            for_each_row(p.box(), [&](const IntVect<D>& s, int n) {
              const double* a = &p.data()[p.offset(s, c)];
              buf.insert(buf.end(), a, a + n);
            });
            std::vector<hsize_t> start(D), count(D);
            for (int d = 0; d < D; ++d) {
              start[D - 1 - d] = static_cast<hsize_t>(p.box().lo[d] - dom.lo[d]);
              count[D - 1 - d] = static_cast<hsize_t>(p.box().size(d));
            }
            h5::QuietHdf5 quiet;
            h5::Dataspace fspace(h5::check(H5Dget_space(ds), "H5Dget_space", tmp, names[c]));
            h5::check(
                H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr),
                "selecting a box", tmp, names[c]);
            h5::Dataspace mspace(
                h5::check(H5Screate_simple(D, count.data(), nullptr), "H5Screate", tmp, names[c]));
            h5::check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, buf.data()), "writing",
                      tmp, names[c]);
          }
          attrs << "      <Attribute Name=\"" << names[c] << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
                << "        <DataItem Dimensions=\"" << dims.str()
                << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5_name << ":/" << names[c]
                << "</DataItem>\n      </Attribute>\n";
        }
      }
    }
    rename_collective(tmp, h5_path, comm);
  }

  if (comm.rank() == 0) {
    std::ostringstream x;
    x << "<?xml version=\"1.0\" ?>\n"
      << "<Xdmf Version=\"2.0\">\n  <Domain>\n    <Grid Name=\"level0\" GridType=\"Uniform\">\n"
      << "      <Time Value=\"" << num(time) << "\"/>\n"
      << "      <Topology TopologyType=\"" << D << "DCoRectMesh\" Dimensions=\"" << nodes.str() << "\"/>\n"
      << "      <Geometry GeometryType=\"" << (D == 3 ? "ORIGIN_DXDYDZ" : "ORIGIN_DXDY") << "\">\n"
      << "        <DataItem Name=\"Origin\" Dimensions=\"" << D
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << origin.str() << "</DataItem>\n"
      << "        <DataItem Name=\"Spacing\" Dimensions=\"" << D
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"XML\">" << spacing.str() << "</DataItem>\n"
      << "      </Geometry>\n"
      << attrs.str() << "    </Grid>\n  </Domain>\n</Xdmf>\n";
    write_text_atomic(xmf_path, x.str());
  }
  comm.barrier();
}

// ------------------------------------------------------------------------------------ XDMF series

void write_xdmf_series(const std::string& path, const std::vector<XdmfStep>& steps) {
  const fs::path dir = fs::absolute(fs::path(path)).parent_path();
  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n"
    << "<Xdmf Version=\"2.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n  <Domain>\n"
    << "    <Grid Name=\"series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  // Each step file's Grid carries its own Time element; the collection only includes them.
  for (const XdmfStep& s : steps) {
    const std::string href = fs::absolute(fs::path(s.xmf_path)).lexically_relative(dir).string();
    x << "      <xi:include href=\"" << href << "\" xpointer=\"xpointer(//Xdmf/Domain/Grid)\"/>\n";
  }
  x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  write_text_atomic(path, x.str());
}

void write_file_series(const std::string& path, const std::vector<XdmfStep>& steps) {
  if (!ends_with(path, ".series"))
    throw InputError("visualization output '" + path + "': a file series must end in .series");
  const fs::path dir = fs::absolute(fs::path(path)).parent_path();
  std::ostringstream x;
  x << "{\n  \"file-series-version\": \"1.0\",\n  \"files\": [";
  for (std::size_t k = 0; k < steps.size(); ++k)
    x << (k ? ",\n" : "\n") << "    {\"name\": \""
      << fs::absolute(fs::path(steps[k].xmf_path)).lexically_relative(dir).string()
      << "\", \"time\": " << num(steps[k].time) << "}";
  x << "\n  ]\n}\n";
  write_text_atomic(path, x.str());
}

// ------------------------------------------------------------------------------------ polylines

void write_xdmf_polylines(const std::string& xmf_path, const std::vector<std::array<double, 3>>& points,
                          const std::vector<std::array<int, 2>>& segments,
                          const std::vector<NodeField>& fields, double time,
                          const std::vector<NodeField>& segment_fields) {
  if (!ends_with(xmf_path, ".xmf"))
    throw InputError("visualization output '" + xmf_path + "': an XDMF file must end in .xmf");
  const auto np = static_cast<int>(points.size());
  for (std::size_t s = 0; s < segments.size(); ++s)
    for (int e : segments[s])
      if (e < 0 || e >= np)
        throw Error("write_xdmf_polylines('" + xmf_path + "'): segment " + std::to_string(s) +
                    " refers to point " + std::to_string(e) + " of " + std::to_string(np));
  for (const NodeField& f : fields)
    if (static_cast<int>(f.values.size()) != np)
      throw Error("write_xdmf_polylines('" + xmf_path + "'): field '" + f.name + "' has " +
                  std::to_string(f.values.size()) + " values for " + std::to_string(np) + " points");
  for (const NodeField& f : segment_fields)
    if (f.values.size() != segments.size())
      throw Error("write_xdmf_polylines('" + xmf_path + "'): segment field '" + f.name + "' has " +
                  std::to_string(f.values.size()) + " values for " + std::to_string(segments.size()) +
                  " segments");
  for (const NodeField& f : segment_fields)
    if (f.values.size() != segments.size())
      throw Error("write_xdmf_polylines('" + xmf_path + "'): segment field '" + f.name + "' has " +
                  std::to_string(f.values.size()) + " values for " + std::to_string(segments.size()) +
                  " segments");
  const std::string h5_path = xmf_path.substr(0, xmf_path.size() - 4) + ".h5";
  const std::string h5_name = fs::path(h5_path).filename().string();
  const std::string tmp = h5_path + ".tmp";
  {
    h5::File file = h5::create_file(tmp, Comm::self());
    std::vector<double> xyz;
    xyz.reserve(3 * points.size());
    for (const auto& p : points) xyz.insert(xyz.end(), p.begin(), p.end());
    h5::write_vector(file, "points", xyz, {points.size(), 3}, true);
    std::vector<int> conn;
    conn.reserve(2 * segments.size());
    for (const auto& s : segments) conn.insert(conn.end(), s.begin(), s.end());
    if (segments.empty()) {
      // Points alone (markers): each a vertex cell, so that viewers draw them.
      for (std::size_t q = 0; q < points.size(); ++q) conn.push_back(static_cast<int>(q));
      h5::write_vector(file, "vertices", conn, {points.size(), 1}, true);
    } else {
      h5::write_vector(file, "segments", conn, {segments.size(), 2}, true);
    }
    for (const NodeField& f : fields) h5::write_vector(file, f.name, f.values, {f.values.size()}, true);
    for (const NodeField& f : segment_fields)
      h5::write_vector(file, "segment_" + f.name, f.values, {f.values.size()}, true);
  }
  rename_into_place(tmp, h5_path);

  std::ostringstream x;
  x << "<?xml version=\"1.0\" ?>\n"
    << "<Xdmf Version=\"2.0\">\n  <Domain>\n    <Grid Name=\"structure\" GridType=\"Uniform\">\n"
    << "      <Time Value=\"" << num(time) << "\"/>\n"
    << (segments.empty()
            ? "      <Topology TopologyType=\"Polyvertex\" NodesPerElement=\"1\" NumberOfElements=\"" +
                  std::to_string(np) + "\">\n        <DataItem Dimensions=\"" + std::to_string(np) +
                  " 1\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" + h5_name +
                  ":/vertices</DataItem>\n"
            : "      <Topology TopologyType=\"Polyline\" NodesPerElement=\"2\" NumberOfElements=\"" +
                  std::to_string(segments.size()) + "\">\n        <DataItem Dimensions=\"" +
                  std::to_string(segments.size()) +
                  " 2\" NumberType=\"Int\" Precision=\"4\" Format=\"HDF\">" + h5_name +
                  ":/segments</DataItem>\n")
    << "      </Topology>\n      <Geometry GeometryType=\"XYZ\">\n        <DataItem Dimensions=\"" << np
    << " 3\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5_name << ":/points</DataItem>\n"
    << "      </Geometry>\n";
  for (const NodeField& f : fields)
    x << "      <Attribute Name=\"" << f.name << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << "        <DataItem Dimensions=\"" << np << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">"
      << h5_name << ":/" << f.name << "</DataItem>\n      </Attribute>\n";
  for (const NodeField& f : segment_fields)
    x << "      <Attribute Name=\"" << f.name << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
      << "        <DataItem Dimensions=\"" << segments.size()
      << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5_name << ":/segment_" << f.name
      << "</DataItem>\n      </Attribute>\n";
  x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  write_text_atomic(xmf_path, x.str());
}

#define VALVEFLOW_INSTANTIATE(D)                                                                            \
  template void write_vtkhdf_amr<D>(const std::string&, const std::vector<Level<D>>&,                       \
                                    const std::vector<VizField<D>>&, std::optional<double>);                \
  template void write_xdmf_uniform<D>(const std::string&, const Level<D>&, const std::vector<VizField<D>>&, \
                                      double);
VALVEFLOW_INSTANTIATE(2)
VALVEFLOW_INSTANTIATE(3)
#undef VALVEFLOW_INSTANTIATE

}  // namespace valveflow::amr
