// Scene loading: TOML through toml++, then `--set` overrides, then defaults, then validation against
// the declarations of SceneKeys — per key (type, range, choices, one entry per axis) and across keys
// (domain, blocking, refined regions, and whatever the scene kind's runner checks).
#include "drivers/Scene.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <variant>

#include "amr/Error.h"
#include "drivers/BoundaryKeys.h"
#include "drivers/Expression.h"
#include "drivers/Probes.h"
#include "drivers/Run.h"

namespace valveflow::driver {

namespace {

std::string describe(const toml::node& n) {
  if (auto s = n.as_string()) return fmt::format("string {}", format_value(Value(std::string(s->get()))));
  if (auto i = n.as_integer()) return fmt::format("integer {}", i->get());
  if (auto f = n.as_floating_point()) return fmt::format("number {}", format_value(Value(f->get())));
  if (auto b = n.as_boolean()) return fmt::format("boolean {}", b->get());
  if (n.is_array()) return "an array";
  if (n.is_table()) return "a table";
  return "a date or time";
}

// "an integer", "a number", ...: the type with its article, for messages.
std::string type_phrase(KeyType t) {
  const std::string_view n = type_name(t);
  return std::string(n.find_first_of("aeiou") == 0 ? "an " : "a ") + std::string(n);
}

[[noreturn]] void type_error(const std::string& where, const KeyDecl& k, const std::string& got) {
  throw InputError(fmt::format("{}: key '{}' must be {}, got {}", where, k.name, type_phrase(k.type), got));
}

// Converts a TOML node to the declared type of k; `where` locates it for messages.
Value to_value(const toml::node& n, const KeyDecl& k, const std::string& where) {
  switch (k.type) {
    case KeyType::Int:
      if (auto i = n.as_integer()) return Value(i->get());
      break;
    case KeyType::Double:
      if (auto i = n.as_integer()) return Value(static_cast<double>(i->get()));
      if (auto f = n.as_floating_point()) return Value(f->get());
      break;
    case KeyType::Bool:
      if (auto b = n.as_boolean()) return Value(b->get());
      break;
    case KeyType::String:
      if (auto s = n.as_string()) return Value(std::string(s->get()));
      break;
    default: {
      const toml::array* a = n.as_array();
      if (!a) break;
      std::vector<double> d;
      std::vector<std::int64_t> ints;
      std::vector<std::string> strs;
      for (const toml::node& e : *a) {
        const auto bad = [&] { type_error(where, k, "an array holding " + describe(e)); };
        if (k.type == KeyType::DoubleArray) {
          if (auto i = e.as_integer())
            d.push_back(static_cast<double>(i->get()));
          else if (auto f = e.as_floating_point())
            d.push_back(f->get());
          else
            bad();
        } else if (k.type == KeyType::IntArray) {
          if (auto i = e.as_integer())
            ints.push_back(i->get());
          else
            bad();
        } else if (k.type == KeyType::BoolArray) {
          if (auto b = e.as_boolean())
            ints.push_back(b->get() ? 1 : 0);
          else if (auto i = e.as_integer(); i && (i->get() == 0 || i->get() == 1))
            ints.push_back(i->get());
          else
            bad();
        } else {
          if (auto s = e.as_string())
            strs.push_back(std::string(s->get()));
          else
            bad();
        }
      }
      if (k.type == KeyType::DoubleArray) return Value(std::move(d));
      if (k.type == KeyType::StringArray) return Value(std::move(strs));
      return Value(std::move(ints));
    }
  }
  type_error(where, k, describe(n));
}

bool is_table_prefix(const std::string& name) {
  const std::string p = name + ".";
  for (const auto& k : scene_keys())
    if (k.name.compare(0, p.size(), p) == 0) return true;
  return false;
}

[[noreturn]] void unknown_key(const std::string& where, const std::string& name) {
  const std::string s = suggest_key(name);
  throw InputError(fmt::format("{}: unknown key '{}'{}", where, name,
                               s.empty() ? std::string(" (`valveflow keys` lists every key)")
                                         : fmt::format(" (did you mean '{}'?)", s)));
}

[[noreturn]] void unknown_table(const std::string& where, const std::string& name) {
  std::vector<std::string> tables;
  for (const auto& k : scene_keys())
    for (auto dot = k.name.find('.'); dot != std::string::npos; dot = k.name.find('.', dot + 1))
      tables.push_back(k.name.substr(0, dot));
  tables.emplace_back(kConstantsTable);
  tables.emplace_back(kTablesTable);
  const std::string s = suggest(name, tables);
  throw InputError(fmt::format("{}: unknown table [{}]{}", where, name,
                               s.empty() ? std::string(" (`valveflow keys` lists every key)")
                                         : fmt::format(" (did you mean [{}]?)", s)));
}

// A constant `constants.NAME` is not declared: any NAME that formulas can use, any finite number.
KeyDecl constant_decl(const std::string& name) {
  return double_key(name, std::nullopt, "-", "named constant");
}

void check_constant_name(const std::string& name, const std::string& where) {
  if (const std::string p = constant_name_problem(name.substr(kConstantsTable.size() + 1)); !p.empty())
    throw InputError(fmt::format("{}: key '{}': bad constant name: {}", where, name, p));
}

Value constant_value(const toml::node& n, const std::string& name, const std::string& where) {
  check_constant_name(name, where);
  const Value v = to_value(n, constant_decl(name), where);
  if (!std::isfinite(std::get<double>(v)))
    throw InputError(
        fmt::format("{}: key '{}' must be a finite number, got {}", where, name, format_value(v)));
  return v;
}

// A table `tables.NAME = "file"`: NAME must be a name a formula can call, the file a non-empty string
// (null: not a string).
Value table_value(const std::string* file, const std::string& name, const std::string& where) {
  if (const std::string p = constant_name_problem(name.substr(kTablesTable.size() + 1)); !p.empty())
    throw InputError(fmt::format("{}: key '{}': bad table name: {}", where, name, p));
  if (!file || file->empty())
    throw InputError(fmt::format(
        "{}: key '{}' must be the name of a CSV file of t,value rows, e.g. \"papillary.csv\"", where, name));
  return Value(*file);
}

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return std::string(s.substr(b, e - b + 1));
}

std::vector<double> as_doubles(const Value& v) {
  if (auto d = std::get_if<double>(&v)) return {*d};
  if (auto i = std::get_if<std::int64_t>(&v)) return {static_cast<double>(*i)};
  if (auto a = std::get_if<std::vector<double>>(&v)) return *a;
  if (auto a = std::get_if<std::vector<std::int64_t>>(&v)) return {a->begin(), a->end()};
  return {};
}

std::size_t length(const Value& v) {
  if (auto a = std::get_if<std::vector<double>>(&v)) return a->size();
  if (auto a = std::get_if<std::vector<std::int64_t>>(&v)) return a->size();
  if (auto a = std::get_if<std::vector<std::string>>(&v)) return a->size();
  return 1;
}

// Cuts a per-axis default (declared for 3 axes) to dim entries.
Value cut_to_dim(const Value& v, int dim) {
  return std::visit(
      [dim](const auto& x) -> Value {
        using T = std::decay_t<decltype(x)>;
        if constexpr (requires(T y) { y.resize(0); } && !std::is_same_v<T, std::string>) {
          T y = x;
          if (y.size() > static_cast<std::size_t>(dim)) y.resize(dim);
          return Value(std::move(y));
        } else {
          return Value(x);
        }
      },
      v);
}

}  // namespace

Scene Scene::load(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  std::ifstream in(file, std::ios::binary);
  if (!in || std::filesystem::is_directory(file))
    throw InputError(fmt::format("{}: cannot read the scene file (does it exist?)", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse(ss.str(), file.string(), overrides);
}

Scene Scene::parse(std::string_view text, std::string source, const std::vector<std::string>& overrides) {
  Scene s;
  s.source_ = std::move(source);
  toml::table root;
  try {
    root = toml::parse(text, s.source_);
  } catch (const toml::parse_error& e) {
    throw InputError(
        fmt::format("{}:{}: TOML syntax error: {}", s.source_, e.source().begin.line, e.description()));
  }
  // Flatten the nested tables into dotted names, each checked against the declarations.
  const auto walk = [&s](const auto& self, const toml::table& t, const std::string& prefix) -> void {
    for (const auto& [key, node] : t) {
      const std::string name =
          prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
      const std::string where = fmt::format("{}:{}", s.source_, node.source().begin.line);
      // [constants] and [tables]: their names are the scene's own, each value checked by `value`.
      const auto named = [&](const char* what, const char* line, const auto& value) {
        const toml::table* sub = node.as_table();
        if (!sub)
          throw InputError(fmt::format("{}: '{}' is a table of named {} ([{}], then `{}` lines), not a value",
                                       where, name, what, name, line));
        for (const auto& [nkey, nnode] : *sub) {
          const std::string nname = fmt::format("{}.{}", name, nkey.str());
          const std::string nwhere = fmt::format("{}:{}", s.source_, nnode.source().begin.line);
          s.values_[nname] = Entry{value(nnode, nname, nwhere), nwhere};
        }
      };
      if (name == kConstantsTable) {
        named("constants", "name = number", constant_value);
        continue;
      }
      if (name == kTablesTable) {
        named("tables", "name = \"file.csv\"",
              [](const toml::node& n, const std::string& nm, const std::string& w) {
                const auto* file = n.as_string();
                const std::string file_text = file ? std::string(file->get()) : std::string();
                return table_value(file ? &file_text : nullptr, nm, w);
              });
        continue;
      }
      const KeyDecl* k = find_key(name);
      if (const toml::array* arr = node.as_array(); arr && !k && is_repeated_table(name)) {
        // [[structure]] …: instance i's keys are structure[i].KEY (instance 0: structure.KEY).
        if (arr->empty() || !arr->is_array_of_tables())
          throw InputError(fmt::format("{}: '{}' is a table or an array of tables ([[{}]]), not a value",
                                       where, name, name));
        for (std::size_t i = 0; i < arr->size(); ++i)
          self(self, *arr->get(i)->as_table(), i == 0 ? name : fmt::format("{}[{}]", name, i));
        s.instances_[name] = static_cast<int>(arr->size());
        continue;
      }
      if (const toml::table* sub = node.as_table(); sub && !k) {
        if (!is_table_prefix(name)) unknown_table(where, name);
        self(self, *sub, name);
        continue;
      }
      if (!k && is_table_prefix(name)) {
        std::vector<std::string> inside;
        for (const auto& d : scene_keys())
          if (d.name.compare(0, name.size() + 1, name + ".") == 0) inside.push_back(d.name);
        throw InputError(fmt::format("{}: '{}' is a table of keys ({}), not a value", where, name,
                                     fmt::join(inside, ", ")));
      }
      if (!k) unknown_key(where, name);
      s.values_[name] = Entry{to_value(node, *k, where), where};
    }
  };
  walk(walk, root, "");
  for (const auto& o : overrides) s.apply_override(o);
  s.fill_defaults_and_validate();
  return s;
}

void Scene::apply_override(std::string_view assignment) {
  const std::string where = fmt::format("--set {}", assignment);
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos)
    throw InputError(fmt::format("{}: expected key=value, e.g. --set grid.n=128", where));
  const std::string name = trim(assignment.substr(0, eq));
  const std::string text = trim(assignment.substr(eq + 1));
  if (name == kConstantsTable)
    throw InputError(fmt::format("{}: set one constant at a time, e.g. --set constants.k=6.28", where));
  if (name == kTablesTable)
    throw InputError(fmt::format("{}: set one table at a time, e.g. --set tables.cap=cap.csv", where));
  const KeyDecl* k = find_key(name);
  if (!k && !is_constant_key(name) && !is_table_key(name)) unknown_key(where, name);
  if (k && declared_name(name) != name) {
    const std::string table = k->table();
    const int i = std::stoi(name.substr(table.size() + 1));
    if (i >= instances(table))
      throw InputError(fmt::format("{}: the scene has {} [[{}]] table(s), numbered 0 to {}; there is no {}",
                                   where, instances(table), table, instances(table) - 1, i));
  }
  // The value is read as a TOML value, so `[2,1]`, `1e-3` and `"a b"` mean what they mean in a file;
  // a string may also be given bare (`--set output.dir=out/x`).
  toml::table t;
  bool parsed = true;
  try {
    t = toml::parse(std::string_view("v = " + text), std::string_view("--set"));
  } catch (const toml::parse_error&) {
    parsed = false;
  }
  if (!k && is_table_key(name)) {  // tables.NAME, which may be new; the file given bare or quoted
    const std::string file = parsed && t["v"].is_string() ? std::string(*t["v"].value<std::string>()) : text;
    values_[name] = Entry{table_value(&file, name, where), where};
    return;
  }
  if (!k) {  // constants.NAME, which may be new
    check_constant_name(name, where);
    if (!parsed) type_error(where, constant_decl(name), fmt::format("\"{}\"", text));
    values_[name] = Entry{constant_value(*t.get("v"), name, where), where};
    return;
  }
  if (k->type == KeyType::String && (!parsed || !t["v"].is_string())) {
    values_[name] = Entry{Value(text), where};
    return;
  }
  if (!parsed) type_error(where, *k, fmt::format("\"{}\"", text));
  values_[name] = Entry{to_value(*t.get("v"), *k, where), where};
}

void Scene::fill_defaults_and_validate() {
  const auto at = [this](const std::string& key) {
    const auto it = values_.find(key);
    return it == values_.end() || it->second.where.empty() ? source_ : it->second.where;
  };
  // The kind first: it decides which keys belong to this scene.
  const KeyDecl& kind_decl = *find_key("scene");
  if (!values_.count("scene")) {
    throw InputError(fmt::format("{}: missing key 'scene' (the scene kind, one of: {})", source_,
                                 fmt::join(kind_decl.choices, ", ")));
  }
  // The kinds that became scene files of the fluid kind: a file of one says where it went.
  if (const Value& v = values_.at("scene").value; std::holds_alternative<std::string>(v)) {
    static const std::map<std::string, std::string> retired = {
        {"taylor_green", "taylor_green_2d.toml, taylor_green_2d_amr.toml or taylor_green_3d.toml"},
        {"taylor_green_dirichlet", "taylor_green_dirichlet_2d.toml"},
        {"advected_vortex", "advected_vortex_2d.toml"},
        {"lid_cavity", "lid_cavity_2d.toml or lid_cavity_3d.toml"},
        {"poiseuille_channel", "poiseuille_channel_2d.toml"},
        {"poiseuille_pipe", "poiseuille_pipe_3d.toml"},
        {"ethier_steinman", "ethier_steinman_3d.toml"}};
    if (const auto it = retired.find(std::get<std::string>(v)); it != retired.end())
      throw InputError(fmt::format(
          "{}: scene kind '{}' is now a scene file of kind \"fluid\": start from drivers/scenes/{} (its "
          "own keys became formulas and [constants]; docs/scenes.md, \"Former scene kinds\")",
          at("scene"), it->first, it->second));
  }
  if (!values_.count("dim")) values_["dim"] = Entry{*find_key("dim")->def, ""};
  // Every key by its name in this scene: a repeated table's keys once per instance.
  std::vector<std::pair<const KeyDecl*, std::string>> named;
  for (const KeyDecl& k : scene_keys()) {
    const std::string table = k.table();
    if (!is_repeated_table(table)) {
      named.emplace_back(&k, k.name);
      continue;
    }
    for (int i = 0; i < instances(table); ++i)
      named.emplace_back(&k, instance_key(table, i, k.name.substr(table.size() + 1)));
  }
  for (const auto& [kp, name] : named) {
    const KeyDecl& k = *kp;
    // Choices first, so that an unknown scene kind is reported as such.
    if (const auto it = values_.find(name); it != values_.end() && !k.choices.empty()) {
      std::string v = format_value(it->second.value);
      if (k.type == KeyType::String) v = std::get<std::string>(it->second.value);
      if (std::find(k.choices.begin(), k.choices.end(), v) == k.choices.end()) {
        throw InputError(fmt::format("{}: key '{}' must be one of {}, got {}", at(name), name,
                                     fmt::join(k.choices, ", "), format_value(it->second.value)));
      }
    }
  }
  const std::string& this_kind = get_string("scene");
  const int d = dim();
  for (const auto& [kp, name] : named) {
    const KeyDecl& k = *kp;
    auto it = values_.find(name);
    if (!k.kind.empty() && k.kind != this_kind) {
      if (it != values_.end())
        throw InputError(fmt::format("{}: key '{}' belongs to scene kind '{}', but scene = \"{}\"",
                                     it->second.where, name, k.kind, this_kind));
      continue;
    }
    if (it == values_.end()) {
      if (!k.def) throw InputError(fmt::format("{}: missing required key '{}' ({})", source_, name, k.doc));
      values_[name] = Entry{k.per_axis ? cut_to_dim(*k.def, d) : *k.def, ""};
      continue;
    }
    const Value& v = it->second.value;
    if (k.per_axis && length(v) != static_cast<std::size_t>(d))
      throw InputError(fmt::format("{}: key '{}' must have {} entries (one per axis, dim = {}), got {}",
                                   at(name), name, d, d, length(v)));
    // inf and nan pass a half-open range and fail much later ("below -nan s"): no key takes them.
    if (k.type == KeyType::Double || k.type == KeyType::DoubleArray)
      for (double x : as_doubles(v))
        if (!std::isfinite(x))
          throw InputError(
              fmt::format("{}: key '{}' must be a finite number, got {}", at(name), name, format_value(v)));
    if (k.range)
      for (double x : as_doubles(v))
        if (!k.range->contains(x))
          throw InputError(fmt::format("{}: value out of range {} for key '{}' (got {})", at(name),
                                       k.range->str(), name, format_value(v)));
  }

  // Across keys: the domain and the hierarchy parameters.
  const auto& lo = get_doubles("domain.lo");
  const auto& hi = get_doubles("domain.hi");
  for (int a = 0; a < d; ++a)
    if (!(hi[a] > lo[a]))
      throw InputError(fmt::format("{}: domain.hi[{}] = {} must exceed domain.lo[{}] = {}", at("domain.hi"),
                                   a, hi[a], a, lo[a]));
  const double n = static_cast<double>(get_int("grid.n"));
  for (int a = 1; a < d; ++a) {
    const double cells = n * (hi[a] - lo[a]) / (hi[0] - lo[0]);
    if (std::abs(cells - std::round(cells)) > 1e-9 * cells)
      throw InputError(
          fmt::format("{}: grid.n = {} gives {} cells along axis {} for this domain; cells are "
                      "cubic, so grid.n times the aspect ratio must be a whole number",
                      at("grid.n"), n, cells, a));
  }
  const std::int64_t bf = get_int("amr.blocking_factor");
  if ((bf & (bf - 1)) != 0)
    throw InputError(
        fmt::format("{}: amr.blocking_factor = {} must be a power of 2", at("amr.blocking_factor"), bf));
  if (get_int("amr.max_box_size") % bf != 0)
    throw InputError(fmt::format("{}: amr.max_box_size = {} must be a multiple of amr.blocking_factor = {}",
                                 at("amr.max_box_size"), get_int("amr.max_box_size"), bf));
  const auto& rb = get_doubles("amr.refine_boxes");
  const std::size_t per = 1 + 2 * static_cast<std::size_t>(d);
  if (rb.size() % per != 0)
    throw InputError(
        fmt::format("{}: amr.refine_boxes must hold 1 + 2*dim = {} numbers per region "
                    "(level, lower corner, upper corner), got {} numbers",
                    at("amr.refine_boxes"), per, rb.size()));
  const std::int64_t levels = get_int("amr.levels");
  for (std::size_t r = 0; r < rb.size(); r += per) {
    const double lev = rb[r];
    if (lev != std::round(lev) || lev < 1 || lev > static_cast<double>(levels - 1))
      throw InputError(
          fmt::format("{}: amr.refine_boxes region {} names level {}; it must be a whole "
                      "number in [1, amr.levels - 1 = {}]",
                      at("amr.refine_boxes"), r / per, lev, levels - 1));
    for (int a = 0; a < d; ++a) {
      const double l = rb[r + 1 + a], h = rb[r + 1 + d + a];
      if (!(h > l) || l < lo[a] || h > hi[a])
        throw InputError(
            fmt::format("{}: amr.refine_boxes region {} spans [{}, {}] along axis {}; it must be "
                        "a non-empty interval inside the domain [{}, {}]",
                        at("amr.refine_boxes"), r / per, l, h, a, lo[a], hi[a]));
    }
  }
  const RunnerInfo* runner = find_runner(this_kind);
  validate_probes(*this, runner ? runner->probe_fields : std::vector<std::string>{}, this_kind);
  validate_boundary_keys(*this, runner && runner->boundary_keys);
  if (runner && runner->validate) runner->validate(*this);
}

const Scene::Entry& Scene::entry(std::string_view key, KeyType t) const {
  const KeyDecl* k = find_key(key);
  if (!k) throw Error(fmt::format("Scene: key '{}' is not declared in drivers/SceneKeys.cpp", key));
  if (k->type != t)
    throw Error(
        fmt::format("Scene: key '{}' is declared as {}, read as {}", key, type_name(k->type), type_name(t)));
  const auto it = values_.find(key);
  if (it == values_.end())
    throw Error(fmt::format("Scene: key '{}' belongs to scene kind '{}', not to this scene", key, k->kind));
  return it->second;
}

const Value& Scene::get(std::string_view key) const {
  const auto it = values_.find(key);
  if (it == values_.end()) throw Error(fmt::format("Scene: no value for key '{}'", key));
  return it->second.value;
}

std::int64_t Scene::get_int(std::string_view key) const {
  return std::get<std::int64_t>(entry(key, KeyType::Int).value);
}
double Scene::get_double(std::string_view key) const {
  return std::get<double>(entry(key, KeyType::Double).value);
}
bool Scene::get_bool(std::string_view key) const { return std::get<bool>(entry(key, KeyType::Bool).value); }
const std::string& Scene::get_string(std::string_view key) const {
  return std::get<std::string>(entry(key, KeyType::String).value);
}
const std::vector<double>& Scene::get_doubles(std::string_view key) const {
  return std::get<std::vector<double>>(entry(key, KeyType::DoubleArray).value);
}
const std::vector<std::int64_t>& Scene::get_ints(std::string_view key) const {
  return std::get<std::vector<std::int64_t>>(entry(key, KeyType::IntArray).value);
}
std::vector<bool> Scene::get_bools(std::string_view key) const {
  const auto& v = std::get<std::vector<std::int64_t>>(entry(key, KeyType::BoolArray).value);
  return {v.begin(), v.end()};
}
const std::vector<std::string>& Scene::get_strings(std::string_view key) const {
  return std::get<std::vector<std::string>>(entry(key, KeyType::StringArray).value);
}

bool Scene::is_set(std::string_view key) const {
  const auto it = values_.find(key);
  return it != values_.end() && !it->second.where.empty();
}

bool Scene::given(std::string_view key) const {
  if (!is_set(key)) return false;
  const KeyDecl* d = find_key(key);
  if (!d || !d->def) return true;
  const Value def = d->per_axis ? cut_to_dim(*d->def, dim()) : *d->def;
  return format_value(def) != format_value(get(key));
}

std::string Scene::where(std::string_view key) const {
  const auto it = values_.find(key);
  return it == values_.end() || it->second.where.empty() ? std::string("default") : it->second.where;
}

std::vector<int> Scene::base_cells() const {
  const auto& lo = get_doubles("domain.lo");
  const auto& hi = get_doubles("domain.hi");
  const double n = static_cast<double>(get_int("grid.n"));
  std::vector<int> cells(dim());
  for (int a = 0; a < dim(); ++a)
    cells[a] = static_cast<int>(std::lround(n * (hi[a] - lo[a]) / (hi[0] - lo[0])));
  return cells;
}

std::vector<RefineRegion> Scene::refine_regions() const {
  const auto& rb = get_doubles("amr.refine_boxes");
  const std::size_t d = static_cast<std::size_t>(dim()), per = 1 + 2 * d;
  std::vector<RefineRegion> regions;
  for (std::size_t r = 0; r + per <= rb.size(); r += per)
    regions.push_back({static_cast<int>(rb[r]),
                       {rb.begin() + r + 1, rb.begin() + r + 1 + d},
                       {rb.begin() + r + 1 + d, rb.begin() + r + per}});
  return regions;
}

std::map<std::string, double> Scene::constants() const {
  std::map<std::string, double> c;
  for (const auto& [name, e] : values_)
    if (is_constant_key(name)) c[name.substr(kConstantsTable.size() + 1)] = std::get<double>(e.value);
  return c;
}

std::map<std::string, std::filesystem::path> Scene::tables() const {
  std::map<std::string, std::filesystem::path> t;
  for (const auto& [name, e] : values_)
    if (is_table_key(name)) {
      std::filesystem::path file = std::get<std::string>(e.value);
      if (file.is_relative()) file = std::filesystem::path(source_).parent_path() / file;
      t[name.substr(kTablesTable.size() + 1)] = file;
    }
  return t;
}

std::filesystem::path Scene::get_file(const std::string& key) const {
  std::filesystem::path file = get_string(key);
  if (!file.empty() && file.is_relative()) file = std::filesystem::path(source_).parent_path() / file;
  return file;
}

std::string Scene::to_toml() const {
  std::string out = fmt::format("# Resolved scene from {}: every key, defaults marked.\n", source_);
  std::vector<std::string> tables;
  for (const auto& k : scene_keys())
    if (values_.count(k.name) && std::find(tables.begin(), tables.end(), k.table()) == tables.end())
      tables.push_back(k.table());
  std::stable_partition(tables.begin(), tables.end(), [](const std::string& t) { return t.empty(); });
  for (const auto& t : tables) {
    const bool repeated = is_repeated_table(t) && instances(t) > 1;
    for (int i = 0; i < (repeated ? instances(t) : 1); ++i) {
      if (!t.empty()) out += repeated ? fmt::format("\n[[{}]]\n", t) : fmt::format("\n[{}]\n", t);
      for (const auto& k : scene_keys()) {
        if (k.table() != t) continue;
        const std::string leaf = t.empty() ? k.name : k.name.substr(t.size() + 1);
        const std::string name = is_repeated_table(t) ? instance_key(t, i, leaf) : k.name;
        const auto it = values_.find(name);
        if (it == values_.end()) continue;
        const bool rel_file =
            k.file && !get_string(name).empty() && std::filesystem::path(get_string(name)).is_relative();
        const Value v = rel_file
                            ? Value(std::filesystem::absolute(get_file(name)).lexically_normal().string())
                            : it->second.value;
        out +=
            fmt::format("{} = {}{}\n", leaf, format_value(v), it->second.where.empty() ? "  # default" : "");
      }
    }
  }
  if (const auto c = constants(); !c.empty()) {
    out += fmt::format("\n[{}]\n", kConstantsTable);
    for (const auto& [name, v] : c) out += fmt::format("{} = {}\n", name, format_value(Value(v)));
  }
  if (const auto named = this->tables(); !named.empty()) {
    out += fmt::format("\n[{}]\n", kTablesTable);
    for (const auto& [name, file] : named)
      out += fmt::format("{} = {}\n", name,
                         format_value(Value(std::filesystem::absolute(file).lexically_normal().string())));
  }
  return out;
}

}  // namespace valveflow::driver
