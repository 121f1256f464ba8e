// valveflow's own structure format: a structure as named arrays (a "record"), written to an HDF5
// file by write_structure_file and read back, strictly, by read_structure_file; checkpoints keep the
// same record under "ib.<name>." (ib/IBMethod.h), so a checkpoint holds the whole structure.
//
// Record (every entry a vector of doubles; node indices are whole numbers, 0-based):
//   X                 N·D  node positions, node after node
//   spring.a, .b      M    end nodes        spring.k, .rest, .ref  M  stiffness, rest and reference length
//   spring.law        M    law index        spring.p               M·4  law parameters
//   spring.family     M    family index
//   beam.nodes        B·3  prev, mid, next  beam.k  B   beam.C  B·D  reference curvature
//   beam.family       B
//   target.node       T    target.k, .damping  T    target.X0  T·D
//   anchor            A
//   set.NAME          the nodes of node set NAME (any number of sets, each its own entry)
// The file (docs/ib.md "Structure files"): attributes format = "valveflow-structure", version = 1,
// dim, name, families (the family names, one per line) and sets (the node set names, one per line;
// files without it have no sets) on the root group; each record entry a
// dataset of that name (2-D where the record says N·D etc.). Reading checks the format, the version,
// the dimension, every size against N, M, B, T, A, node and family indices, and then Structure::check.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "ib/Structure.h"

namespace valveflow::ib {

inline constexpr const char* kStructureFormat = "valveflow-structure";
inline constexpr int kStructureVersion = 1;

using StructureRecord = std::map<std::string, std::vector<double>>;

template <int D>
StructureRecord structure_record(const Structure<D>& s);
// The structure of a record (name and families given); InputError naming `where` and the entry when
// a size or an index is wrong.
template <int D>
Structure<D> structure_from_record(const StructureRecord& r, const std::string& name,
                                   const std::vector<std::string>& families, const std::string& where);

// Written by the calling rank alone, under a temporary name and renamed.
template <int D>
void write_structure_file(const std::filesystem::path& file, const Structure<D>& s);
// InputError naming the file: not HDF5, another format or version, another dimension, a missing
// entry, wrong sizes or indices.
template <int D>
Structure<D> read_structure_file(const std::filesystem::path& file);

}  // namespace valveflow::ib
