// Expression: a formula from a scene file — initial data, a force, an exact solution, a wall's shape —
// in x, y, z (3D only) and t with named constants, e.g. "-cos(k*x)*sin(k*y)*exp(-2*k^2*nu*t)".
// The parsing and the bytecode are muParser's (2.3, Debian's libmuparser-dev); this file adds what a
// scene needs around it: every mistake is an InputError at construction (not at the first evaluation)
// naming the where-string, the key, the text and what is wrong, with "did you mean" for an unknown name.
// The constants come from the scene's [constants] table (Scene::constants()), plus `pi` and muParser's
// own `_pi` and `_e`, and in a fluid scene the fluid's rho, mu, nu and the box's sides Lx, Ly, Lz
// (formula_constants below).
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace valveflow::driver {

class Scene;

// A table of a scene's [tables] (Scene::tables()): the rows (t_k, v_k) of its CSV file. In a formula,
// NAME(s) is their linear interpolation at s, the end values held outside (what a TimeFunction table
// is, models/TimeFunction.h), e.g. "x + cap(mod(t, 0.75))" for a measured motion repeated every beat.
struct FormulaTable {
  std::vector<double> t, v;
  std::string file;
};
using FormulaTables = std::map<std::string, std::shared_ptr<const FormulaTable>>;

// Why `name` cannot name a constant — not an identifier (a letter or '_', then letters, digits, '_'),
// a variable (x, y, z, t: z in every dimension, so that --set dim=3 cannot change what a name means),
// a built-in constant (pi, _pi, _e) or a function — or "" when it can.
std::string constant_name_problem(std::string_view name);

// The functions a formula may call (muParser's built-in ones, alphabetical), for messages and docs.
const std::vector<std::string>& expression_functions();

// A scalar formula f(x, t). Evaluation runs muParser's bytecode on the point copied into the
// variables: no string work, about 60 ns for the Taylor–Green velocity (test_expression prints it).
// muParser binds variables by address, so the parser and its variables live together on the heap:
// a move keeps them valid; a copy recompiles the text (std::function needs copyable callables).
// A moved-from expression may only be assigned to or destroyed. Evaluation writes the shared
// variables, so one object must not be evaluated from two threads at once (copy it per thread).
template <int D>
class ScalarExpression {
 public:
  // `key` is the scene key the text came from and `where` its place ("scene.toml:12", Scene::where).
  // `tables` are the functions of the scene's [tables] (formula_tables).
  ScalarExpression(std::string text, std::map<std::string, double> constants, std::string key,
                   std::string where, FormulaTables tables = {});
  ScalarExpression(const ScalarExpression& other);
  ScalarExpression(ScalarExpression&&) noexcept;
  ScalarExpression& operator=(const ScalarExpression& other);
  ScalarExpression& operator=(ScalarExpression&&) noexcept;
  ~ScalarExpression();

  double operator()(const std::array<double, D>& x, double t) const;

  const std::string& text() const { return text_; }
  const std::string& key() const { return key_; }

 private:
  struct Impl;
  std::string text_, key_, where_;
  std::map<std::string, double> constants_;
  FormulaTables tables_;
  std::unique_ptr<Impl> impl_;
};

// A vector formula: one ScalarExpression per component, from a TOML array of D strings (component c
// is named key[c] in messages).
template <int D>
class VectorExpression {
 public:
  VectorExpression(const std::vector<std::string>& texts, const std::map<std::string, double>& constants,
                   const std::string& key, const std::string& where, const FormulaTables& tables = {});

  double operator()(const std::array<double, D>& x, int comp, double t) const {
    return components_[static_cast<std::size_t>(comp)](x, t);
  }
  const ScalarExpression<D>& component(int comp) const { return components_[static_cast<std::size_t>(comp)]; }

 private:
  std::vector<ScalarExpression<D>> components_;
};

// The constants of the formulas of `scene`: its [constants] table and, in a scene of kind `fluid`, the
// fluid's own rho = fluid.rho, mu = fluid.mu and nu = mu/rho and the box's sides Lx, Ly (and Lz in 3D)
// = domain.hi − domain.lo, so that --set fluid.mu or domain.hi changes an exact solution with the flow.
// A fluid scene whose [constants] names one of them is an InputError naming it.
std::map<std::string, double> formula_constants(const Scene& scene);
const std::vector<std::string>& fluid_constant_names();  // rho, mu, nu, Lx, Ly, Lz

// The tables of `scene` ([tables]), each file read (models::TimeFunction::table: an InputError
// naming the file, the line and the key tables.NAME for anything but increasing t,value rows). A
// table named like a constant of formula_constants(scene) is an InputError naming both.
FormulaTables formula_tables(const Scene& scene);

// The formula of a string key of `scene`, with formula_constants(scene), formula_tables(scene) and
// the key's place.
template <int D>
ScalarExpression<D> scalar_expression(const Scene& scene, const std::string& key);
// The formulas of an array-of-strings key of `scene` (D entries).
template <int D>
VectorExpression<D> vector_expression(const Scene& scene, const std::string& key);

}  // namespace valveflow::driver
