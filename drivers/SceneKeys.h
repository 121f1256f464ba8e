// SceneKeys: every key a scene file may hold, declared once with its type, default, unit, allowed
// values and one line of documentation. The declaration drives the parser (Scene.cpp), its error
// messages, `valveflow keys` and docs/scenes.md. Keys common to every scene are declared in
// SceneKeys.cpp; a scene kind (the `scene` key) declares its own keys in its runner (Runners.cpp).
// The one exception: the names of the [constants] table (`constants.NAME`, any number) are the user's.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace valveflow::driver {

enum class KeyType { Int, Double, Bool, String, DoubleArray, IntArray, BoolArray, StringArray };

// A value of any key type. A bool array is held as a std::vector<std::int64_t> of 0/1, which is also
// how a scene may write it (`periodic = [1, 0]` or `[true, false]`).
using Value = std::variant<std::int64_t, double, bool, std::string, std::vector<double>,
                           std::vector<std::int64_t>, std::vector<std::string>>;

std::string_view type_name(KeyType t);  // "integer", "array of numbers", ...
bool is_array(KeyType t);

// A numeric interval applied to a number or to every entry of a numeric array.
struct Range {
  std::optional<double> lo, hi;
  bool lo_open = false, hi_open = false;
  bool contains(double v) const;
  std::string str() const;  // "(0, 1]", "[1, inf)"

  static Range at_least(double lo) { return {lo, {}, false, false}; }
  static Range above(double lo) { return {lo, {}, true, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
};

struct KeyDecl {
  std::string name;  // dotted: table.key
  KeyType type = KeyType::Int;
  std::optional<Value> def;  // nullopt: the key is required
  std::string unit = "-";
  std::string doc;                   // one line
  std::optional<Range> range;        // numbers only
  std::vector<std::string> choices;  // allowed values, compared with the formatted value
  bool per_axis = false;             // an array with one entry per axis: length dim, default cut to dim
  std::string kind;                  // "" for every scene, else the scene kind that owns the key
  bool file = false;                 // a file path, relative to the scene file's folder

  std::string table() const;  // "grid" for grid.n, "" for top-level keys

  // Fluent modifiers, so that a declaration reads as one line per key.
  KeyDecl in(Range r) const;
  KeyDecl one_of(std::vector<std::string> c) const;
  KeyDecl axis() const;
  KeyDecl file_path() const;
};

// Constructors of declarations, one per type. A default of nullopt makes the key required.
KeyDecl int_key(std::string name, std::optional<std::int64_t> def, std::string unit, std::string doc);
KeyDecl double_key(std::string name, std::optional<double> def, std::string unit, std::string doc);
KeyDecl bool_key(std::string name, bool def, std::string doc);
KeyDecl string_key(std::string name, std::optional<std::string> def, std::string doc);
KeyDecl doubles_key(std::string name, std::vector<double> def, std::string unit, std::string doc);
KeyDecl ints_key(std::string name, std::vector<std::int64_t> def, std::string unit, std::string doc);
KeyDecl bools_key(std::string name, std::vector<std::int64_t> def, std::string doc);
KeyDecl strings_key(std::string name, std::vector<std::string> def, std::string doc);

// All keys: the common ones followed by each scene kind's, in declaration order.
const std::vector<KeyDecl>& scene_keys();
// The declaration of a key; an instance of a repeated table ("structure[2].kind") finds its table's
// ("structure.kind").
const KeyDecl* find_key(std::string_view name);
// Tables a scene may give several times, as an array of tables (`[[structure]]` …). The first
// instance's keys are "structure.KEY", the i-th's (i ≥ 1) "structure[i].KEY".
bool is_repeated_table(std::string_view table);
std::string instance_key(std::string_view table, int instance, std::string_view leaf);
// "structure[2].kind" → "structure.kind"; other names unchanged.
std::string declared_name(std::string_view name);
// The table of named constants for formulas, `constants.NAME = number` (drivers/Expression.h).
inline constexpr std::string_view kConstantsTable = "constants";
// True for "constants.NAME" (any NAME, checked when the scene is read).
bool is_constant_key(std::string_view name);
// The table of named tables for formulas, `tables.NAME = "file.csv"`: NAME(s) in every formula is
// the linear interpolation of the file's (t, value) rows at s (drivers/Expression.h).
inline constexpr std::string_view kTablesTable = "tables";
// True for "tables.NAME" (any NAME, checked when the scene is read).
bool is_table_key(std::string_view name);
// Whether `word` is one of the space-separated words of `list` (the kinds a key applies to, …).
bool listed(std::string_view list, std::string_view word);
// The declared key nearest to `name` by edit distance (for "did you mean"), or "" when none is close.
std::string suggest_key(std::string_view name);
// The candidate nearest to `name` by edit distance, or "" when none is within a few typing slips.
std::string suggest(std::string_view name, const std::vector<std::string>& candidates);

// Formats a value the way TOML writes it (also used for messages and docs).
std::string format_value(const Value& v);
// `s` with '|' escaped, for a cell of a Markdown table.
std::string escape_md(const std::string& s);
// The Markdown reference of every key: what `valveflow keys` prints and docs/scenes.md holds.
std::string keys_markdown();

}  // namespace valveflow::driver
