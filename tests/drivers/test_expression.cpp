// Formulas of scene files (drivers/Expression.h) and the [constants] table they read: values against
// the same formula in C++, every kind of bad formula or constant named by where, key and reason, and the
// constants through a scene's overrides and its resolved TOML.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "amr/Error.h"
#include "drivers/Expression.h"
#include "drivers/Scene.h"
#include "drivers/Study.h"
#include "tests/drivers/TempDir.h"
#include "tests/support/input_error.h"

namespace valveflow::driver {
namespace {

using std::numbers::pi;
using valveflow::driver::testing::TempDir;
using valveflow::testing::input_error;

const std::map<std::string, double> kTG = {{"k", 2 * pi}, {"nu", 0.01}};

// |a - b| <= 1e-14 |b| (absolute near zero).
void expect_close(double a, double b) { EXPECT_LE(std::abs(a - b), 1e-14 * std::max(1.0, std::abs(b))) << a; }

template <int D>
std::string error_of(const std::string& text, const std::map<std::string, double>& constants = {}) {
  return input_error([&] { ScalarExpression<D>(text, constants, "initial.u", "scene.toml:12"); });
}

// The substrings every message must hold, and the specific reason.
void expect_names(const std::string& message, const std::vector<std::string>& parts) {
  EXPECT_NE(message.find("scene.toml:12"), std::string::npos) << message;
  EXPECT_NE(message.find("key 'initial.u'"), std::string::npos) << message;
  for (const auto& p : parts)
    EXPECT_NE(message.find(p), std::string::npos) << "'" << p << "' not in: " << message;
}

TEST(Expression, TaylorGreenVelocityAgreesWithCxxIn2D) {
  const ScalarExpression<2> u("-cos(k*x)*sin(k*y)*exp(-2*k^2*nu*t)", kTG, "initial.u", "scene.toml:12");
  // _pi: muParser's own is 3.141592653589; the expression's is the double nearest pi.
  const ScalarExpression<2> w("sin(pi*x)*cos(2*pi*y) + _pi*t - _e", {}, "w", "here");
  const double k = 2 * pi, nu = 0.01;
  for (const auto& [x, y, t] : {std::array{0.1, 0.2, 0.0}, std::array{0.37, 0.81, 0.5},
                                std::array{-1.3, 2.25, 3.0}, std::array{0.0, 0.125, 1e-3}}) {
    expect_close(u({x, y}, t), -std::cos(k * x) * std::sin(k * y) * std::exp(-2 * k * k * nu * t));
    expect_close(w({x, y}, t), std::sin(pi * x) * std::cos(2 * pi * y) + pi * t - std::numbers::e);
  }
}

TEST(Expression, ThreeDimensionalFormulaUsesZ) {
  const ScalarExpression<3> f("sin(pi*x)*cos(k*y)*exp(-z)*(1 + t^2) + atan2(z, x) + min(x, y, z)", kTG, "f",
                              "scene.toml:3");
  const double k = 2 * pi;
  for (const auto& [x, y, z, t] : {std::array{0.1, 0.2, 0.3, 0.0}, std::array{0.9, -0.4, 0.55, 2.0},
                                   std::array{1.5, 0.75, -0.25, 0.125}}) {
    expect_close(f({x, y, z}, t), std::sin(pi * x) * std::cos(k * y) * std::exp(-z) * (1 + t * t) +
                                      std::atan2(z, x) + std::min({x, y, z}));
  }
}

TEST(Expression, VectorExpressionEvaluatesEachComponent) {
  const VectorExpression<2> u({"-cos(k*x)*sin(k*y)*exp(-2*k^2*nu*t)", "sin(k*x)*cos(k*y)*exp(-2*k^2*nu*t)"},
                              kTG, "initial.velocity", "scene.toml:7");
  const double k = 2 * pi, x = 0.3, y = 0.7, t = 0.25, decay = std::exp(-2 * k * k * 0.01 * t);
  expect_close(u({x, y}, 0, t), -std::cos(k * x) * std::sin(k * y) * decay);
  expect_close(u({x, y}, 1, t), std::sin(k * x) * std::cos(k * y) * decay);
  EXPECT_EQ(u.component(1).key(), "initial.velocity[1]");
  const VectorExpression<3> v({"x", "2*y", "3*z + t"}, {}, "v", "here");
  expect_close(v({1, 2, 3}, 2, 0.5), 9.5);
}

TEST(Expression, VectorExpressionNeedsOneFormulaPerAxis) {
  const std::string m2 = input_error([] {
    VectorExpression<2>({"x", "y", "t"}, {}, "initial.u", "scene.toml:12");
  });
  expect_names(m2, {"must hold 2 formulas", "got 3"});
  const std::string m3 = input_error([] {
    VectorExpression<3>({"x", "y"}, {}, "initial.u", "scene.toml:12");
  });
  expect_names(m3, {"must hold 3 formulas", "got 2"});
  // A component's own error names its component.
  EXPECT_EQ(
      input_error([] {
        VectorExpression<2>({"x", "y+"}, {}, "initial.u", "scene.toml:12");
      }),
      "scene.toml:12: key 'initial.u[1]': syntax error in \"y+\" at its end: Unexpected end of expression at "
      "position 3");
}

TEST(Expression, CopiesRecompileAndMovesKeepTheVariablesBound) {
  ScalarExpression<2> a("k*x + y - t", kTG, "a", "here");
  const ScalarExpression<2> copy = a;  // its own parser and variables
  ScalarExpression<2> moved = std::move(a);
  std::vector<ScalarExpression<2>> many;
  for (int i = 0; i < 20; ++i) many.push_back(moved);  // reallocations move them again
  const std::function<double(const std::array<double, 2>&, double)> f = many.back();
  const double expected = 2 * pi * 0.5 + 0.25 - 1.0;
  expect_close(copy({0.5, 0.25}, 1.0), expected);
  expect_close(moved({0.5, 0.25}, 1.0), expected);
  expect_close(many.front()({0.5, 0.25}, 1.0), expected);
  expect_close(f({0.5, 0.25}, 1.0), expected);
  ScalarExpression<2> assigned("0", {}, "b", "here");
  assigned = copy;
  expect_close(assigned({0.5, 0.25}, 1.0), expected);
  // Evaluating one does not change another's variables.
  EXPECT_EQ(copy({0, 0}, 0.0), 0.0);
  expect_close(moved({0.5, 0.25}, 1.0), expected);
  expect_close(assigned({0.5, 0.25}, 1.0), expected);
}

TEST(Expression, AMillionEvaluationsAreTimedAndSumAsInCxx) {
  const ScalarExpression<2> u("-cos(k*x)*sin(k*y)*exp(-2*k^2*nu*t)", kTG, "initial.u", "here");
  const double k = 2 * pi, nu = 0.01;
  constexpr int n = 1000000;
  double sum = 0, sum_cxx = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) sum += u({i * 1e-6, 0.3}, 0.1);
  const auto t1 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i)
    sum_cxx += -std::cos(k * (i * 1e-6)) * std::sin(k * 0.3) * std::exp(-2 * k * k * nu * 0.1);
  const auto t2 = std::chrono::steady_clock::now();
  const auto ns = [](auto d) { return std::chrono::duration<double, std::nano>(d).count() / n; };
  std::printf("one evaluation of the Taylor-Green velocity: muParser %.1f ns, the same in C++ %.1f ns\n",
              ns(t1 - t0), ns(t2 - t1));
  EXPECT_LE(std::abs(sum - sum_cxx), 1e-12 * std::abs(sum_cxx));
}

TEST(Expression, SyntaxErrorNamesWhereKeyTextPositionAndMuParsersMessage) {
  EXPECT_EQ(error_of<2>("x+*y"),
            "scene.toml:12: key 'initial.u': syntax error in \"x+*y\" at position 2 (counting from 0, at "
            "\"*y\"): Unexpected operator \"*\" found at position 2");
  expect_names(error_of<2>("sin(x"), {"syntax error in \"sin(x\" at its end", "Missing parenthesis"});
  expect_names(error_of<2>("x + 1)"), {"\"x + 1)\"", "at position 5", "Unexpected parenthesis"});
  expect_names(error_of<2>(""), {"syntax error in \"\"", "Expression is empty"});
  expect_names(error_of<2>("k(2)", kTG), {"syntax error", "'k' is a constant, not a function"});
  expect_names(error_of<2>("3*x (y)"), {"syntax error", "'x' is a variable, not a function"});
  expect_names(error_of<2>("x, y"), {"\"x, y\" is a list of 2 comma-separated values"});
  expect_names(error_of<2>("x = 3"), {"\"x = 3\" assigns to a variable"});
}

TEST(Expression, UnknownVariableIsFoundAtConstructionWithASuggestion) {
  EXPECT_EQ(
      error_of<2>("sin(xx)"),
      "scene.toml:12: key 'initial.u': unknown variable 'xx' at position 4 of \"sin(xx)\" (did you mean "
      "'x'?)");
  expect_names(error_of<2>("exp(-nuu*t)", kTG), {"unknown variable 'nuu'", "did you mean 'nu'?"});
  // Nothing close: the list of what there is.
  expect_names(error_of<2>("viscosity*x", kTG),
               {"unknown variable 'viscosity'",
                "the variables are x, y, t and the constants pi, _pi, _e, mmHg, k, nu"});
}

TEST(Expression, UnknownFunctionIsNamedWithASuggestion) {
  expect_names(error_of<2>("sinn(x)"),
               {"unknown function 'sinn' at position 0 of \"sinn(x)\"", "did you mean 'sin'?"});
  expect_names(error_of<3>("1 + expp (z)"), {"unknown function 'expp' at position 4", "did you mean 'exp'?"});
  expect_names(error_of<2>("besselj(0, x)"), {"unknown function 'besselj'", "the functions are abs, acos"});
}

TEST(Expression, ZInATwoDimensionalSceneIsAnError) {
  expect_names(error_of<2>("x + z"), {"'z' at position 4 of \"x + z\" is not a variable in a 2D scene"});
  EXPECT_EQ(ScalarExpression<3>("x + z", {}, "k", "w")({1, 2, 3}, 0), 4.0);
}

TEST(Expression, ConstantsMayNotShadowVariablesOrPiAndMustBeNames) {
  expect_names(error_of<2>("x", {{"x", 1}}), {"bad constant name", "'x' would shadow the variable x"});
  expect_names(error_of<2>("x", {{"t", 1}}), {"bad constant name", "'t' would shadow the variable t"});
  expect_names(error_of<2>("x", {{"z", 1}}), {"'z' would shadow the variable z"});  // in 2D too
  expect_names(error_of<3>("x", {{"pi", 3}}), {"'pi' would shadow the built-in constant pi"});
  expect_names(error_of<2>("x", {{"sin", 3}}), {"'sin' would shadow the function sin()"});
  expect_names(error_of<2>("x", {{"1k", 3}}), {"bad constant name", "'1k' is not a valid name"});
  expect_names(error_of<2>("x", {{"a-b", 3}}), {"'a-b' is not a valid name"});
  EXPECT_EQ(constant_name_problem("k_2"), "");
  EXPECT_EQ(constant_name_problem("_nu"), "");
}

// --- [constants] in scene files ---

const char* kConstantsScene =
    "scene = \"selftest\"\n"
    "[constants]\n"
    "nu = 0.01\n"
    "k = 6\n";

std::string parse_error(const std::string& text, const std::vector<std::string>& sets = {}) {
  return input_error([&] { Scene::parse(text, "scene.toml", sets); });
}

TEST(SceneConstants, TableAndOverridesGiveTheMapWithItsPlaces) {
  const Scene s =
      Scene::parse(kConstantsScene, "scene.toml", {"constants.k=6.283185307179586", "constants.a=2"});
  EXPECT_EQ(s.constants(), (std::map<std::string, double>{{"a", 2.0}, {"k", 2 * pi}, {"nu", 0.01}}));
  EXPECT_EQ(s.where("constants.nu"), "scene.toml:3");
  EXPECT_EQ(s.where("constants.k"), "--set constants.k=6.283185307179586");
  EXPECT_EQ(Scene::parse(kConstantsScene, "scene.toml").constants().at("k"), 6.0);  // an integer is a number
  // Dotted keys and an inline table mean the same; no table, no constants.
  EXPECT_EQ(Scene::parse("scene = \"selftest\"\nconstants.c = 3.5\n", "s").constants().at("c"), 3.5);
  EXPECT_EQ(Scene::parse("scene = \"selftest\"\nconstants = {c = -1}\n", "s").constants().at("c"), -1.0);
  EXPECT_TRUE(Scene::parse("scene = \"selftest\"\n", "s").constants().empty());
}

TEST(SceneConstants, EveryShippedSceneTakesThem) {
  for (const auto& f : std::filesystem::directory_iterator(VALVEFLOW_SOURCE_DIR "/drivers/scenes")) {
    if (f.path().extension() != ".toml") continue;
    const Scene s = Scene::load(f.path(), {"constants.amp=0.5"});
    const Scene plain = Scene::load(f.path());
    auto expected = plain.constants();  // the file's own (the fluid scenes have some), plus amp
    expected["amp"] = 0.5;
    EXPECT_EQ(s.constants(), expected) << f.path();
  }
}

TEST(SceneConstants, ANonNumberValueNamesFileLineAndKey) {
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[constants]\nnu = \"abc\"\n"),
            "scene.toml:3: key 'constants.nu' must be a number, got string \"abc\"");
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[constants]\n\nnu = true\n"),
            "scene.toml:4: key 'constants.nu' must be a number, got boolean true");
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[constants]\nnu = [1, 2]\n"),
            "scene.toml:3: key 'constants.nu' must be a number, got an array");
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[constants]\nnu = nan\n"),
            "scene.toml:3: key 'constants.nu' must be a finite number, got nan");
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[constants.nu]\nvalue = 1\n"),
            "scene.toml:2: key 'constants.nu' must be a number, got a table");
  EXPECT_EQ(
      parse_error("scene = \"selftest\"\nconstants = 3\n"),
      "scene.toml:2: 'constants' is a table of named constants ([constants], then `name = number` lines), "
      "not a value");
  EXPECT_EQ(parse_error(kConstantsScene, {"constants.nu=abc"}),
            "--set constants.nu=abc: key 'constants.nu' must be a number, got \"abc\"");
  EXPECT_EQ(parse_error(kConstantsScene, {"constants=3"}),
            "--set constants=3: set one constant at a time, e.g. --set constants.k=6.28");
}

TEST(SceneConstants, ABadNameNamesFileLineKeyAndReason) {
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[constants]\nx = 1\n"),
            "scene.toml:3: key 'constants.x': bad constant name: 'x' would shadow the variable x of the "
            "formulas (x, y, z, t); choose another name");
  EXPECT_NE(parse_error("scene = \"selftest\"\n[constants]\nnu = 1\n1k = 2\n")
                .find("scene.toml:4: key 'constants.1k': bad constant name: '1k' is not a valid name"),
            std::string::npos);
  EXPECT_NE(parse_error("scene = \"selftest\"\n[constants]\n\"a b\" = 2\n")
                .find("scene.toml:3: key 'constants.a b': bad constant name: 'a b' is not a valid name"),
            std::string::npos);
  EXPECT_NE(parse_error(kConstantsScene, {"constants.pi=3"})
                .find("--set constants.pi=3: key 'constants.pi': bad constant name: 'pi' would shadow"),
            std::string::npos);
  // A misspelt table is an unknown one, with the right name suggested.
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[constant]\nnu = 1\n"),
            "scene.toml:2: unknown table [constant] (did you mean [constants]?)");
  EXPECT_EQ(parse_error(kConstantsScene, {"constant.nu=1"}),
            "--set constant.nu=1: unknown key 'constant.nu' (did you mean 'constants.nu'?)");
}

TEST(SceneConstants, ResolvedTomlHoldsTheTableAndReadsBackTheSame) {
  const Scene s =
      Scene::parse(kConstantsScene, "scene.toml", {"constants.k=6.283185307179586", "constants.a=-2e-7"});
  const std::string toml = s.to_toml();
  EXPECT_NE(toml.find("\n[constants]\na = -2e-07\nk = 6.283185307179586\nnu = 0.01\n"), std::string::npos)
      << toml;
  const Scene r = Scene::parse(toml, "resolved.toml");
  EXPECT_EQ(r.constants(), s.constants());  // bit for bit: the shortest round-trip decimal
  // The same text, but for the first line (the source) and the default markers (every key is set now).
  const auto body = [](std::string t) {
    for (auto p = t.find("  # default"); p != std::string::npos; p = t.find("  # default")) t.erase(p, 11);
    return t.substr(t.find('\n'));
  };
  EXPECT_EQ(body(r.to_toml()), body(toml));
}

TEST(SceneConstants, FormulasOfASceneUseItsConstantsAndPlaces) {
  // No scene key takes a formula yet: output.dir, a free string key, stands in for one.
  const Scene s = Scene::parse(kConstantsScene, "scene.toml", {"output.dir=k*x + nu*t"});
  expect_close(scalar_expression<2>(s, "output.dir")({0.5, 0}, 2.0), 6 * 0.5 + 0.01 * 2.0);
  const Scene bad = Scene::parse(kConstantsScene, "scene.toml", {"output.dir=kk*x"});
  EXPECT_EQ(
      input_error([&] { scalar_expression<2>(bad, "output.dir"); }),
      "--set output.dir=kk*x: key 'output.dir': unknown variable 'kk' at position 0 of \"kk*x\" (did you "
      "mean 'k'?)");
}

TEST(SceneConstants, AStudyMayVaryAConstant) {
  EXPECT_EQ(parse_vary("constants.nu=0.01,0.02").values, (std::vector<std::string>{"0.01", "0.02"}));
  EXPECT_THROW(parse_vary("constant.nu=0.01,0.02"), InputError);
}

// ---- [tables]: a CSV file of t,value rows as a function of every formula

TEST(Expression, ATableIsLinearBetweenItsRowsAndHeldBeyondThem) {
  const auto cap =
      std::make_shared<const FormulaTable>(FormulaTable{{0.0, 0.25, 0.75}, {0.0, 0.4, 0.1}, "cap.csv"});
  const ScalarExpression<3> e("x + cap(t)", {}, "structure.target_motion[0]", "here", {{"cap", cap}});
  expect_close(e({1, 0, 0}, 0.0), 1.0);
  expect_close(e({1, 0, 0}, 0.125), 1.2);
  expect_close(e({1, 0, 0}, 0.25), 1.4);
  expect_close(e({1, 0, 0}, 0.5), 1.25);
  expect_close(e({1, 0, 0}, 2.0), 1.1);   // the last value held
  expect_close(e({1, 0, 0}, -1.0), 1.0);  // the first value held
  // Repeated every beat with mod, and a copy (recompiled) reads the same table.
  const ScalarExpression<3> every("cap(mod(t, 0.75))", {}, "k", "here", {{"cap", cap}});
  const ScalarExpression<3> copy = every;
  expect_close(copy({0, 0, 0}, 0.75 + 0.125), 0.2);
  expect_close(every({0, 0, 0}, 7.5 + 0.5), 0.25);
  // A NaN argument is NaN (mod(t, 0)), not a read past the rows.
  EXPECT_TRUE(
      std::isnan(ScalarExpression<3>("cap(mod(t, 0))", {}, "k", "here", {{"cap", cap}})({0, 0, 0}, 1.0)));
  // A misspelt table is an unknown function with the table suggested; a table may not be a constant.
  const std::string m = input_error([&] {
    ScalarExpression<2>("x + capp(t)", {}, "initial.u", "scene.toml:12", {{"cap", cap}});
  });
  expect_names(m, {"unknown function 'capp'", "did you mean 'cap'?"});
  expect_names(input_error([&] {
                 ScalarExpression<2>("cap(t)", {{"cap", 1.0}}, "initial.u", "scene.toml:12", {{"cap", cap}});
               }),
               {"'cap' names both a constant and a table"});
  expect_names(input_error([&] {
                 ScalarExpression<2>("t", {}, "initial.u", "scene.toml:12", {{"sin", cap}});
               }),
               {"bad table name", "would shadow the function sin()"});
}

TEST(SceneTables, AFileRelativeToTheSceneIsReadAndGoesIntoEveryFormula) {
  TempDir dir;
  dir.write("cap.csv", "t,dx\n# the papillary points' excursion\n0, 0\n0.375, 0.4\n0.75, 0\n");
  const auto file = dir.write("scene.toml", "scene = \"selftest\"\n[tables]\ncap = \"cap.csv\"\n");
  const Scene s = Scene::load(file, {"output.dir=x + cap(mod(t, 0.75))"});
  ASSERT_EQ(s.tables().size(), 1u);
  EXPECT_EQ(s.tables().at("cap"), dir / "cap.csv");
  EXPECT_EQ(s.where("tables.cap"), file.string() + ":3");
  const auto e = scalar_expression<2>(s, "output.dir");
  expect_close(e({1, 0}, 0.1875), 1.2);
  expect_close(e({1, 0}, 0.75 + 0.375), 1.4);
  // --set adds or replaces one, bare or quoted; the resolved TOML names the file absolutely and reads
  // back the same tables.
  dir.write("other.csv", "0 1\n1 3\n");
  const Scene o =
      Scene::load(file, {"tables.cap=other.csv", "tables.b=\"other.csv\"", "output.dir=cap(0.5) + b(2)"});
  expect_close(scalar_expression<2>(o, "output.dir")({0, 0}, 0), 2.0 + 3.0);
  EXPECT_EQ(o.where("tables.b"), "--set tables.b=\"other.csv\"");
  const std::string toml = o.to_toml();
  EXPECT_NE(toml.find("\n[tables]\nb = \"" + (dir / "other.csv").string() + "\"\ncap = \""),
            std::string::npos)
      << toml;
  const auto back = dir.write("resolved.toml", toml);
  EXPECT_EQ(Scene::load(back).tables(), o.tables());
}

TEST(SceneTables, EveryMistakeNamesTheKeyAndWhereItIs) {
  TempDir dir;
  dir.write("down.csv", "0, 0\n0.5, 1\n0.5, 2\n");
  dir.write("text.csv", "t,v\n0, 0\n1, one\n");
  const auto scene = [&](const std::string& table) {
    return dir.write("scene.toml", "scene = \"fluid\"\ndim = 2\n[tables]\n" + table + "\n");
  };
  const auto tables_error = [&](const std::string& table) {
    return input_error([&] { formula_tables(Scene::load(scene(table))); });
  };
  const std::string where = (dir / "scene.toml").string() + ":4";
  EXPECT_EQ(tables_error("cap = \"down.csv\""), where + ": key 'tables.cap': line 3 of '" +
                                                    (dir / "down.csv").string() +
                                                    "': t = 0.5 must exceed the previous t = 0.5");
  EXPECT_EQ(tables_error("cap = \"text.csv\""), where + ": key 'tables.cap': line 3 of '" +
                                                    (dir / "text.csv").string() +
                                                    "' must be two numbers t,value, got '1  one'");
  EXPECT_NE(tables_error("cap = \"none.csv\"").find(where + ": key 'tables.cap': cannot read the table"),
            std::string::npos);
  // A fluid scene's own constants (rho, mu, nu, Lx, …) are not table names.
  dir.write("ok.csv", "0 1\n");
  EXPECT_EQ(tables_error("mu = \"ok.csv\""),
            where + ": key 'tables.mu': 'mu' is also a constant of the formulas; rename one");
  EXPECT_EQ(input_error([&] { Scene::load(scene("x = \"ok.csv\"")); }),
            where +
                ": key 'tables.x': bad table name: 'x' would shadow the variable x of the formulas (x, y, "
                "z, t); choose another name");
  EXPECT_EQ(
      input_error([&] { Scene::load(scene("cap = 3")); }),
      where + ": key 'tables.cap' must be the name of a CSV file of t,value rows, e.g. \"papillary.csv\"");
  EXPECT_EQ(input_error([&] { Scene::load(dir.write("s2.toml", "scene = \"selftest\"\ntables = 3\n")); }),
            (dir / "s2.toml").string() +
                ":2: 'tables' is a table of named tables ([tables], then `name = \"file.csv\"` lines), not a "
                "value");
  EXPECT_EQ(parse_error("scene = \"selftest\"\n", {"tables=a.csv"}),
            "--set tables=a.csv: set one table at a time, e.g. --set tables.cap=cap.csv");
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[table]\ncap = \"a.csv\"\n"),
            "scene.toml:2: unknown table [table] (did you mean [tables]?)");
}

}  // namespace
}  // namespace valveflow::driver
