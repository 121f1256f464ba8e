// Structure builders and their registry, the way boundary models are registered
// (models/BoundaryModels.h): a scene names one with `structure.kind = "NAME"` and gives its
// parameters as structure.* keys; the builder makes the ib::Structure from them. Each registers its
// name, the dimensions it builds in, the shared structure keys it reads (declared by the driver:
// nodes, start, end, …), the keys of its own (declared here, documented with the others by
// `valveflow keys`), and its build functions. A structure key that neither the chosen builder reads
// nor every kind reads is an error. register_structure_builder adds one of one's own before the scene
// is read (docs/extending.md). Filled on first use with:
//   ellipse, ellipsoid, thick_ellipse, fiber, wall   the membranes, shells, fibers and 2D walls of
//                                                      ib/Structure.h;
//   ibamr_files, structure_file                       structures read from files (ib/IbamrFiles.h,
//                                                      ib/StructureFile.h);
//   aortic_root, aortic_leaflets                      the paper's aortic root and its three leaflets
//                                                      (models/AorticValve.h, docs/valves.md).
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "ib/Structure.h"

namespace valveflow::models {

// What a builder reads: the keys of one [[structure]] table, by their last part ("nodes" for
// structure[1].nodes), and the grid it is built for.
class StructureInput {
 public:
  virtual ~StructureInput() = default;
  virtual const std::string& name() const = 0;
  virtual double number(const char* leaf) const = 0;
  virtual std::int64_t integer(const char* leaf) const = 0;
  virtual const std::vector<double>& numbers(const char* leaf) const = 0;
  virtual const std::string& text(const char* leaf) const = 0;
  // The formula of a text key as a function of x (2D walls y = f(x)).
  virtual std::function<double(double)> curve(const char* leaf) const = 0;
  // A file key's path, resolved against the scene file's folder.
  virtual std::filesystem::path file(const char* leaf) const = 0;
  // Where the key is set ("scene.toml:12"), for messages, and its full name ("structure[1].nodes").
  virtual std::string where(const char* leaf) const = 0;
  virtual std::string key(const char* leaf) const = 0;
  virtual double finest_spacing() const = 0;
  // The domain's sides.
  virtual std::vector<double> lo() const = 0;
  virtual std::vector<double> hi() const = 0;
};

// A key of a builder's own: structure.LEAF, a number, a list of numbers, an integer or a text.
struct BuilderKey {
  enum class Type { Number, Numbers, Integer, Text };
  std::string leaf;
  Type type = Type::Number;
  std::vector<double> value;  // the default: one entry for Number and Integer, the list for Numbers
  std::string text;           // the default of a Text key
  std::string unit = "-", doc;
  std::vector<std::string> choices;  // Text: its allowed values (empty: any)
  std::optional<double> at_least;    // Number, Integer: the least value allowed
  bool above = false;                // the least value itself is refused
};

// A number key, ≥ at_least (> it when `above`) when given.
inline BuilderKey number_key(std::string leaf, double def, std::string unit, std::string doc,
                             std::optional<double> at_least = {}, bool above = false) {
  BuilderKey k;
  k.leaf = std::move(leaf);
  k.value = {def};
  k.unit = std::move(unit);
  k.doc = std::move(doc);
  k.at_least = at_least;
  k.above = above;
  return k;
}
// A text key, one of `choices` when they are given.
inline BuilderKey text_key(std::string leaf, std::string def, std::string doc,
                           std::vector<std::string> choices = {}) {
  BuilderKey k;
  k.leaf = std::move(leaf);
  k.type = BuilderKey::Type::Text;
  k.text = std::move(def);
  k.doc = std::move(doc);
  k.choices = std::move(choices);
  return k;
}

struct StructureBuilderInfo {
  std::string name, doc;
  std::vector<int> dims{2, 3};     // the dimensions it builds in
  std::vector<std::string> reads;  // the shared structure keys it reads (their last part)
  std::vector<BuilderKey> keys;    // its own keys
  std::function<ib::Structure<2>(const StructureInput&)> build2;
  std::function<ib::Structure<3>(const StructureInput&)> build3;

  // Whether it reads the key structure.LEAF (shared or own).
  bool reads_key(const std::string& leaf) const;
};

// Every registered builder, alphabetical.
std::vector<StructureBuilderInfo> structure_builders();
// The builder of that name, or false (thread-safe).
bool find_structure_builder(const std::string& name, StructureBuilderInfo& out);
// Adds or replaces a builder (thread-safe).
void register_structure_builder(StructureBuilderInfo info);

// The structure of builder `kind` in dimension D; InputError naming the key when the builder does not
// exist or does not build in D.
template <int D>
ib::Structure<D> build_structure(const std::string& kind, const StructureInput& in);

}  // namespace valveflow::models
