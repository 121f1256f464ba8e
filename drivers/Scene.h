// Scene: a parsed and validated scene file — every declared key with its value (from the file, from a
// `--set key=value` override, or the declared default) and where that value came from, so that any
// later error can point at the line or the override that set it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "drivers/SceneKeys.h"

namespace valveflow::driver {

// A fixed refined region of amr.refine_boxes.
struct RefineRegion {
  int level = 1;
  std::vector<double> lo, hi;  // dim entries each
};

class Scene {
 public:
  // Reads and validates a scene file; `overrides` are "key=value" strings applied after the file.
  // Throws InputError naming the file and line, or the override, and the key.
  static Scene load(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
  // The same from text; `source` names it in messages (e.g. "scene.toml").
  static Scene parse(std::string_view toml, std::string source,
                     const std::vector<std::string>& overrides = {});

  // Typed getters; the key must be declared with that type (else valveflow::Error: a program bug).
  std::int64_t get_int(std::string_view key) const;
  double get_double(std::string_view key) const;
  bool get_bool(std::string_view key) const;
  const std::string& get_string(std::string_view key) const;
  const std::vector<double>& get_doubles(std::string_view key) const;
  const std::vector<std::int64_t>& get_ints(std::string_view key) const;
  std::vector<bool> get_bools(std::string_view key) const;
  const std::vector<std::string>& get_strings(std::string_view key) const;
  const Value& get(std::string_view key) const;

  // True when the file or an override set the key (false: the default applies).
  bool is_set(std::string_view key) const;
  // Set to a value other than its declared default (a resolved scene.toml lists every key with its
  // default and reads back the same, so is_set alone does not say the user asked for it).
  bool given(std::string_view key) const;
  // "scene.toml:7" for a key from the file, "--set grid.n=7" for an override, "default" otherwise.
  std::string where(std::string_view key) const;

  // How many instances of a repeated table the scene has (drivers/SceneKeys.h is_repeated_table):
  // the length of its array of tables, 1 for a single table or none.
  int instances(std::string_view table) const {
    const auto it = instances_.find(table);
    return it == instances_.end() ? 1 : it->second;
  }

  int dim() const { return static_cast<int>(get_int("dim")); }
  const std::string& kind() const { return get_string("scene"); }
  const std::string& source() const { return source_; }
  // Level-0 cells per axis: grid.n along x, the other axes from the domain's aspect ratio.
  std::vector<int> base_cells() const;
  std::vector<RefineRegion> refine_regions() const;

  // The named constants of the [constants] table (and `--set constants.NAME=VALUE`), for formulas
  // (drivers/Expression.h); Scene::where("constants.NAME") locates each.
  std::map<std::string, double> constants() const;

  // The named tables of the [tables] table (and `--set tables.NAME=FILE`): NAME → its file, a
  // relative path taken from the scene file's folder; Scene::where("tables.NAME") locates each.
  std::map<std::string, std::filesystem::path> tables() const;

  // The file a path key (KeyDecl::file) names: a relative path is taken from the scene file's folder.
  std::filesystem::path get_file(const std::string& key) const;

  // The resolved scene as TOML: every key of the common tables and of this scene's kind, then the
  // [constants] and [tables] tables. Path keys are written as absolute paths, so that the file reads the same
  // files from the run directory.
  std::string to_toml() const;

 private:
  struct Entry {
    Value value;
    std::string where;  // empty: default
  };
  Scene() = default;
  void apply_override(std::string_view assignment);
  void fill_defaults_and_validate();
  const Entry& entry(std::string_view key, KeyType t) const;

  std::string source_;
  std::map<std::string, Entry, std::less<>> values_;
  std::map<std::string, int, std::less<>> instances_;
};

}  // namespace valveflow::driver
