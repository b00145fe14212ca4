// Scene YAML schema: errors name file, line and key; ranges; presets and overrides; round trips.
#include "solver/scene/scene_config.hpp"
#include "solver/scene/scene_physics.hpp"
#include "tests/expect_contains.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;
using namespace rubble;

namespace {

class SceneConfigTest : public ::testing::Test {
protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rubble_scene_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string write(const std::string& text, const std::string& name = "scene.yaml") {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

  // The ConfigError message of loading text, or "" if it loads.
  std::string load_error(const std::string& text, const std::vector<std::string>& overrides = {}) {
    const std::string path = write(text);
    try {
      scene_load(path, overrides);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

} // namespace

TEST_F(SceneConfigTest, DefaultsMatchSceneParams) {
  const SceneParams p = scene_load(write(""));
  EXPECT_EQ(scene_to_json(p), scene_to_json(SceneParams{}));
  EXPECT_EQ(p.N_t, 1000);
  EXPECT_TRUE(std::isinf(p.P_spin_h));
}

TEST_F(SceneConfigTest, ReadsEveryKind) {
  const SceneParams p = scene_load(write("b: -0.5\n"
                                         "delta_deg: 45\n" // an int where a double is expected
                                         "P_spin_h: 6\n"
                                         "N_t: 2000\n"
                                         "N_p: 150\n"
                                         "seed: 18446744073709551615\n"
                                         "k_n: 4.0e11\n"
                                         "dt_s: auto\n"
                                         "gravity: tree\n"
                                         "early_stop: true\n"
                                         "pile_cache: /tmp/piles\n"));
  EXPECT_EQ(p.b, -0.5);
  EXPECT_EQ(p.delta_deg, 45.0);
  EXPECT_EQ(p.P_spin_h, 6.0);
  EXPECT_EQ(p.N_t, 2000);
  EXPECT_EQ(p.N_p, 150);
  EXPECT_EQ(p.seed, 18446744073709551615ull);
  ASSERT_TRUE(p.k_n.has_value());
  EXPECT_EQ(*p.k_n, 4.0e11);
  EXPECT_FALSE(p.dt_s.has_value());
  EXPECT_EQ(p.gravity, GravityMethod::Tree);
  EXPECT_TRUE(p.early_stop);
  EXPECT_EQ(p.pile_cache, "/tmp/piles");
}

TEST_F(SceneConfigTest, InfinitySpellings) {
  for (const char* s : {"inf", ".inf", "infinity", "Inf", ".INF", "+inf"}) {
    const SceneParams p =
        scene_load(write(std::string("P_spin_h: 3\n"), "a.yaml"), {std::string("P_spin_h=") + s});
    EXPECT_TRUE(std::isinf(p.P_spin_h) && p.P_spin_h > 0) << s;
  }
}

TEST_F(SceneConfigTest, OptionalsResetByAutoOrNull) {
  for (const char* v : {"auto", "null", "~", ""}) {
    const SceneParams p = scene_load(write("k_n: 1e11\n"), {std::string("k_n=") + v});
    EXPECT_FALSE(p.k_n.has_value()) << v;
  }
}

TEST_F(SceneConfigTest, VmaxAutoIsTheImpactSpeedAboveTheStudysTenMetresPerSecond) {
  // The study's rule (method.md section 2): one k_n for every impact up to 10 m/s, a faster one's own speed
  // above. k_n = m (v_max / x_max)^2, so 30 m/s is 9x the stiffness and tau / 3.
  const auto k_n_at = [&](const char* v_imp, const char* v_max) {
    const SceneParams p =
        scene_load(write(""), {std::string("v_imp_mps=") + v_imp, std::string("v_max_mps=") + v_max});
    return step_choose(p, 1e9, 50.0).k_n;
  };
  EXPECT_EQ(k_n_at("5", "auto"), k_n_at("5", "10"));
  EXPECT_EQ(k_n_at("10", "auto"), k_n_at("5", "10"));
  EXPECT_DOUBLE_EQ(k_n_at("30", "auto"), k_n_at("30", "30"));
  EXPECT_NEAR(k_n_at("30", "auto") / k_n_at("30", "10"), 9.0, 1e-12);
  // auto round-trips through JSON and YAML (null / auto), and the default stays the fixed 10 m/s.
  const SceneParams a = scene_load(write("v_max_mps: auto\n"));
  EXPECT_FALSE(a.v_max_mps.has_value());
  EXPECT_TRUE(scene_to_json(a)["v_max_mps"].is_null());
  EXPECT_FALSE(scene_from_json(scene_to_json(a)).v_max_mps.has_value());
  EXPECT_EQ(*SceneParams{}.v_max_mps, 10.0);
}

TEST_F(SceneConfigTest, UnknownKeyNamesFileLineKeyAndSuggestion) {
  const std::string path = write("b: 0\n\n# the speed\nv_imp: 9\n");
  try {
    scene_load(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":4: unknown key 'v_imp' (did you mean 'v_imp_mps'?)");
  }
  EXPECT_CONTAINS(load_error("delta_dge: 90\n"), "did you mean 'delta_deg'?");
  EXPECT_CONTAINS(load_error("n_t: 90\n"), "did you mean 'N_t'?");
  EXPECT_CONTAINS(load_error("gravity_evry: 2\n"), "did you mean 'gravity_every'?");
  EXPECT_CONTAINS(load_error("thetta: 0.5\n"), "did you mean 'theta'?");
  EXPECT_NOT_CONTAINS(load_error("x: 1\n"), "did you mean");
  // Far from every key: no suggestion.
  const std::string far = load_error("zzzzzzzzzzzz: 1\n");
  EXPECT_CONTAINS(far, ":1: unknown key 'zzzzzzzzzzzz'");
  EXPECT_NOT_CONTAINS(far, "did you mean");
}

TEST_F(SceneConfigTest, WrongTypes) {
  const std::string path = write("N_t: 100\nv_imp_mps: abc\n");
  try {
    scene_load(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":2: key 'v_imp_mps': expected a number, got 'abc'");
  }
  EXPECT_CONTAINS(load_error("N_t: 2.5\n"), ":1: key 'N_t': expected an integer, got '2.5'");
  EXPECT_CONTAINS(load_error("N_t: 1e3\n"), "expected an integer, got '1e3'");
  EXPECT_CONTAINS(load_error("b: \"0.5\"\n"), "expected a number, got the quoted string '0.5'");
  EXPECT_CONTAINS(load_error("b: [1, 2]\n"), "expected a number, got a sequence");
  EXPECT_CONTAINS(load_error("b:\n"), "expected a number, got null");
  EXPECT_CONTAINS(load_error("b: --5\n"), "expected a number, got '--5'");
  EXPECT_CONTAINS(load_error("early_stop: maybe\n"), "expected true or false, got 'maybe'");
  EXPECT_CONTAINS(load_error("gravity: fmm\n"), "expected one of auto, direct, tree, got 'fmm'");
  EXPECT_CONTAINS(load_error("seed: -1\n"), "expected a non-negative integer, got '-1'");
  EXPECT_CONTAINS(load_error("seed: 18446744073709551616\n"), "integer out of range");
  EXPECT_CONTAINS(load_error("N_t: 99999999999\n"), "must be >= 1");
  EXPECT_CONTAINS(load_error("pile_cache: [a]\n"), "expected a string, got a sequence");
  EXPECT_CONTAINS(load_error("pile_collapse_law: stduy\n"),
                  "key 'pile_collapse_law': expected one of scene, study, coulomb, got 'stduy'");
  EXPECT_CONTAINS(load_error("k_n: abc\n"), "expected a number, got 'abc' (or auto)");
}

TEST_F(SceneConfigTest, InfAndNanOnlyWhereAllowed) {
  EXPECT_CONTAINS(load_error("v_imp_mps: inf\n"), "key 'v_imp_mps': must be finite, got 'inf'");
  EXPECT_CONTAINS(load_error("b: .nan\n"), "key 'b': must be a number, got '.nan'");
  EXPECT_CONTAINS(load_error("P_spin_h: nan\n"), "key 'P_spin_h': must be a number, got 'nan'");
  EXPECT_CONTAINS(load_error("P_spin_h: -inf\n"), "key 'P_spin_h': must be > 0 or inf, got -inf");
  EXPECT_CONTAINS(load_error("k_n: inf\n"), "key 'k_n': must be finite");
  EXPECT_CONTAINS(load_error("R_t_m: 1e999\n"), "number out of range");
}

// Every range bound: the value just outside is refused with the key and the range, the bound itself (where
// closed) is accepted.
TEST_F(SceneConfigTest, Ranges) {
  struct Case {
    const char* key;
    const char* bad;
    const char* range;
    const char* good;
  };
  const Case cases[] = {
      {"b", "1.01", "in [-1, 1]", "-1"},
      {"delta_deg", "-1", "in [0, 180]", "180"},
      {"P_spin_h", "0", "> 0 or inf", "3"},
      {"v_imp_mps", "0", "> 0", "0.1"},
      {"start_distance_Rt", "1", "> 1", "3"},
      {"N_t", "0", ">= 1", "10"},
      {"N_p", "0", ">= 1 or -1 (N_t / 10)", "-1"},
      {"N_p", "-2", ">= 1 or -1 (N_t / 10)", "1"},
      {"R_t_m", "-5", "> 0", "1"},
      {"density_kgm3", "0", "> 0", "1000"},
      {"packing_fraction", "0.75", "in (0, 0.74]", "0.74"},
      {"eps_n", "0", "in (0, 1]", "1"},
      {"eps_t", "1.1", "in (0, 1]", "0.5"},
      {"mu_s", "-0.1", ">= 0", "0"},
      {"mu_r", "-1", ">= 0", "0"},
      {"mu_t", "-1", ">= 0", "0"},
      {"beta", "0", "in (0, 1]", "1"},
      {"kt_over_kn", "1.5", "in [0, 1]", "0"},
      {"k_n", "0", "> 0", "1"},
      {"v_max_mps", "0", "> 0", "1"},
      {"x_max_frac", "0.5", "in (0, 0.5)", "0.01"},
      {"steps_per_contact", "0", "> 0", "1"},
      {"dt_s", "-1", "> 0", "0.001"},
      {"gravity_direct_below", "-2", ">= 0 or -1 (the cost model)", "-1"},
      {"theta", "0", "in (0, 1.5]", "1.5"},
      {"theta", "1.6", "in (0, 1.5]", "0.01"},
      {"gravity_every", "0", ">= 1", "1"},
      {"skin_frac", "-0.1", ">= 0", "0"},
      {"t_end_tdyn", "0", "> 0", "1"},
      {"early_stop_tol", "0", "> 0", "0.01"},
      {"early_stop_check_tdyn", "0", "> 0", "0.1"},
      {"snapshot_every", "-1", ">= 0", "0"},
  };
  for (const Case& c : cases) {
    const std::string err = load_error(std::string("\n") + c.key + ": " + c.bad + "\n");
    EXPECT_CONTAINS(err, std::string(":2: key '") + c.key + "': must be " + c.range + ", got ") << c.key;
    EXPECT_EQ(load_error(std::string(c.key) + ": " + c.good + "\n"), "") << c.key << " = " << c.good;
  }
}

TEST_F(SceneConfigTest, SyntaxErrorHasLine) {
  const std::string err = load_error("b: 0\nN_t: [1, 2\nN_p: 3\n");
  EXPECT_CONTAINS(err, "YAML syntax error: ");
  EXPECT_TRUE(std::regex_search(err, std::regex("scene\\.yaml:[0-9]+: YAML syntax error: "))) << err;
  const std::string tab = load_error("b: 0\nN_t: 100\n  bad indent: [\n");
  EXPECT_CONTAINS(tab, "scene.yaml:3: YAML syntax error");
}

TEST_F(SceneConfigTest, TopLevelMustBeMapping) {
  EXPECT_CONTAINS(load_error("- b: 0\n"), "top level must be a mapping of scene keys, got a sequence");
  EXPECT_CONTAINS(load_error("hello\n"), "top level must be a mapping of scene keys, got 'hello'");
}

TEST_F(SceneConfigTest, DuplicateKey) {
  EXPECT_CONTAINS(load_error("b: 0\nN_t: 5\nb: 0.5\n"), ":3: key 'b' given twice (first on line 1)");
}

TEST_F(SceneConfigTest, MissingFile) {
  try {
    scene_load((dir_ / "nope.yaml").string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_CONTAINS(e.what(), "nope.yaml: cannot read scene file: No such file or directory");
  }
  EXPECT_THROW(scene_load(dir_.string()), ConfigError); // a directory is not an empty scene
}

TEST_F(SceneConfigTest, OverridesParseAsYamlAndWin) {
  const SceneParams p =
      scene_load(write("v_imp_mps: 9\nN_t: 100\n"),
                 {"v_imp_mps=11.5", "P_spin_h=.inf", "gravity=direct", " N_t =200", "b=-0.7"});
  EXPECT_EQ(p.v_imp_mps, 11.5);
  EXPECT_EQ(p.N_t, 200);
  EXPECT_EQ(p.gravity, GravityMethod::Direct);
  EXPECT_EQ(p.b, -0.7);
  // Later overrides beat earlier ones.
  EXPECT_EQ(scene_load(write(""), {"b=0.1", "b=0.2"}).b, 0.2);
  // A value may contain '='.
  EXPECT_EQ(scene_load(write(""), {"pile_cache=/a=b"}).pile_cache, "/a=b");
}

TEST_F(SceneConfigTest, OverrideErrors) {
  EXPECT_EQ(load_error("", {"b=2"}), "--set b=2: key 'b': must be in [-1, 1], got 2");
  EXPECT_EQ(load_error("", {"v_imp=9"}), "--set v_imp=9: unknown key 'v_imp' (did you mean 'v_imp_mps'?)");
  EXPECT_EQ(load_error("", {"b"}), "--set b: expected key=value");
  EXPECT_EQ(load_error("", {"=3"}), "--set =3: expected key=value, the key is empty");
  EXPECT_CONTAINS(load_error("", {"b=[1"}), "--set b=[1: key 'b': YAML syntax error: ");
  EXPECT_EQ(load_error("", {"N_t=abc"}), "--set N_t=abc: key 'N_t': expected an integer, got 'abc'");
}

TEST_F(SceneConfigTest, PresetsThenFileThenOverrides) {
  // The preset sets all four knobs.
  const SceneParams fast = scene_load(write("preset: fast\n"));
  EXPECT_EQ(fast.steps_per_contact, 15.0);
  EXPECT_EQ(fast.theta, 0.7);
  EXPECT_EQ(fast.gravity_every, 100);
  EXPECT_TRUE(fast.early_stop);
  EXPECT_EQ(fast.preset, "fast");
  const SceneParams paper = scene_load(write("preset: paper\n"));
  EXPECT_EQ(paper.steps_per_contact, 30.0);
  EXPECT_EQ(paper.theta, 0.3);
  EXPECT_EQ(paper.gravity_every, 5);
  EXPECT_FALSE(paper.early_stop);
  const SceneParams standard = scene_load(write("preset: standard\n"));
  EXPECT_EQ(standard.gravity_every, 50);
  EXPECT_EQ(standard.gravity_every, SceneParams{}.gravity_every); // the defaults are standard's

  // A key in the file beats its preset even when it comes before the preset line.
  const SceneParams a = scene_load(write("theta: 0.9\npreset: fast\n"));
  EXPECT_EQ(a.theta, 0.9);
  EXPECT_EQ(a.gravity_every, 100);
  // An override beats both.
  const SceneParams b = scene_load(write("theta: 0.9\npreset: fast\n"), {"theta=0.4"});
  EXPECT_EQ(b.theta, 0.4);
  // A preset given with --set replaces the file's preset, but the file's explicit keys still win.
  const SceneParams c = scene_load(write("theta: 0.9\npreset: fast\n"), {"preset=paper"});
  EXPECT_EQ(c.preset, "paper");
  EXPECT_EQ(c.theta, 0.9);
  EXPECT_EQ(c.gravity_every, 5); // paper's
  EXPECT_FALSE(c.early_stop);
}

TEST_F(SceneConfigTest, UnknownPresetListsValidOnes) {
  EXPECT_CONTAINS(load_error("\npreset: quick\n"),
                  ":2: key 'preset': unknown preset 'quick' (valid: fast, standard, paper)");
  EXPECT_EQ(scene_preset_names(), (std::vector<std::string>{"fast", "standard", "paper"}));
}

TEST_F(SceneConfigTest, ValidateCrossKeyErrorsAndWarnings) {
  SceneParams p;
  EXPECT_TRUE(scene_validate(p).empty());

  p.N_t = 5; // N_p = -1 -> 0 particles
  EXPECT_THROW(scene_validate(p), ConfigError);
  p.N_p = 5; // equal bodies: contact at 2 R_t
  p.start_distance_Rt = 1.9;
  EXPECT_THROW(scene_validate(p), ConfigError);
  p.start_distance_Rt = 2.1;
  EXPECT_NO_THROW(scene_validate(p));

  SceneParams q;
  q.early_stop = true;
  q.early_stop_check_tdyn = 3.0; // = t_end_tdyn: no check would happen
  EXPECT_THROW(scene_validate(q), ConfigError);

  // Break-up period at 2000 kg/m^3 is 2 pi / sqrt(4 pi G rho / 3) = 8403 s = 2.33 h: 2 h warns, 3 h does not.
  SceneParams s;
  s.P_spin_h = 2.0;
  const auto w = scene_validate(s);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_CONTAINS(w[0], "break-up period 2.33 h");
  s.P_spin_h = 3.0;
  EXPECT_TRUE(scene_validate(s).empty());

  // Debris retirement: off (0) or far enough out for the two-body escape test.
  SceneParams f;
  f.retire_beyond_Rt = 1.5;
  EXPECT_THROW(scene_validate(f), ConfigError);
  f.retire_beyond_Rt = 3.0;
  EXPECT_TRUE(scene_validate(f).empty());

  SceneParams d;
  d.dt_s = 1e-3;
  ASSERT_EQ(scene_validate(d).size(), 1u);
  EXPECT_CONTAINS(scene_validate(d)[0], "steps_per_contact is ignored");
}

TEST_F(SceneConfigTest, LoadRunsCrossKeyValidation) {
  EXPECT_CONTAINS(load_error("N_t: 5\n"), "N_p = -1 means N_t / 10");
}

TEST(SceneConfig, ProjectileCount) {
  SceneParams p;
  EXPECT_EQ(scene_projectile_count(p), 100);
  p.N_t = 10000;
  EXPECT_EQ(scene_projectile_count(p), 1000);
  p.N_p = 7;
  EXPECT_EQ(scene_projectile_count(p), 7);
}

// A scene with every key away from its default, and awkward values for exact round trips.
SceneParams scene_unusual() {
  SceneParams p;
  p.b = -0.7;
  p.delta_deg = 45.0;
  p.P_spin_h = 4.5;
  p.v_imp_mps = 0.1 + 0.2; // not exactly representable in short decimal
  p.start_distance_Rt = 5.0;
  p.N_t = 12345;
  p.N_p = 77;
  p.R_t_m = 999.25;
  p.density_kgm3 = 1234.5678901234567;
  p.packing_fraction = 0.55;
  p.seed = 18446744073709551615ull;
  p.eps_n = 0.2;
  p.eps_t = 0.9;
  p.mu_s = 0.6;
  p.mu_r = 0.1;
  p.mu_t = 0.05;
  p.beta = 0.4;
  p.kt_over_kn = 1.0 / 3.0;
  p.k_n = 4.1e11;
  p.v_max_mps = 12.0;
  p.x_max_frac = 0.02;
  p.steps_per_contact = 33.3;
  p.dt_s = 2.5e-3;
  p.gravity = GravityMethod::Tree;
  p.gravity_direct_below = 500;
  p.theta = 0.31;
  p.gravity_every = 4;
  p.skin_frac = 0.35;
  p.t_end_tdyn = 2.5;
  p.early_stop = true;
  p.early_stop_tol = 1e-4;
  p.early_stop_check_tdyn = 0.05;
  p.snapshot_every = 100;
  p.pile_cache = "dir with: colon # hash \"quotes\" \\ and\ttab";
  p.preset = "fast";
  return p;
}

TEST(SceneConfig, JsonIsCanonical) {
  const nlohmann::json j = scene_to_json(SceneParams{});
  EXPECT_EQ(j.size(), scene_keys().size());
  for (const auto& k : scene_keys()) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["P_spin_h"], "inf");
  EXPECT_TRUE(j["k_n"].is_null());
  EXPECT_TRUE(j["dt_s"].is_null());
  EXPECT_EQ(j["gravity"], "auto");
  EXPECT_TRUE(j["b"].is_number_float());
  EXPECT_TRUE(j["N_t"].is_number_integer());
  EXPECT_TRUE(j["early_stop"].is_boolean());
}

TEST(SceneConfig, JsonRoundTripExact) {
  for (const SceneParams& p : {SceneParams{}, scene_unusual()}) {
    const nlohmann::json j = scene_to_json(p);
    // Through text too: that is how the sweep stores it.
    const SceneParams back = scene_from_json(nlohmann::json::parse(j.dump()));
    EXPECT_EQ(scene_to_json(back), j);
    EXPECT_EQ(back.v_imp_mps, p.v_imp_mps); // bit-exact double
    EXPECT_EQ(back.pile_cache, p.pile_cache);
  }
}

TEST(SceneConfig, JsonErrors) {
  EXPECT_THROW(scene_from_json(nlohmann::json::array()), ConfigError);
  try {
    scene_from_json(nlohmann::json{{"b", "0.5"}}, "case 7");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "case 7: key 'b': expected a number, got the quoted string '0.5'");
  }
  EXPECT_THROW(scene_from_json(nlohmann::json{{"v_imp", 9}}), ConfigError);
  EXPECT_THROW(scene_from_json(nlohmann::json{{"b", {1, 2}}}), ConfigError);
  EXPECT_EQ(scene_from_json(nlohmann::json{{"P_spin_h", "inf"}}).P_spin_h, SceneParams{}.P_spin_h);
}

TEST_F(SceneConfigTest, YamlRoundTripExact) {
  for (const SceneParams& p : {SceneParams{}, scene_unusual()}) {
    const std::string path = write(scene_to_yaml(p), "roundtrip.yaml");
    const SceneParams back = scene_load(path);
    EXPECT_EQ(scene_to_json(back), scene_to_json(p));
    EXPECT_EQ(back.density_kgm3, p.density_kgm3);
  }
}

TEST(SceneConfig, ShippedScenesLoad) {
  const std::string dir = std::string(RUBBLE_SOURCE_DIR) + "/campaigns/scenes/";
  const SceneParams headon = scene_load(dir + "headon.yaml");
  EXPECT_EQ(headon.b, 0.0);
  EXPECT_EQ(headon.delta_deg, 90.0);
  EXPECT_TRUE(std::isinf(headon.P_spin_h));
  EXPECT_EQ(headon.v_imp_mps, 9.0);
  EXPECT_EQ(headon.N_t, 1000);
  const SceneParams tiny = scene_load(dir + "tiny.yaml");
  EXPECT_EQ(tiny.N_t, 50);
  EXPECT_EQ(tiny.N_p, 5);
  EXPECT_EQ(tiny.t_end_tdyn, 0.3);
  EXPECT_EQ(tiny.v_imp_mps, 9.0);
}

// docs/scene.md documents every key (one table row each).
TEST(SceneConfig, DocsListEveryKey) {
  std::ifstream in(std::string(RUBBLE_SOURCE_DIR) + "/docs/scene.md");
  ASSERT_TRUE(in) << "docs/scene.md missing";
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const auto& k : scene_keys()) EXPECT_CONTAINS(doc, "| `" + k + "` |") << k;
}

TEST(SceneConfig, YamlTagsAreRefused) {
  // `N_t: !!float 50` and `b: !!str 0` used to be read as if untagged; a quoted value stays a plain string.
  for (const char* text : {"N_t: !!float 50\n", "b: !!str 0\n", "v_imp_mps: !custom 5\n"}) {
    const auto path =
        std::filesystem::temp_directory_path() / ("rubble_tag_" + std::to_string(::getpid()) + ".yaml");
    std::ofstream(path) << text;
    try {
      scene_load(path.string());
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("YAML tags are not accepted"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(":1: key '"), std::string::npos) << e.what();
    }
    std::filesystem::remove(path);
  }
}

TEST(SceneConfig, DeepNestingIsNamedNotABadFile) {
  // issue 26, W18: 100k levels of [ were "YAML syntax error: bad file" (yaml-cpp's recursion limit). The
  // depth is checked first, in a file (with its line) and in a --set value; brackets in quotes and comments
  // do not count.
  const auto path =
      std::filesystem::temp_directory_path() / ("rubble_deep_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << "N_t: 50\nb: " << std::string(100000, '[') << std::string(100000, ']') << "\n";
  try {
    scene_load(path.string());
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(":2: nesting deeper than 64 levels"), std::string::npos) << e.what();
  }
  std::ofstream(path) << "N_t: 50  # " << std::string(100, '[') << "\nseed: 3\ndescription_ignored: '"
                      << std::string(100, '{') << "'\n";
  try {
    scene_load(path.string());
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).find("nesting"), std::string::npos) << e.what(); // refused for the key
  }
  // Block style nests by indentation: 3000 levels of "x:" were "bad file" too (N3-W3).
  {
    std::ofstream f(path);
    f << "x:\n";
    for (int i = 1; i < 3000; ++i) f << std::string(2 * i, ' ') << "x:\n";
  }
  try {
    scene_load(path.string());
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(":65: nesting deeper than 64 levels (by indentation)"),
              std::string::npos)
        << e.what();
  }
  // A shallow file indented far (a comment, or 200-column indents) is not deep (round 6, N4-W3).
  std::ofstream(path) << "N_t: 50\n"
                      << std::string(200, ' ') << "# far\nseed:\n"
                      << std::string(200, ' ') << "3\n";
  EXPECT_EQ(scene_load(path.string()).seed, 3u);
  std::filesystem::remove(path);
  SceneParams p;
  EXPECT_THROW(scene_apply_overrides(p, {"b=" + std::string(70, '[') + std::string(70, ']')}), ConfigError);
}
