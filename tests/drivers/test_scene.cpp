// Scene files: parsing, overrides, defaults and the messages of every kind of bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "amr/Error.h"
#include "drivers/Scene.h"
#include "drivers/SceneKeys.h"
#include "tests/drivers/TempDir.h"
#include "tests/support/input_error.h"

namespace valveflow::driver {
namespace {

using valveflow::testing::input_error;

std::string parse_error(const std::string& text, const std::vector<std::string>& sets = {}) {
  return input_error([&] { Scene::parse(text, "scene.toml", sets); });
}

const char* kMinimal = "scene = \"selftest\"\n";

TEST(SceneKeys, FixedKeysOfTheDesignAreDeclaredWithTheirTypes) {
  const std::pair<const char*, KeyType> fixed[] = {{"dim", KeyType::Int},
                                                   {"grid.n", KeyType::Int},
                                                   {"time.end", KeyType::Double},
                                                   {"time.cfl", KeyType::Double},
                                                   {"time.dt", KeyType::Double},
                                                   {"time.max_steps", KeyType::Int},
                                                   {"amr.levels", KeyType::Int},
                                                   {"amr.ratio", KeyType::Int},
                                                   {"output.viz_interval", KeyType::Int},
                                                   {"output.checkpoint_interval", KeyType::Int},
                                                   {"domain.lo", KeyType::DoubleArray},
                                                   {"domain.hi", KeyType::DoubleArray},
                                                   {"domain.periodic", KeyType::BoolArray},
                                                   {"amr.blocking_factor", KeyType::Int},
                                                   {"amr.max_box_size", KeyType::Int},
                                                   {"amr.efficiency", KeyType::Double},
                                                   {"amr.nesting_buffer", KeyType::Int},
                                                   {"amr.tag_buffer", KeyType::Int},
                                                   {"amr.regrid_interval", KeyType::Int},
                                                   {"amr.refine_boxes", KeyType::DoubleArray},
                                                   {"output.dir", KeyType::String},
                                                   {"output.progress_interval", KeyType::Double}};
  for (const auto& [name, type] : fixed) {
    const KeyDecl* k = find_key(name);
    ASSERT_NE(k, nullptr) << name;
    EXPECT_EQ(k->type, type) << name;
  }
}

TEST(SceneKeys, EveryKeyIsDeclaredOnceWithDocAndADefaultItAllows) {
  const auto& keys = scene_keys();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const KeyDecl& k = keys[i];
    EXPECT_FALSE(k.doc.empty()) << k.name;
    EXPECT_FALSE(k.unit.empty()) << k.name;
    for (std::size_t j = 0; j < i; ++j) EXPECT_NE(k.name, keys[j].name);
    if (k.def && k.range) {
      const Value& v = *k.def;
      const double x = std::holds_alternative<double>(v) ? std::get<double>(v)
                                                         : static_cast<double>(std::get<std::int64_t>(v));
      EXPECT_TRUE(k.range->contains(x)) << k.name;
    }
  }
}

TEST(Scene, UnknownKeyNamesFileLineAndSuggestion) {
  EXPECT_EQ(parse_error("scene = \"selftest\"\ndim = 2\n\n[grid]\n\n\nnn = 64\n"),
            "scene.toml:7: unknown key 'grid.nn' (did you mean 'grid.n'?)");
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[gird]\nn = 3\n"),
            "scene.toml:2: unknown table [gird] (did you mean [grid]?)");
  // Far from every key: no suggestion, but a pointer to the list.
  EXPECT_NE(parse_error("scene = \"selftest\"\nviscosity_of_honey = 3\n").find("valveflow keys"),
            std::string::npos);
}

TEST(Scene, WrongTypeNamesLineKeyAndValue) {
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[time]\nend = \"abc\"\n"),
            "scene.toml:3: key 'time.end' must be a number, got string \"abc\"");
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[grid]\nn = 1.5\n"),
            "scene.toml:3: key 'grid.n' must be an integer, got number 1.5");
  EXPECT_EQ(parse_error("scene = \"selftest\"\ngrid = 3\n"),
            "scene.toml:2: 'grid' is a table of keys (grid.n), not a value");
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[domain]\nhi = [1, \"x\"]\n"),
            "scene.toml:3: key 'domain.hi' must be an array of numbers, got an array holding string \"x\"");
  EXPECT_EQ(parse_error("scene = \"selftest\"\ndomain.periodic = [1, 2]\n"),
            "scene.toml:2: key 'domain.periodic' must be an array of booleans (or 0/1), got an array holding "
            "integer 2");
}

TEST(Scene, OutOfRangeAndChoicesAreErrors) {
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[time]\ncfl = 1.5\n"),
            "scene.toml:3: value out of range (0, 1] for key 'time.cfl' (got 1.5)");
  EXPECT_EQ(parse_error(kMinimal, {"time.cfl=2"}),
            "--set time.cfl=2: value out of range (0, 1] for key 'time.cfl' (got 2.0)");
  EXPECT_EQ(parse_error("scene = \"selftest\"\ndim = 4\n"),
            "scene.toml:2: key 'dim' must be one of 2, 3, got 4");
  EXPECT_EQ(parse_error("scene = \"nosuch\"\n"),
            "scene.toml:1: key 'scene' must be one of demo_blob, fluid, selftest, got \"nosuch\"");
  // A kind that became a scene file of the fluid kind says which.
  EXPECT_EQ(parse_error("scene = \"lid_cavity\"\n"),
            "scene.toml:1: scene kind 'lid_cavity' is now a scene file of kind \"fluid\": start from "
            "drivers/scenes/lid_cavity_2d.toml or lid_cavity_3d.toml (its own keys became formulas and "
            "[constants]; docs/scenes.md, \"Former scene kinds\")");
}

TEST(Scene, InfiniteAndNanNumbersAreErrorsNamingTheKey) {
  // time.end = inf passed its range [0, inf) and failed later as "below -nan s".
  EXPECT_EQ(parse_error(kMinimal, {"time.end=inf"}),
            "--set time.end=inf: key 'time.end' must be a finite number, got inf");
  EXPECT_EQ(parse_error("scene = \"selftest\"\n[time]\ndt = nan\n"),
            "scene.toml:3: key 'time.dt' must be a finite number, got nan");
  EXPECT_NE(parse_error(kMinimal, {"domain.hi=[1.0, inf]"}).find("must be a finite number"),
            std::string::npos);
}

TEST(Scene, MissingFileAndMissingKindAreInputErrors) {
  EXPECT_EQ(input_error([] { Scene::load("/nonexistent/scene.toml"); }),
            "/nonexistent/scene.toml: cannot read the scene file (does it exist?)");
  EXPECT_NE(parse_error("dim = 2\n").find("missing key 'scene'"), std::string::npos);
  EXPECT_NE(parse_error("scene = \"selftest\"\n[grid\n").find("scene.toml:2: TOML syntax error"),
            std::string::npos);
}

TEST(Scene, LoadReadsAFile) {
  testing::TempDir tmp;
  const auto file = tmp.write("a.toml", "scene = \"selftest\"\n[grid]\nn = 48\n");
  const Scene s = Scene::load(file);
  EXPECT_EQ(s.get_int("grid.n"), 48);
  EXPECT_EQ(s.where("grid.n"), file.string() + ":3");
}

TEST(Scene, OverridesWinOverTheFileAndAreTyped) {
  const Scene s = Scene::parse("scene = \"selftest\"\n[grid]\nn = 32\n", "scene.toml",
                               {"grid.n=128", "output.dir=out/x y", "time.dt = 1e-3", "amr.levels=2"});
  EXPECT_EQ(s.get_int("grid.n"), 128);
  EXPECT_EQ(s.where("grid.n"), "--set grid.n=128");
  EXPECT_EQ(s.get_string("output.dir"), "out/x y");
  EXPECT_DOUBLE_EQ(s.get_double("time.dt"), 1e-3);
  EXPECT_EQ(s.get_int("amr.levels"), 2);
  EXPECT_EQ(Scene::parse(kMinimal, "s", {"output.dir=\"quoted\""}).get_string("output.dir"), "quoted");
  // A number given to a string key is taken as its text.
  EXPECT_EQ(Scene::parse(kMinimal, "s", {"output.dir=123"}).get_string("output.dir"), "123");
}

TEST(Scene, OverrideErrorsNameTheOverride) {
  EXPECT_EQ(parse_error(kMinimal, {"grid.n=abc"}),
            "--set grid.n=abc: key 'grid.n' must be an integer, got \"abc\"");
  EXPECT_EQ(parse_error(kMinimal, {"grid.n=2.5"}),
            "--set grid.n=2.5: key 'grid.n' must be an integer, got number 2.5");
  EXPECT_EQ(parse_error(kMinimal, {"grid.nn=3"}),
            "--set grid.nn=3: unknown key 'grid.nn' (did you mean 'grid.n'?)");
  EXPECT_EQ(parse_error(kMinimal, {"grid.n"}), "--set grid.n: expected key=value, e.g. --set grid.n=128");
  EXPECT_EQ(parse_error(kMinimal, {"domain.hi=2,1"}),
            "--set domain.hi=2,1: key 'domain.hi' must be an array of numbers, got \"2,1\"");
}

TEST(Scene, DefaultsAreFilledFromTheDeclarations) {
  const Scene s = Scene::parse(kMinimal, "scene.toml");
  EXPECT_EQ(s.dim(), 2);
  EXPECT_EQ(s.get_int("grid.n"), 64);
  EXPECT_DOUBLE_EQ(s.get_double("time.cfl"), 0.5);
  EXPECT_EQ(s.get_int("amr.ratio"), 2);
  EXPECT_EQ(s.get_string("output.dir"), "");
  EXPECT_EQ(s.get_int("selftest.steps"), 5);  // a key of the scene's kind
  EXPECT_FALSE(s.is_set("grid.n"));
  EXPECT_EQ(s.where("grid.n"), "default");
  // Per-axis defaults are cut to dim.
  EXPECT_EQ(s.get_doubles("domain.hi"), (std::vector<double>{1, 1}));
  const Scene s3 = Scene::parse("scene = \"selftest\"\ndim = 3\n", "scene.toml");
  EXPECT_EQ(s3.get_doubles("domain.lo"), (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(s3.get_bools("domain.periodic"), (std::vector<bool>{false, false, false}));
  // Reading a key with the wrong type is a program error, not an input error.
  EXPECT_THROW(s.get_double("grid.n"), Error);
  EXPECT_THROW(s.get_int("grid.nosuch"), Error);
}

TEST(Scene, ArraysFromFileAndOverride) {
  const Scene s =
      Scene::parse("scene = \"selftest\"\n[domain]\nhi = [2, 1]\nperiodic = [true, 0]\n", "scene.toml");
  EXPECT_EQ(s.get_doubles("domain.hi"), (std::vector<double>{2, 1}));
  EXPECT_EQ(s.get_bools("domain.periodic"), (std::vector<bool>{true, false}));
  EXPECT_EQ(s.base_cells(), (std::vector<int>{64, 32}));
  const Scene o =
      Scene::parse(kMinimal, "scene.toml", {"domain.hi=[4,1]", "domain.periodic=[1, 1]", "grid.n=16"});
  EXPECT_EQ(o.base_cells(), (std::vector<int>{16, 4}));
  EXPECT_EQ(o.get_bools("domain.periodic"), (std::vector<bool>{true, true}));
  EXPECT_EQ(parse_error(kMinimal, {"domain.hi=[1,1,1]"}),
            "--set domain.hi=[1,1,1]: key 'domain.hi' must have 2 entries (one per axis, dim = 2), got 3");
}

TEST(Scene, CrossKeyChecksOfTheHierarchy) {
  EXPECT_NE(parse_error(kMinimal, {"domain.hi=[1,0.3]", "grid.n=64"}).find("cells are cubic"),
            std::string::npos);
  EXPECT_NE(parse_error(kMinimal, {"domain.hi=[0,1]"}).find("domain.hi[0] = 0 must exceed domain.lo[0] = 0"),
            std::string::npos);
  EXPECT_NE(parse_error(kMinimal, {"amr.blocking_factor=6"}).find("power of 2"), std::string::npos);
  EXPECT_NE(parse_error(kMinimal, {"amr.max_box_size=20"}).find("multiple of amr.blocking_factor"),
            std::string::npos);
}

TEST(Scene, RefineBoxesAreRegionsOfLevelAndCorners) {
  const Scene s =
      Scene::parse(kMinimal, "scene.toml",
                   {"amr.levels=3", "amr.refine_boxes=[1, 0.1, 0.2, 0.9, 0.8, 2, 0.4, 0.4, 0.6, 0.6]"});
  const auto r = s.refine_regions();
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].level, 1);
  EXPECT_EQ(r[0].lo, (std::vector<double>{0.1, 0.2}));
  EXPECT_EQ(r[0].hi, (std::vector<double>{0.9, 0.8}));
  EXPECT_EQ(r[1].level, 2);
  EXPECT_NE(parse_error(kMinimal, {"amr.refine_boxes=[1, 0, 0, 1]"}).find("1 + 2*dim = 5 numbers"),
            std::string::npos);
  EXPECT_NE(parse_error(kMinimal, {"amr.refine_boxes=[1, 0, 0, 1, 1]"}).find("names level 1"),
            std::string::npos);
  EXPECT_NE(
      parse_error(kMinimal, {"amr.levels=2", "amr.refine_boxes=[1, 0, 0, 2, 1]"}).find("inside the domain"),
      std::string::npos);
}

TEST(Scene, KeysOfAnotherSceneKindAreErrors) {
  EXPECT_EQ(parse_error("scene = \"demo_blob\"\n[selftest]\nsteps = 3\n"),
            "scene.toml:3: key 'selftest.steps' belongs to scene kind 'selftest', but scene = \"demo_blob\"");
  EXPECT_THROW(Scene::parse("scene = \"demo_blob\"\n", "s").get_int("selftest.steps"), Error);
}

TEST(Scene, ResolvedTomlReadsBackToTheSameValues) {
  const Scene s =
      Scene::parse("scene = \"selftest\"\ndim = 3\n[time]\nend = 0.1\n", "scene.toml",
                   {"output.dir=a \"b\"\\c", "amr.levels=2", "amr.refine_boxes=[1,0,0,0,0.5,0.5,0.5]"});
  const Scene r = Scene::parse(s.to_toml(), "resolved.toml");
  for (const KeyDecl& k : scene_keys()) {
    if (!k.kind.empty() && k.kind != "selftest") continue;  // other kinds' keys do not apply
    EXPECT_EQ(format_value(r.get(k.name)), format_value(s.get(k.name))) << k.name;
    EXPECT_TRUE(r.is_set(k.name)) << k.name;  // every key is written, defaults included
  }
  EXPECT_EQ(r.get_string("output.dir"), "a \"b\"\\c");
  EXPECT_NE(s.to_toml().find("cfl = 0.5  # default"), std::string::npos);
}

TEST(Docs, ScenesMdIsUpToDate) {
  const std::string file = VALVEFLOW_SOURCE_DIR "/docs/scenes.md";
  EXPECT_TRUE(testing::read_file(file) == keys_markdown())
      << file << " is out of date with the key declarations; regenerate it from the top of the source tree "
      << "with:  ./build/valveflow keys > docs/scenes.md";
}

}  // namespace
}  // namespace valveflow::driver
