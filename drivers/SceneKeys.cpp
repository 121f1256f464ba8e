// The keys common to every scene, and the machinery that turns the declarations into lookups,
// suggestions and the Markdown reference (docs/scenes.md).
#include "drivers/SceneKeys.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "drivers/BoundaryKeys.h"
#include "drivers/ClosedForms.h"
#include "drivers/Expression.h"
#include "drivers/Probes.h"
#include "drivers/Run.h"
#include "models/BoundaryModels.h"

namespace valveflow::driver {

std::string_view type_name(KeyType t) {
  switch (t) {
    case KeyType::Int:
      return "integer";
    case KeyType::Double:
      return "number";
    case KeyType::Bool:
      return "boolean";
    case KeyType::String:
      return "string";
    case KeyType::DoubleArray:
      return "array of numbers";
    case KeyType::IntArray:
      return "array of integers";
    case KeyType::BoolArray:
      return "array of booleans (or 0/1)";
    case KeyType::StringArray:
      return "array of strings";
  }
  return "?";
}

bool is_array(KeyType t) {
  return t == KeyType::DoubleArray || t == KeyType::IntArray || t == KeyType::BoolArray ||
         t == KeyType::StringArray;
}

bool Range::contains(double v) const {
  if (lo && (lo_open ? !(v > *lo) : !(v >= *lo))) return false;
  if (hi && (hi_open ? !(v < *hi) : !(v <= *hi))) return false;
  return true;
}

std::string Range::str() const {
  return fmt::format("{}{}, {}{}", lo && !lo_open ? '[' : '(', lo ? fmt::format("{}", *lo) : "-inf",
                     hi ? fmt::format("{}", *hi) : "inf", hi && !hi_open ? ']' : ')');
}

std::string KeyDecl::table() const {
  const auto dot = name.rfind('.');
  return dot == std::string::npos ? std::string() : name.substr(0, dot);
}

KeyDecl KeyDecl::in(Range r) const {
  KeyDecl k = *this;
  k.range = r;
  return k;
}
KeyDecl KeyDecl::one_of(std::vector<std::string> c) const {
  KeyDecl k = *this;
  k.choices = std::move(c);
  return k;
}
KeyDecl KeyDecl::axis() const {
  KeyDecl k = *this;
  k.per_axis = true;
  return k;
}
KeyDecl KeyDecl::file_path() const {
  KeyDecl k = *this;
  k.file = true;
  return k;
}

namespace {
KeyDecl make(std::string name, KeyType t, std::optional<Value> def, std::string unit, std::string doc) {
  KeyDecl k;
  k.name = std::move(name);
  k.type = t;
  k.def = std::move(def);
  k.unit = std::move(unit);
  k.doc = std::move(doc);
  return k;
}
}  // namespace

KeyDecl int_key(std::string name, std::optional<std::int64_t> def, std::string unit, std::string doc) {
  return make(std::move(name), KeyType::Int, def ? std::optional<Value>(*def) : std::nullopt, std::move(unit),
              std::move(doc));
}
KeyDecl double_key(std::string name, std::optional<double> def, std::string unit, std::string doc) {
  return make(std::move(name), KeyType::Double, def ? std::optional<Value>(*def) : std::nullopt,
              std::move(unit), std::move(doc));
}
KeyDecl bool_key(std::string name, bool def, std::string doc) {
  return make(std::move(name), KeyType::Bool, Value(def), "-", std::move(doc));
}
KeyDecl string_key(std::string name, std::optional<std::string> def, std::string doc) {
  return make(std::move(name), KeyType::String, def ? std::optional<Value>(*def) : std::nullopt, "-",
              std::move(doc));
}
KeyDecl doubles_key(std::string name, std::vector<double> def, std::string unit, std::string doc) {
  return make(std::move(name), KeyType::DoubleArray, Value(std::move(def)), std::move(unit), std::move(doc));
}
KeyDecl ints_key(std::string name, std::vector<std::int64_t> def, std::string unit, std::string doc) {
  return make(std::move(name), KeyType::IntArray, Value(std::move(def)), std::move(unit), std::move(doc));
}
KeyDecl bools_key(std::string name, std::vector<std::int64_t> def, std::string doc) {
  return make(std::move(name), KeyType::BoolArray, Value(std::move(def)), "-", std::move(doc));
}
KeyDecl strings_key(std::string name, std::vector<std::string> def, std::string doc) {
  return make(std::move(name), KeyType::StringArray, Value(std::move(def)), "-", std::move(doc));
}

namespace {

// Units: any scene uses one consistent system; the heart-valve scenes use cgs as the paper does.
std::vector<KeyDecl> common_keys() {
  std::vector<std::string> kinds;
  for (const auto& r : runners()) kinds.push_back(r.name);
  return {
      string_key("scene", std::nullopt, "scene kind: which runner sets up and advances the scene")
          .one_of(kinds),
      int_key("dim", 2, "-", "spatial dimension").one_of({"2", "3"}),

      int_key("grid.n", 64, "-",
              "level-0 cells along x; the other axes follow the domain's aspect ratio (cubic cells)")
          .in(Range::at_least(1)),

      doubles_key("domain.lo", {0, 0, 0}, "cm", "lower corner of the physical domain").axis(),
      doubles_key("domain.hi", {1, 1, 1}, "cm", "upper corner of the physical domain").axis(),
      bools_key("domain.periodic", {0, 0, 0}, "whether each axis is periodic").axis(),

      double_key("time.start", 0.0, "s",
                 "fluid scenes: the simulated start time; negative for a settling or pressurization phase "
                 "before t = 0 (initial formulas, boundary data, models and target motions see t from here)"),
      double_key("time.end", 1.0, "s", "simulated end time (after time.start)"),
      double_key("time.cfl", 0.5, "-", "CFL number of the adaptive time step").in(Range::open_closed(0, 1)),
      double_key("time.dt", 0.0, "s", "fixed time step; 0 chooses it from time.cfl").in(Range::at_least(0)),
      int_key("time.max_steps", 0, "-", "stop after this many steps (0: no limit)").in(Range::at_least(0)),
      string_key("time.cfl_violation", "stop",
                 "when a step's max|u| dt/h would exceed the limit 1 (fluid scenes; on a hierarchy h is each "
                 "level's "
                 "spacing): stop with "
                 "an error naming time.dt, or reduce dt to time.cfl h/max|u| from then on (logged; counted "
                 "as the instrument cfl_reductions)")
          .one_of({"stop", "reduce"}),

      int_key("amr.levels", 1, "-", "number of levels (1: uniform grid)").in(Range::closed(1, 10)),
      int_key("amr.ratio", 2, "-", "refinement ratio between consecutive levels").one_of({"2", "4"}),
      int_key("amr.blocking_factor", 8, "-",
              "every fine box is a union of blocks of this many cells per axis (a power of 2)")
          .in(Range::at_least(1)),
      int_key("amr.max_box_size", 64, "-", "largest box edge in cells (a multiple of amr.blocking_factor)")
          .in(Range::at_least(1)),
      double_key("amr.efficiency", 0.7, "-", "least fraction of tagged cells in a box made by clustering")
          .in(Range::open_closed(0, 1)),
      int_key("amr.nesting_buffer", 2, "-",
              "coarse cells between a fine level's edge and the edge of the next coarser level")
          .in(Range::at_least(1)),
      int_key("amr.tag_buffer", 2, "-", "cells by which tags are grown before clustering")
          .in(Range::at_least(0)),
      bool_key("amr.split_for_ranks", true,
               "halve the largest boxes of a level along blocking-factor lines until the level has at "
               "least one box per MPI rank (no rank idle on a level of few boxes)"),
      int_key("amr.regrid_interval", 0, "-", "steps between regrids (0: grids never change)")
          .in(Range::at_least(0)),
      double_key("amr.tag_vorticity", 0.0, "1/s",
                 "refine the cells where |vorticity| exceeds this (0: none), at the start and every "
                 "amr.regrid_interval steps")
          .in(Range::at_least(0)),
      doubles_key(
          "amr.tag_vorticity_levels", {}, "1/s",
          "per level l = 0, 1, … the |vorticity| above which its cells are refined into level l + 1 (at "
          "most amr.levels − 1 numbers; 0: no vorticity tags on that level; a level past the list takes "
          "the list's last); empty: amr.tag_vorticity on every level"),
      doubles_key("amr.refine_boxes", {}, "cm",
                  "fixed refined regions, flat: per region `level, lo..., hi...` (1 + 2*dim numbers)"),

      string_key("output.dir", "",
                 "output directory; empty: out/<scene file name> (`--out DIR` sets this key)"),
      int_key("output.viz_interval", 0, "-", "steps between visualization files (0: none)")
          .in(Range::at_least(0)),
      int_key("output.checkpoint_interval", 0, "-", "steps between checkpoints (0: only at the end)")
          .in(Range::at_least(0)),
      int_key("output.timeseries_interval", 1, "-", "steps between rows of timeseries.csv")
          .in(Range::at_least(1)),
      double_key("output.progress_interval", 2.0, "s",
                 "least wall time between progress lines on stderr (0: no progress line)")
          .in(Range::at_least(0)),
      // Fluid scenes (taylor_green, ...); scenes without a fluid ignore them.
      double_key("fluid.rho", 1.0, "g/cm^3", "fluid density").in(Range::above(0)),
      double_key("fluid.mu", 0.01, "g/(cm s)", "dynamic viscosity").in(Range::above(0)),
      string_key("fluid.advection", "xsppm7",
                 "advection scheme: Godunov with xsPPM7 or PPM edge values, centred, or none (Stokes)")
          .one_of({"xsppm7", "ppm", "centered", "none"}),
      double_key(
          "fluid.max_cfl", 1.0, "-",
          "largest advective Courant number max|u| dt/h a step accepts (the Godunov schemes are stable "
          "to 1); above 1 only to study an unstable run")
          .in(Range::above(0)),
      double_key(
          "fluid.implicit_predictor_above", 1.0, "-",
          "viscous number nu dt/h^2 (finest spacing) above which the integrator, on one level or on a "
          "hierarchy, takes the viscous term of its Godunov predictor implicitly (0: always; a large value: "
          "never)")
          .in(Range::at_least(0)),
      double_key("solver.rel_tol", 1e-10, "-", "relative residual tolerance of every Poisson/Helmholtz solve")
          .in(Range::open_closed(0, 1)),
      int_key("solver.max_iterations", 100, "-", "iterations before a solve counts as failed")
          .in(Range::at_least(1)),
  };
}

std::vector<KeyDecl> all_keys() {
  std::vector<KeyDecl> keys = common_keys();
  for (KeyDecl& k : probe_keys()) keys.push_back(std::move(k));
  for (KeyDecl& k : boundary_keys()) keys.push_back(std::move(k));
  for (const auto& r : runners())
    for (KeyDecl k : r.keys) {
      k.kind = r.name;
      keys.push_back(std::move(k));
    }
  return keys;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string format_double(double v) {
  std::string s = fmt::format("{}", v);
  if (std::isfinite(v) && s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string quote(const std::string& s) {
  std::string r = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      r += '\\';
      r += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      r += fmt::format("\\u{:04X}", static_cast<unsigned>(c));
    } else {
      r += c;
    }
  }
  return r + "\"";
}

template <class T, class F>
std::string format_array(const std::vector<T>& v, F f) {
  std::vector<std::string> items;
  for (const T& x : v) items.push_back(f(x));
  return fmt::format("[{}]", fmt::join(items, ", "));
}

void markdown_table(std::string& md, const std::vector<const KeyDecl*>& keys) {
  md += "| key | type | default | unit | allowed | description |\n";
  md += "|---|---|---|---|---|---|\n";
  for (const KeyDecl* k : keys) {
    std::string allowed;
    if (k->range) allowed = k->range->str();
    if (!k->choices.empty()) allowed = fmt::format("`{}`", fmt::join(k->choices, "`, `"));
    if (k->per_axis) allowed += allowed.empty() ? "one entry per axis" : "; one entry per axis";
    std::string def = k->def ? fmt::format("`{}`", format_value(*k->def)) : "required";
    if (k->per_axis && k->def) def += " (first dim entries)";
    md += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k->name, type_name(k->type), escape_md(def),
                      k->unit, escape_md(allowed.empty() ? "-" : allowed), escape_md(k->doc));
  }
}

}  // namespace

const std::vector<KeyDecl>& scene_keys() {
  static const std::vector<KeyDecl> keys = all_keys();
  return keys;
}

bool is_repeated_table(std::string_view table) { return table == "structure"; }

std::string instance_key(std::string_view table, int instance, std::string_view leaf) {
  return instance == 0 ? fmt::format("{}.{}", table, leaf) : fmt::format("{}[{}].{}", table, instance, leaf);
}

std::string declared_name(std::string_view name) {
  const auto open = name.find('[');
  const auto dot = name.find('.');
  if (open == std::string_view::npos || dot == std::string_view::npos || open > dot) return std::string(name);
  const auto close = name.find(']', open);
  if (close == std::string_view::npos || close + 1 != dot || close == open + 1 ||
      !is_repeated_table(name.substr(0, open)))
    return std::string(name);
  for (auto i = open + 1; i < close; ++i)
    if (name[i] < '0' || name[i] > '9') return std::string(name);
  return std::string(name.substr(0, open)) + std::string(name.substr(dot));
}

const KeyDecl* find_key(std::string_view name) {
  const std::string declared = declared_name(name);
  for (const auto& k : scene_keys())
    if (k.name == declared) return &k;
  return nullptr;
}

bool listed(std::string_view list, std::string_view word) {
  std::size_t i = 0;
  while (i < list.size()) {
    while (i < list.size() && list[i] == ' ') ++i;
    const std::size_t j = std::min(list.find(' ', i), list.size());
    if (j > i && list.substr(i, j - i) == word) return true;
    i = j;
  }
  return false;
}

bool is_constant_key(std::string_view name) {
  return name.size() > kConstantsTable.size() + 1 &&
         name.substr(0, kConstantsTable.size()) == kConstantsTable && name[kConstantsTable.size()] == '.';
}

bool is_table_key(std::string_view name) {
  return name.size() > kTablesTable.size() + 1 && name.substr(0, kTablesTable.size()) == kTablesTable &&
         name[kTablesTable.size()] == '.';
}

std::string suggest_key(std::string_view name) {
  std::vector<std::string> names;
  for (const auto& k : scene_keys()) names.push_back(k.name);
  // A misspelt constants table: its names are the user's, so the candidate keeps the name.
  if (const auto dot = name.find('.'); dot != std::string_view::npos && dot + 1 < name.size())
    names.push_back(fmt::format("{}.{}", kConstantsTable, name.substr(dot + 1)));
  return suggest(name, names);
}

std::string suggest(std::string_view name, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(name, c);
    if (d < best_d) best_d = d, best = c;
  }
  // Close means a few typing slips, relative to the length of the name.
  return best_d <= std::max<std::size_t>(2, name.size() / 4) ? best : std::string();
}

std::string escape_md(const std::string& s) {
  std::string r;
  for (char c : s) {
    if (c == '|') r += '\\';
    r += c;
  }
  return r;
}

std::string format_value(const Value& v) {
  struct Formatter {
    std::string operator()(std::int64_t x) const { return fmt::format("{}", x); }
    std::string operator()(double x) const { return format_double(x); }
    std::string operator()(bool x) const { return x ? "true" : "false"; }
    std::string operator()(const std::string& x) const { return quote(x); }
    std::string operator()(const std::vector<double>& x) const { return format_array(x, format_double); }
    std::string operator()(const std::vector<std::int64_t>& x) const {
      return format_array(x, [](std::int64_t i) { return fmt::format("{}", i); });
    }
    std::string operator()(const std::vector<std::string>& x) const { return format_array(x, quote); }
  };
  return std::visit(Formatter{}, v);
}

std::string keys_markdown() {
  std::string md =
      "# Scene keys\n\n"
      "<!-- Generated by `valveflow keys > docs/scenes.md`; edit drivers/SceneKeys.cpp or the scene's\n"
      "     runner instead, then regenerate. A test fails when this file is out of date. -->\n\n"
      "A scene is a TOML file. `key = value` lines under a `[table]` header define the key `table.key`;\n"
      "dotted keys (`grid.n = 64`) and inline tables mean the same. Every key below may be given on the\n"
      "command line as `--set key=value` (arrays as `--set domain.hi=[2,1]`), which wins over the file.\n"
      "Keys not listed here are errors (but for the names of [`[constants]`](#constants) and\n"
      "[`[tables]`](#tables)), as are values\n"
      "of the wrong type or outside the allowed range.\n"
      "A key marked *one entry per axis* takes exactly `dim` entries; its default is cut to `dim`.\n"
      "Units: any consistent system; the units column names the cgs unit the heart-valve scenes use.\n\n"
      "`amr.refine_boxes` lists fixed refined regions as one flat array, `1 + 2*dim` numbers per\n"
      "region: the finest level that must cover it (1 .. amr.levels-1), then its lower and its upper\n"
      "physical corner. `refine_boxes = [1, 0.2, 0.2, 0.6, 0.6]` asks level 1 to cover\n"
      "[0.2, 0.6]^2 in 2D; the coarser levels are grown to nest it properly.\n\n"
      "The `[boundary.x_lo]` … `[boundary.z_hi]` tables give each domain face one region (the whole\n"
      "face, a disc or a rectangle, in the face's tangential coordinates in increasing axis order) of\n"
      "prescribed velocity or pressure, with a no-slip wall around it; a face left out is a wall. Only\n"
      "the scene kinds that say so read them. Each datum (speed, velocity, flow rate, pressure) is a\n"
      "number times a time factor: the formula `waveform` in t or a CSV `table` of t,value rows,\n"
      "repeated every `period` when that is positive. For example, a parabolic inflow of 80 cm^3/s\n"
      "through a disc on x = lo, modulated by a measured waveform that repeats every 0.75 s, and a\n"
      "pressure on a disc at x = hi that rises to 100 dyn/cm^2 over 0.05 s and then oscillates:\n\n"
      "```toml\n[boundary.x_lo]\nkind = \"velocity\"\nregion = \"disc\"\ncenter = [0.5, 0.5]\n"
      "radius = 0.3\nflow_rate = 80.0\nprofile = \"parabolic\"\n"
      "table = \"inflow.csv\"   # rows t,value\nperiod = 0.75\n\n[boundary.x_hi]\nkind = \"pressure\"\n"
      "region = \"disc\"\ncenter = [0.5, 0.5]\nradius = 0.3\npressure = 100.0\n"
      "waveform = \"ramp(t, 0, 0.05)*(1 + 0.2*sin(2*pi*t/0.8))\"\n```\n\n"
      "`valveflow run` writes the resolved scene (every key, defaults filled) to `DIR/scene.toml`.\n";
  std::vector<std::string> tables;
  for (const auto& k : scene_keys())
    if (k.kind.empty() && std::find(tables.begin(), tables.end(), k.table()) == tables.end())
      tables.push_back(k.table());
  for (const auto& t : tables) {
    md += t.empty() ? std::string("\n## Top level\n\n") : fmt::format("\n## [{}]\n\n", t);
    std::vector<const KeyDecl*> keys;
    for (const auto& k : scene_keys())
      if (k.kind.empty() && k.table() == t) keys.push_back(&k);
    markdown_table(md, keys);
  }
  md += fmt::format(
      "\n## [constants]\n\n"
      "Named numbers for the keys that take a formula. Each `name = number` line (an integer or a float)\n"
      "defines one; the names are the scene's own, declared nowhere else, and `--set constants.NAME=VALUE`\n"
      "sets one or adds a new one. A name starts with a letter or `_` and holds only letters, digits and\n"
      "`_`; it may not be a variable of the formulas (`x`, `y`, `z`, `t`), a built-in constant (`pi`,\n"
      "`_pi`, `_e`, `mmHg` = 1333.224 dyn/cm², so that `120*mmHg` is a pressure in cgs) or a function. In a "
      "scene of kind `fluid` every formula also has the fluid's own\n"
      "`rho` (fluid.rho), `mu` (fluid.mu) and `nu` (mu/rho) and the box's sides `Lx`, `Ly` (and `Lz` in\n"
      "3D; domain.hi − domain.lo), so that `--set fluid.mu=...` or `--set domain.hi=...` changes an exact\n"
      "solution with the flow; the [constants] of a fluid scene may not name them.\n\n"
      "```toml\n[constants]\nk = 6.283185307179586   # 2 pi\nU = 1.0\n```\n\n"
      "A formula is a string in muParser's syntax (muParser 2.3) of the variables `x`, `y`, `z` (3D only)\n"
      "and `t`, the constants and numbers, e.g. the Taylor–Green velocity\n"
      "`\"-cos(k*x)*sin(k*y)*exp(-2*k^2*nu*t)\"`: `+ - * / ^` (`^` binds tighter than a sign: `-k^2` is\n"
      "`-(k^2)`), comparisons `< <= > >= == !=`, `&&`, `||`, `c ? a : b`, and the functions\n\n"
      "`{}`\n\n"
      "(`log` and `ln` are the natural logarithm, `rint` rounds halves up, `min`, `max`, `sum` and `avg`\n"
      "take any number of arguments). Five are the scene's own, for time functions: `ramp(t, t0, t1)` is 0\n"
      "before t0, 1 after t1 and linear between; `smooth_ramp(t, t0, t1)` the same with a continuous slope\n"
      "(½(1 − cos π·ramp)); `pulse(t, t0, t1)` the bump sin²(π(t − t0)/(t1 − t0)) on [t0, t1], 0 outside;\n"
      "`mod(a, b)` is a − b·floor(a/b), in [0, b) (so `f(mod(t, 0.8))` repeats every 0.8 s); `clamp(v, lo,\n"
      "hi)`. A ventricular pressure of 120 mmHg for 0.2 s between 0.1 s ramps, every 0.8 s, is\n"
      "`\"120*mmHg*(ramp(mod(t,0.8),0,0.1) - ramp(mod(t,0.8),0.3,0.4))\"`. An unknown name or a syntax error "
      "in a formula is an input error\n"
      "naming the key.\n",
      fmt::join(expression_functions(), "`, `"));
  md +=
      "\n## [tables]\n\n"
      "Measured data for the formulas. Each `name = \"file.csv\"` line makes `name(s)` a function of every\n"
      "formula of the scene: the linear interpolation at s of the file's rows `t,value` (or `t value`;\n"
      "an optional header line, `#` comments and blank lines skipped; t strictly increasing), its end\n"
      "values held outside them. A relative file is taken from the scene file's folder (the run's\n"
      "resolved scene.toml names it absolutely), and `--set tables.NAME=FILE` sets one or adds one. The\n"
      "names follow the rules of [constants] and may not be a constant's. A table is what makes a\n"
      "measured waveform or motion a formula: the papillary points' streamwise excursion, repeated\n"
      "every 0.75 s beat, is\n\n"
      "```toml\n[tables]\ncap = \"papillary_excursion.csv\"   # rows t (s), excursion (cm)\n\n"
      "[structure]\ntarget_motion = [\"x + cap(mod(t, 0.75))\", \"y\", \"z\"]\n```\n\n"
      "A file that cannot be read, a row that is not two numbers or a t that does not increase is an input\n"
      "error naming the key, the file and the line.\n";
  md +=
      "\n## Closed forms\n\n"
      "Exact solutions that a formula cannot say are written in C++ (drivers/ClosedForms.h, where\n"
      "`register_closed_form` adds one) and named by the `fluid` kind's key `flow.exact`, in place of\n"
      "`flow.exact_u` and `flow.exact_p`; each checks that the scene is its flow:\n\n";
  for (const ClosedFormInfo& c : closed_forms())
    md += fmt::format("- `{}`{}: {}\n", c.name, c.dim ? fmt::format(" ({}D)", c.dim) : std::string(), c.doc);
  md +=
      "\n## Boundary models\n\n"
      "`boundary.FACE.model` names a reduced model (models/BoundaryModels.h, where "
      "`register_boundary_model`\n"
      "adds one) that gives a region its pressure, or the factor of its inflow `speed`, at every step, and\n"
      "is fed the flow rate out through the face after it (explicit, lagged by one step); its state is in\n"
      "the checkpoints. `boundary.FACE.model_parameters` lists its parameters in this order:\n\n";
  for (const models::BoundaryModelInfo& m : models::boundary_models())
    md += fmt::format("- `{}` ({} regions; parameters {}): {}\n", m.name, m.regions,
                      fmt::join(m.parameters, ", "), m.doc);
  md +=
      "\n## Former scene kinds\n\n"
      "The kinds `taylor_green`, `taylor_green_dirichlet`, `advected_vortex`, `lid_cavity`,\n"
      "`poiseuille_channel`, `poiseuille_pipe` and `ethier_steinman` were C++ runners; their scene files in\n"
      "drivers/scenes/ are now of kind `fluid`, with the same runs (the same state_digest when they were\n"
      "converted; tests/drivers/test_scene_regression.cpp checks their errors and instruments against the\n"
      "numbers the kinds gave, kept in regression_data/scenes/). Their keys became:\n\n"
      "| former key | now |\n|---|---|\n"
      "| `taylor_green.wavenumber` | `constants.k` = 2π·wavenumber/side |\n"
      "| `taylor_green.amplitude` | a factor in `flow.u`, `flow.exact_u` (and its square in `flow.exact_p`) "
      "|\n"
      "| `taylor_green.tag_vorticity`, `advected_vortex.tag_vorticity` | `amr.tag_vorticity` |\n"
      "| `advected_vortex.swirl`, `.core`, `.center`, `.background` | `constants.W`, `s0`, `cx` and `cy`, "
      "`Ux` and `Uy` |\n"
      "| `cavity.reynolds` | `fluid.mu` = ρ·flow.speed·side/Re |\n"
      "| `cavity.steady_tol`, `channel.steady_tol`, `pipe.steady_tol` | `flow.steady_tol` |\n"
      "| `channel.pressure_drop` | `boundary.x_lo.pressure` with `constants.p_in` |\n"
      "| `ethier.a`, `ethier.d` | `constants.a`, `constants.d` |\n\n"
      "and their instruments: `flux` and `flux_mid` (the mean over the length) → `flux_x_lo` (through\n"
      "x = lo; the same at steady state); `flux_in`, `flux_out` → `flux_x_lo`, `flux_x_hi`;\n"
      "`flux_rel_error` → |flux_x_lo − flux_exact| / flux_exact; `peak_velocity` → the errors of u;\n"
      "`iterations` → the time-series column of that name. A file that still names one of the\n"
      "kinds is an input error that points to its scene file.\n";
  for (const auto& r : runners()) {
    md += fmt::format("\n## Scene kind `{}`\n\n{}\n", r.name, r.doc);
    std::vector<const KeyDecl*> keys;
    for (const auto& k : scene_keys())
      if (k.kind == r.name) keys.push_back(&k);
    if (keys.empty()) {
      md += "\nNo keys of its own.\n";
    } else {
      md += "\n";
      markdown_table(md, keys);
    }
  }
  return md;
}

}  // namespace valveflow::driver
