// Visualization files that ParaView 5.11 opens (docs/visualization.md, which also describes the formats):
//  - write_vtkhdf_amr: one VTKHDF OverlappingAMR file (.hdf) with all levels and cell fields;
//  - write_xdmf_uniform: XDMF2 + HDF5 for one uniform level (2DCoRectMesh / 3DCoRectMesh);
//  - write_xdmf_series: a temporal Collection that lists per-step XDMF files;
//  - write_file_series: ParaView's .series index (JSON) of per-step files with their times, which
//    ParaView 5.11 opens as one time series (for the .hdf files above);
//  - write_xdmf_polylines: XDMF2 + HDF5 polylines (fibers, structures).
// Every file is written under a temporary name and renamed, so a reader never sees half a file.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "amr/Level.h"
#include "amr/LevelData.h"

namespace valveflow::amr {

// A cell field on some levels: levels[l] is defined on the layout of level l. Each component is a
// separate array named comp_names[c], or name_c ("u_0", "u_1", ...) when comp_names is empty; a
// one-component field without comp_names is named `name`.
template <int D>
struct VizField {
  std::string name;
  std::vector<const LevelData<D>*> levels;
  std::vector<std::string> comp_names;

  VizField(std::string n, std::vector<const LevelData<D>*> l, std::vector<std::string> c = {})
      : name(std::move(n)), levels(std::move(l)), comp_names(std::move(c)) {}
};

// Collective over levels[0].comm; each rank writes the boxes it owns (MPI-IO). path must end in .hdf.
// Every level has CellData/vtkGhostType (covered cells flagged); `time`, when given, is written as the
// field array TimeValue of every level.
template <int D>
void write_vtkhdf_amr(const std::string& path, const std::vector<Level<D>>& levels,
                      const std::vector<VizField<D>>& fields, std::optional<double> time = std::nullopt);

// `xmf_path` (ending in .xmf) and its data file (same name, .h5) for one level whose boxes tile
// level.geom.domain exactly; fields use levels[0] only. Collective over level.comm.
template <int D>
void write_xdmf_uniform(const std::string& xmf_path, const Level<D>& level,
                        const std::vector<VizField<D>>& fields, double time);

// A temporal collection listing per-step files written by write_xdmf_uniform or write_xdmf_polylines
// (the steps' .h5 files must sit beside the collection file or be reachable by the same relative paths).
struct XdmfStep {
  double time;
  std::string xmf_path;
};
void write_xdmf_series(const std::string& path, const std::vector<XdmfStep>& steps);
// `path` ends in .series; each step's file (xmf_path: any file ParaView reads, e.g. .hdf) is listed
// relative to the series file's folder with its time. Written atomically by the calling rank.
void write_file_series(const std::string& path, const std::vector<XdmfStep>& steps);

// Per-node data of a polyline set.
struct NodeField {
  std::string name;
  std::vector<double> values;  // one per point
};
// Points are 3-D (z = 0 in 2D); segment s joins points segments[s][0] and segments[s][1] (no segments:
// each point is a vertex cell, topology Polyvertex, for markers); `fields`
// have a value per point, `segment_fields` one per segment. Written by the calling rank alone
// (structures are replicated on every rank).
void write_xdmf_polylines(const std::string& xmf_path, const std::vector<std::array<double, 3>>& points,
                          const std::vector<std::array<int, 2>>& segments,
                          const std::vector<NodeField>& fields, double time,
                          const std::vector<NodeField>& segment_fields = {});

}  // namespace valveflow::amr
