// Expression: muParser set up with the variables and constants of a scene, and muParser's errors turned
// into messages that a scene's author can act on. muParser only parses at the first Eval() (SetExpr
// stores the text), so the constructor evaluates once: every error surfaces there, and the bytecode
// is built before the first real evaluation.
#include "drivers/Expression.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <muParser.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "amr/Error.h"
#include "drivers/Scene.h"
#include "drivers/SceneKeys.h"
#include "models/TimeFunction.h"

namespace valveflow::driver {

namespace {

const std::vector<std::string> kAllVariables = {"x", "y", "z", "t"};
const std::vector<std::string> kBuiltinConstants = {"pi", "_pi", "_e", "mmHg"};

// 1 mmHg in dyn/cm² (cgs, the units of every key): 133.3224 Pa.
constexpr double kMmHg = 1333.224;

// The functions of the time functions of a scene (docs/scenes.md, "Formulas"), beyond muParser's own.
double f_ramp(double t, double t0, double t1) {  // 0 before t0, 1 after t1, linear between
  if (t1 <= t0) return t >= t1 ? 1.0 : 0.0;
  return std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
}
double f_smooth_ramp(double t, double t0, double t1) {  // the same with a continuous slope
  return 0.5 * (1.0 - std::cos(std::numbers::pi * f_ramp(t, t0, t1)));
}
double f_pulse(double t, double t0, double t1) {  // sin² bump: 0 outside [t0, t1], 1 at its middle
  if (!(t > t0 && t < t1)) return 0.0;
  const double s = std::sin(std::numbers::pi * (t - t0) / (t1 - t0));
  return s * s;
}
double f_mod(double a, double b) {  // a − b·floor(a/b): in [0, b) for b > 0
  if (b == 0) return std::numeric_limits<double>::quiet_NaN();
  const double r = a - b * std::floor(a / b);
  return r >= b ? 0.0 : r;
}
double f_clamp(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

double f_table(void* table, double s) {  // a [tables] function: linear in its rows, ends held
  const auto* tab = static_cast<const FormulaTable*>(table);
  if (std::isnan(s)) return s;  // a NaN argument (mod(t, 0)) stays NaN
  return models::interpolate_linear(tab->t, tab->v, s);
}

void define_scene_functions(mu::Parser& p) {
  p.DefineFun("ramp", f_ramp);
  p.DefineFun("smooth_ramp", f_smooth_ramp);
  p.DefineFun("pulse", f_pulse);
  p.DefineFun("mod", f_mod);
  p.DefineFun("clamp", f_clamp);
}

bool is_name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

bool is_identifier(std::string_view s) {
  return !s.empty() && !(s[0] >= '0' && s[0] <= '9') && std::all_of(s.begin(), s.end(), is_name_char);
}

bool contains(const std::vector<std::string>& v, std::string_view s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// The variables of a D-dimensional formula, in the order of the storage: x, y, (z), t.
template <int D>
std::vector<std::string> variables() {
  if constexpr (D == 2)
    return {"x", "y", "t"};
  else
    return {"x", "y", "z", "t"};
}

// The identifier that ends just before `pos` (spaces skipped) and where it starts; "" when none.
std::pair<std::string, std::size_t> identifier_before(const std::string& s, std::size_t pos) {
  std::size_t e = std::min(pos, s.size());
  while (e > 0 && s[e - 1] == ' ') --e;
  std::size_t b = e;
  while (b > 0 && is_name_char(s[b - 1])) --b;
  const std::string id = s.substr(b, e - b);
  return {is_identifier(id) ? id : std::string(), b};
}

bool followed_by_paren(const std::string& s, std::size_t pos) {
  while (pos < s.size() && s[pos] == ' ') ++pos;
  return pos < s.size() && s[pos] == '(';
}

}  // namespace

const std::vector<std::string>& expression_functions() {
  static const std::vector<std::string> names = [] {
    mu::Parser parser;  // named: GetFunDef() returns a reference into it
    define_scene_functions(parser);
    std::vector<std::string> n;
    for (const auto& [name, callback] : parser.GetFunDef()) n.push_back(name);
    return n;
  }();
  return names;
}

std::string constant_name_problem(std::string_view name) {
  if (!is_identifier(name))
    return fmt::format(
        "'{}' is not a valid name: a name starts with a letter or '_' and holds only letters, digits "
        "and '_'",
        name);
  if (contains(kAllVariables, name))
    return fmt::format("'{}' would shadow the variable {} of the formulas (x, y, z, t); choose another name",
                       name, name);
  if (contains(kBuiltinConstants, name))
    return fmt::format("'{}' would shadow the built-in constant {} (pi, _pi, _e, mmHg); choose another name",
                       name, name);
  if (contains(expression_functions(), name))
    return fmt::format("'{}' would shadow the function {}(); choose another name", name, name);
  return {};
}

template <int D>
struct ScalarExpression<D>::Impl {
  std::array<double, D + 1> var{};  // x, y, (z), t: the addresses muParser reads
  mu::Parser parser;
};

template <int D>
ScalarExpression<D>::ScalarExpression(std::string text, std::map<std::string, double> constants,
                                      std::string key, std::string where, FormulaTables tables)
    : text_(std::move(text)),
      key_(std::move(key)),
      where_(std::move(where)),
      constants_(std::move(constants)),
      tables_(std::move(tables)),
      impl_(std::make_unique<Impl>()) {
  const auto fail = [this](const std::string& what) {
    throw InputError(fmt::format("{}: key '{}': {}", where_, key_, what));
  };
  for (const auto& [name, value] : constants_)
    if (const std::string p = constant_name_problem(name); !p.empty()) fail("bad constant name: " + p);
  std::vector<std::string> functions = expression_functions();
  for (const auto& [name, table] : tables_) {
    if (const std::string p = constant_name_problem(name); !p.empty()) fail("bad table name: " + p);
    if (constants_.count(name)) fail(fmt::format("'{}' names both a constant and a table", name));
    if (!table || table->t.empty()) fail(fmt::format("table '{}' holds no rows", name));
    functions.push_back(name);
  }

  const std::vector<std::string> vars = variables<D>();
  std::vector<std::string> consts = kBuiltinConstants;
  for (const auto& [name, value] : constants_) consts.push_back(name);
  mu::Parser& p = impl_->parser;
  try {
    for (std::size_t i = 0; i < vars.size(); ++i) p.DefineVar(vars[i], &impl_->var[i]);
    // muParser 2.3.3 defines _pi as 3.141592653589 (12 decimals, 2.6e-13 off): both get the double nearest π.
    p.DefineConst("pi", std::numbers::pi);
    p.DefineConst("_pi", std::numbers::pi);
    p.DefineConst("mmHg", kMmHg);
    define_scene_functions(p);
    for (const auto& [name, value] : constants_) p.DefineConst(name, value);
    for (const auto& [name, table] : tables_)
      p.DefineFunUserData(name, f_table, const_cast<FormulaTable*>(table.get()));
  } catch (const mu::ParserError& e) {
    fail(fmt::format("cannot set up the formula \"{}\": {}", text_, e.GetMsg()));
  }

  // `name` at `pos` is none of the allowed names; called as a function or not.
  const auto unknown = [&](const std::string& name, std::size_t pos, bool function) {
    if (!function && name == "z" && D == 2)
      fail(
          fmt::format("'z' at position {} of \"{}\" is not a variable in a 2D scene (the variables are x, y "
                      "and t)",
                      pos, text_));
    std::vector<std::string> allowed = vars;
    allowed.insert(allowed.end(), consts.begin(), consts.end());
    allowed.insert(allowed.end(), functions.begin(), functions.end());
    // suggest() takes the first of the nearest: put the longest common prefix first, so that "sinn" is
    // sin, not sign.
    const auto prefix = [&](const std::string& c) {
      return std::mismatch(c.begin(), c.end(), name.begin(), name.end()).first - c.begin();
    };
    std::stable_sort(allowed.begin(), allowed.end(),
                     [&](const std::string& a, const std::string& b) { return prefix(a) > prefix(b); });
    const std::string s = suggest(name, allowed);
    const std::string hint = !s.empty() ? fmt::format("did you mean '{}'?", s)
                             : function ? fmt::format("the functions are {}", fmt::join(functions, ", "))
                                        : fmt::format("the variables are {} and the constants {}",
                                                      fmt::join(vars, ", "), fmt::join(consts, ", "));
    fail(fmt::format("unknown {} '{}' at position {} of \"{}\" ({})", function ? "function" : "variable",
                     name, pos, text_, hint));
  };

  try {
    p.SetExpr(text_);
    p.Eval();  // parses and builds the bytecode
  } catch (const mu::ParserError& e) {
    const std::string tok = e.GetToken();
    const int pos = e.GetPos();
    const bool at = pos >= 0 && static_cast<std::size_t>(pos) < text_.size();
    // muParser reports an unknown name as an unassignable token ("zz + 1", "sinn (x)"), or, when a
    // '(' follows it directly ("sinn(x)"), as an unexpected parenthesis.
    const auto known = [&](const std::string& n) {
      return contains(vars, n) || contains(consts, n) || contains(functions, n);
    };
    if (e.GetCode() == mu::ecUNASSIGNABLE_TOKEN && at && is_identifier(tok) && !known(tok))
      unknown(tok, static_cast<std::size_t>(pos), followed_by_paren(text_, pos + tok.size()));
    std::string hint;
    if (e.GetCode() == mu::ecUNEXPECTED_PARENS && at && text_[pos] == '(') {
      const auto [name, start] = identifier_before(text_, static_cast<std::size_t>(pos));
      if (!name.empty() && !known(name)) unknown(name, start, true);
      if (contains(vars, name) || contains(consts, name))
        hint = fmt::format(" ('{}' is a {}, not a function)", name,
                           contains(vars, name) ? "variable" : "constant");
    }
    const std::string place = at         ? fmt::format(" at position {} (counting from 0, at \"{}\")", pos,
                                                       text_.substr(static_cast<std::size_t>(pos)))
                              : pos >= 0 ? std::string(" at its end")
                                         : std::string();
    fail(fmt::format("syntax error in \"{}\"{}: {}{}", text_, place, e.GetMsg(), hint));
  }
  if (p.GetNumResults() != 1)
    fail(fmt::format("\"{}\" is a list of {} comma-separated values; give one formula", text_,
                     p.GetNumResults()));
  const auto& code = p.GetByteCode();
  for (std::size_t i = 0; i < code.GetSize(); ++i)
    if (code.GetBase()[i].Cmd == mu::cmASSIGN)
      fail(
          fmt::format("\"{}\" assigns to a variable with '='; a formula only computes a value (compare "
                      "with '==')",
                      text_));
}

template <int D>
ScalarExpression<D>::ScalarExpression(const ScalarExpression& other)
    : ScalarExpression(other.text_, other.constants_, other.key_, other.where_, other.tables_) {}
template <int D>
ScalarExpression<D>::ScalarExpression(ScalarExpression&&) noexcept = default;
template <int D>
ScalarExpression<D>& ScalarExpression<D>::operator=(const ScalarExpression& other) {
  if (this != &other) *this = ScalarExpression(other);
  return *this;
}
template <int D>
ScalarExpression<D>& ScalarExpression<D>::operator=(ScalarExpression&&) noexcept = default;
template <int D>
ScalarExpression<D>::~ScalarExpression() = default;

template <int D>
double ScalarExpression<D>::operator()(const std::array<double, D>& x, double t) const {
  Impl& m = *impl_;
  std::copy(x.begin(), x.end(), m.var.begin());
  m.var[D] = t;
  return m.parser.Eval();
}

template <int D>
VectorExpression<D>::VectorExpression(const std::vector<std::string>& texts,
                                      const std::map<std::string, double>& constants, const std::string& key,
                                      const std::string& where, const FormulaTables& tables) {
  if (texts.size() != static_cast<std::size_t>(D))
    throw InputError(fmt::format("{}: key '{}' must hold {} formulas (one per component, dim = {}), got {}",
                                 where, key, D, D, texts.size()));
  components_.reserve(texts.size());
  for (std::size_t c = 0; c < texts.size(); ++c)
    components_.emplace_back(texts[c], constants, fmt::format("{}[{}]", key, c), where, tables);
}

std::map<std::string, double> formula_constants(const Scene& scene) {
  std::map<std::string, double> c = scene.constants();
  if (scene.get_string("scene") != "fluid") return c;
  for (const std::string& name : fluid_constant_names()) {
    if (!c.count(name)) continue;
    const bool side = name[0] == 'L';
    throw InputError(fmt::format(
        "{}: constant '{}' is the scene's own in every formula of a fluid scene (rho = fluid.rho, mu = "
        "fluid.mu, nu = mu/rho, Lx, Ly, Lz the sides domain.hi − domain.lo); remove it and set {} instead",
        scene.where("constants." + name), name,
        side           ? "domain.hi"
        : name == "nu" ? "fluid.mu"
                       : "fluid." + name));
  }
  const double rho = scene.get_double("fluid.rho"), mu = scene.get_double("fluid.mu");
  c["rho"] = rho;
  c["mu"] = mu;
  c["nu"] = mu / rho;
  const std::vector<double> lo = scene.get_doubles("domain.lo"), hi = scene.get_doubles("domain.hi");
  for (int d = 0; d < scene.dim(); ++d)
    c[fluid_constant_names()[3 + static_cast<std::size_t>(d)]] =
        hi[static_cast<std::size_t>(d)] - lo[static_cast<std::size_t>(d)];
  return c;
}

const std::vector<std::string>& fluid_constant_names() {
  static const std::vector<std::string> names = {"rho", "mu", "nu", "Lx", "Ly", "Lz"};
  return names;
}

FormulaTables formula_tables(const Scene& scene) {
  FormulaTables tables;
  const auto constants = formula_constants(scene);
  for (const auto& [name, file] : scene.tables()) {
    const std::string key = fmt::format("{}.{}", kTablesTable, name);
    if (constants.count(name))
      throw InputError(fmt::format("{}: key '{}': '{}' is also a constant of the formulas; rename one",
                                   scene.where(key), key, name));
    const auto f = models::TimeFunction::table(file, fmt::format("{}: key '{}'", scene.where(key), key));
    tables[name] = std::make_shared<const FormulaTable>(FormulaTable{f.ramp_times(), f.ramp_values(), file});
  }
  return tables;
}

template <int D>
ScalarExpression<D> scalar_expression(const Scene& scene, const std::string& key) {
  return ScalarExpression<D>(scene.get_string(key), formula_constants(scene), key, scene.where(key),
                             formula_tables(scene));
}

template <int D>
VectorExpression<D> vector_expression(const Scene& scene, const std::string& key) {
  return VectorExpression<D>(scene.get_strings(key), formula_constants(scene), key, scene.where(key),
                             formula_tables(scene));
}

template class ScalarExpression<2>;
template class ScalarExpression<3>;
template class VectorExpression<2>;
template class VectorExpression<3>;
template ScalarExpression<2> scalar_expression(const Scene&, const std::string&);
template ScalarExpression<3> scalar_expression(const Scene&, const std::string&);
template VectorExpression<2> vector_expression(const Scene&, const std::string&);
template VectorExpression<3> vector_expression(const Scene&, const std::string&);

}  // namespace valveflow::driver
