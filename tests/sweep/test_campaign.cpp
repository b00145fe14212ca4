// Campaign files: expansion, de-duplication, case identity, cost model, error messages.
#include "solver/core/simd_target.hpp"
#include "solver/scene/scene_identity.hpp"
#include "solver/solve.hpp"
#include "sweep/campaign.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <map>
#include <set>
#include <tuple>
#include <unistd.h>

using namespace rubble;
using namespace rubble::sweep;

namespace {

const std::string kSource = std::string(RUBBLE_SOURCE_DIR) + "/campaigns/";

std::string error_of(const std::string& text) {
  try {
    campaign_parse(text, "bad.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(Campaign, Ballouz2014ExpandsToTheStudyGrid) {
  const auto c = campaign_load(kSource + "ballouz2014.yaml");
  EXPECT_EQ(c.name, "ballouz2014");
  ASSERT_EQ(c.cases.size(), 120u);
  // Count per (b, delta, P) group and check the speeds against METHOD 7.
  std::map<std::tuple<double, double, double>, std::set<double>> groups;
  for (const auto& k : c.cases) {
    EXPECT_EQ(k.params.N_t, 10000);
    EXPECT_EQ(k.params.N_p, 1000);
    groups[{k.params.b, k.params.delta_deg, k.params.P_spin_h}].insert(k.params.v_imp_mps);
  }
  const double inf = INFINITY;
  const std::set<double> v6_11{6, 7, 8, 9, 10, 11}, v5_10{5, 6, 7, 8, 9, 10}, v5_20{5, 10, 15, 20},
      v5_30{5, 10, 15, 20, 25, 30};
  std::map<std::tuple<double, double, double>, std::set<double>> expected;
  for (double P : {inf, 6.0, 4.5, 3.0}) expected[{0, 90, P}] = v6_11;
  for (double P : {inf, 6.0, 3.0}) {
    expected[{0, 45, P}] = v5_10;
    expected[{0, 0, P}] = v5_10;
    for (double b : {0.5, -0.5}) expected[{b, 90, P}] = v5_20;
    for (double b : {0.7, -0.7}) expected[{b, 90, P}] = v5_30;
  }
  EXPECT_EQ(groups, expected);
  std::set<std::string> ids;
  for (const auto& k : c.cases) ids.insert(k.id);
  EXPECT_EQ(ids.size(), 120u);
}

TEST(Campaign, LowresIsTheSameGridAtLowerResolution) {
  const auto hi = campaign_load(kSource + "ballouz2014.yaml");
  const auto lo = campaign_load(kSource + "ballouz2014-lowres.yaml");
  ASSERT_EQ(lo.cases.size(), 120u);
  for (std::size_t i = 0; i < lo.cases.size(); ++i) {
    EXPECT_EQ(lo.cases[i].params.N_t, 1000);
    EXPECT_EQ(lo.cases[i].params.v_imp_mps, hi.cases[i].params.v_imp_mps);
    EXPECT_EQ(lo.cases[i].params.b, hi.cases[i].params.b);
  }
}

TEST(Campaign, QuickHasTwoSpinsOfHeadOnCases) {
  const auto c = campaign_load(kSource + "quick.yaml");
  std::set<double> spins;
  for (const auto& k : c.cases) {
    EXPECT_EQ(k.params.b, 0);
    EXPECT_EQ(k.params.delta_deg, 90);
    spins.insert(k.params.P_spin_h);
  }
  EXPECT_GE(spins.size(), 2u);
  EXPECT_GE(c.cases.size(), 8u);
}

TEST(Campaign, DuplicatesAcrossBlocksAreRemoved) {
  const auto c = campaign_parse(R"(
name: dup
defaults: {N_t: 100}
grid:
  - {b: 0, v_imp_mps: [5, 6, 7]}
  - {b: [0, 0.0, 0e0], v_imp_mps: [6.0, 7, 8]}
)",
                                "dup.yaml");
  // Block 1 gives v 5, 6, 7; block 2 adds only v 8 (b = 0 three ways, v 6 and 7 repeated).
  ASSERT_EQ(c.cases.size(), 4u);
  std::vector<double> v;
  for (const auto& k : c.cases) v.push_back(k.params.v_imp_mps);
  EXPECT_EQ(v, (std::vector<double>{5, 6, 7, 8}));
}

TEST(Campaign, HashIgnoresKeyOrderAndNumberFormat) {
  const auto a = campaign_parse(
      "name: a\ndefaults: {N_t: 100, R_t_m: 1000}\ngrid: [{v_imp_mps: 6, P_spin_h: inf}]\n", "a");
  const auto b = campaign_parse(
      "name: b\ndefaults: {R_t_m: 1.0e3, N_t: 100}\ngrid: [{P_spin_h: .inf, v_imp_mps: 6.00}]\n", "b");
  ASSERT_EQ(a.cases.size(), 1u);
  ASSERT_EQ(b.cases.size(), 1u);
  EXPECT_EQ(a.cases[0].id, b.cases[0].id);
  EXPECT_EQ(a.cases[0].id.size(), 16u);
  // Canonical JSON: reordered and reformatted JSON text gives the same id.
  const auto j1 = nlohmann::json::parse(R"({"v_imp_mps": 6, "b": 0.5, "P_spin_h": "inf"})");
  const auto j2 = nlohmann::json::parse(R"({"P_spin_h": "inf", "b": 5e-1, "v_imp_mps": 6.0})");
  EXPECT_EQ(case_id_compute(j1), case_id_compute(j2));
  // Non-physics keys do not change the identity.
  auto j3 = j1;
  j3["pile_cache"] = "/tmp/elsewhere";
  j3["snapshot_every"] = 100;
  EXPECT_EQ(case_id_compute(j1), case_id_compute(j3));
}

TEST(Campaign, HashChangesWithAnyValue) {
  const auto base = campaign_parse("name: a\ngrid: [{v_imp_mps: 6}]\n", "a").cases[0];
  for (const char* block : {"{v_imp_mps: 6.000001}", "{v_imp_mps: 6, seed: 2}", "{v_imp_mps: 6, eps_n: 0.7}",
                            "{v_imp_mps: 6, P_spin_h: 3}", "{v_imp_mps: 6, N_t: 999}"}) {
    const auto other = campaign_parse(std::string("name: a\ngrid: [") + block + "]\n", "a").cases[0];
    EXPECT_NE(base.id, other.id) << block;
  }
}

TEST(Campaign, CostModelMatchesTheStudyTimeStep) {
  SceneParams p; // study material; METHOD 2: dt ~ 3 ms at N_t = 10000, k_n ~ 4e11 kg/s^2 for v_max 10 m/s
  p.N_t = 10000;
  p.N_p = 1000;
  const double G = 6.674e-11;
  const double t_end = p.t_end_tdyn / std::sqrt(G * p.density_kgm3);
  const double steps = case_cost(p) / 11000;
  const double dt = t_end / steps;
  // "dt ~ 3 ms": our estimate must land within 20% (the study quotes one significant figure).
  EXPECT_NEAR(dt, 3e-3, 0.6e-3);
  // Cost is proportional to particles at fixed dt: doubling N_p adds exactly N_p x steps.
  SceneParams q = p;
  q.N_p = 2000;
  EXPECT_NEAR(case_cost(q) - case_cost(p), 1000 * steps, 1e-6 * case_cost(p));
  // A spin relaxation of 2 t_dyn integrates the target alone for 2/3 of the run's 3 t_dyn: N_t x 2/3 steps.
  // Without spin there is no relaxation, so no cost.
  SceneParams r = p;
  r.spin_relax_tdyn = 2.0;
  EXPECT_EQ(case_cost(r), case_cost(p));
  r.P_spin_h = 3.0;
  EXPECT_NEAR(case_cost(r) - case_cost(p), 10000 * steps * 2.0 / 3.0, 1e-6 * case_cost(p));
}

TEST(Campaign, CaseYamlRoundTripsToTheSameCase) {
  const auto c =
      campaign_parse("name: a\ndefaults: {N_t: 123, eps_n: 0.75}\ngrid: [{P_spin_h: [inf, 4.5]}]\n", "a");
  for (const auto& k : c.cases) {
    SceneParams p;
    scene_apply(p, YAML::Load(case_yaml(k)), "case.yaml");
    EXPECT_EQ(case_id_compute(scene_to_json(p)), k.id) << case_yaml(k);
  }
}

// Existing databases resume only if ids never change: these are the ids of rubble before the campaign path
// stopped converting through JSON (aaf285b). A change here means the canonical hash input changed.
// The numerical defaults of 2026-12-22 written out (gravity every 10 steps, no debris retirement): cases made
// then keep their ids when these are in the file.
constexpr const char* kKnobsBefore = ", gravity_every: 10, retire_beyond_Rt: 0";

TEST(Campaign, CaseIdsArePinned) {
  const auto parse = [](const std::string& knobs) {
    return campaign_parse("name: pin\ndefaults: {N_t: 123, eps_n: 0.75" + knobs +
                              "}\ngrid:\n  - {P_spin_h: [inf, 4.5], v_imp_mps: 6, replicas: 2}\n",
                          "pin");
  };
  const auto c = parse(kKnobsBefore);
  ASSERT_EQ(c.cases.size(), 4u);
  // Physics version 3 (the study's contact law as the default): every id changed with it, as it must. At
  // version 2 they were b762b6dab8af7aa2, 3f34c0def95fc2b5, 261c926909951cf6, d90ed5698c2935b9 (the Coulomb
  // law keeps them: CoulombLawKeepsVersion2Ids); at version 1 dd4827e51d8bea9e, 9a68a1b3bc52b729,
  // c5e66b864c502141, ea5798b1f2711344.
  const char* const expected[] = {"515f848198ef7384", "edfe84b0d26b9e0b", "2ab56591c9f0aa56",
                                  "91aed753f6460805"};
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(c.cases[i].id, expected[i]) << i;
  // Today's defaults (gravity every 50 steps, debris retired beyond 3 R_t): other cases.
  const auto now = parse("");
  const char* const expected_now[] = {"1f1cb210b15eae74", "22591117fd25cfba", "af3f68ec34e25f1e",
                                      "e2630f5908956f87"};
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(now.cases[i].id, expected_now[i]) << i;
}

TEST(Campaign, CoulombLawKeepsVersion2Ids) {
  // The Coulomb law computes physics version 2 bit for bit, so its cases keep their version-2 ids (the ones
  // CaseIdsArePinned had before the study's law became the default): old databases' results stay theirs.
  const auto c =
      campaign_parse(std::string("name: pin\ndefaults: {N_t: 123, eps_n: 0.75, slip_reset_b: 1, "
                                 "normal_clamp: true, spring_rotation: false") +
                         kKnobsBefore + "}\ngrid:\n  - {P_spin_h: [inf, 4.5], v_imp_mps: 6, replicas: 2}\n",
                     "pin");
  ASSERT_EQ(c.cases.size(), 4u);
  const char* const version2[] = {"b762b6dab8af7aa2", "3f34c0def95fc2b5", "261c926909951cf6",
                                  "d90ed5698c2935b9"};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(c.cases[i].id, version2[i]) << i;
    EXPECT_EQ(scene_physics_version(c.cases[i].scene()), 2);
  }
  // A version-2 result.json's scene has no law keys: read back as such, it is the same case.
  nlohmann::json old_scene = c.cases[0].scene();
  for (const char* key : {"slip_reset_b", "normal_clamp", "spring_rotation"}) old_scene.erase(key);
  scene_json_upgrade(old_scene, 2);
  EXPECT_EQ(case_id_compute(scene_to_json(scene_from_json(old_scene))), version2[0]);
  // Any one part of the study's law makes it another case, of version 3.
  for (const char* part : {"slip_reset_b: 0.5", "normal_clamp: false", "spring_rotation: true"}) {
    const auto d =
        campaign_parse(std::string("name: pin\ndefaults: {N_t: 123, eps_n: 0.75, slip_reset_b: 1, "
                                   "normal_clamp: true, spring_rotation: false") +
                           kKnobsBefore + "}\ngrid:\n  - {" + part + ", P_spin_h: inf, v_imp_mps: 6}\n",
                       "pin");
    EXPECT_NE(d.cases.at(0).id, version2[0]) << part;
    EXPECT_EQ(scene_physics_version(d.cases.at(0).scene()), kPhysicsVersion) << part;
  }
}

TEST(Campaign, GravityDirectBelowDefaultKeepsIds) {
  // The default gravity_direct_below (-1: the cost model) hashes as the former default 2000, so cases from
  // before keep their ids (CaseIdsArePinned); another explicit value is another case.
  const auto id_of = [](const std::string& extra) {
    return campaign_parse("name: pin\ndefaults: {N_t: 123, eps_n: 0.75" + std::string(kKnobsBefore) + extra +
                              "}\ngrid:\n  - {P_spin_h: [inf], v_imp_mps: 6}\n",
                          "pin")
        .cases.at(0)
        .id;
  };
  EXPECT_EQ(id_of(""), "515f848198ef7384"); // CaseIdsArePinned's first case (physics version 3)
  EXPECT_EQ(id_of(", gravity_direct_below: 2000"), id_of(""));
  EXPECT_EQ(id_of(", gravity_direct_below: -1"), id_of(""));
  EXPECT_NE(id_of(", gravity_direct_below: 1500"), id_of(""));
}

TEST(Campaign, IdentityComesFromTheKeyTable) {
  // Every key has an identity in the table (scene_identity.hpp); the keys left out of case ids are pinned so
  // that a change to the table is deliberate (it would change ids).
  for (const auto& key : scene_keys()) EXPECT_NE(scene_key_identity(key), nullptr) << key;
  const std::set<std::string> non_physics{"pile_cache", "snapshot_every",     "snapshot_frames",
                                          "preset",     "outcome_every_tdyn", "expect_contact"};
  EXPECT_EQ(scene_keys_non_physics(), non_physics);
  for (const char* k : {"b", "delta_deg", "P_spin_h", "v_imp_mps", "seed", "replica", "snapshot_frames"})
    EXPECT_TRUE(scene_keys_not_setting().count(k)) << k;
  for (const char* k : {"N_t", "eps_n", "mu_s", "slip_reset_b", "retire_beyond_Rt", "t_end_tdyn"})
    EXPECT_FALSE(scene_keys_not_setting().count(k)) << k;
  // A key that only watches or writes the run changes neither the case id nor the checkpoint key (one rule).
  SceneParams p;
  const auto id = case_id_compute(scene_to_json(p));
  const auto checkpoint = checkpoint_scene_key(p);
  EXPECT_EQ(checkpoint, id + "@" + simd::target_name()); // a checkpoint resumes on its own target only
  p.snapshot_frames = 7;
  p.outcome_every_tdyn = 0.2;
  p.pile_cache = "/elsewhere";
  p.expect_contact = false;
  EXPECT_EQ(case_id_compute(scene_to_json(p)), id);
  EXPECT_EQ(checkpoint_scene_key(p), checkpoint);
  p.t_end_tdyn *= 2; // a physics key: another case, and a checkpoint that does not resume it
  EXPECT_NE(case_id_compute(scene_to_json(p)), id);
  EXPECT_NE(checkpoint_scene_key(p), checkpoint);
}

TEST(Campaign, ErrorsNameFileLineAndKey) {
  // Syntax error: the line of the bad token.
  auto e = error_of("name: x\ngrid:\n  - {b: [0, 1}\n");
  EXPECT_NE(e.find("bad.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("syntax"), std::string::npos) << e;
  // Unknown scene key in a block.
  e = error_of("name: x\ngrid:\n  - b: 0\n    v_imp: [5]\n");
  EXPECT_NE(e.find("bad.yaml:4"), std::string::npos) << e;
  EXPECT_NE(e.find("'v_imp'"), std::string::npos) << e;
  // Wrong type: the value's line and the key.
  e = error_of("name: x\ngrid:\n  - b: 0\n    v_imp_mps: [5, fast]\n");
  EXPECT_NE(e.find("bad.yaml:4"), std::string::npos) << e;
  EXPECT_NE(e.find("v_imp_mps"), std::string::npos) << e;
  // Empty grid, and an empty list.
  e = error_of("name: x\ngrid: []\n");
  EXPECT_NE(e.find("bad.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("grid"), std::string::npos) << e;
  e = error_of("name: x\ngrid:\n  - v_imp_mps: []\n");
  EXPECT_NE(e.find("bad.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("v_imp_mps"), std::string::npos) << e;
  // Unknown top-level key; missing name; wrong type in defaults.
  e = error_of("name: x\ngird: []\n");
  EXPECT_NE(e.find("bad.yaml:2"), std::string::npos) << e;
  EXPECT_NE(e.find("'gird'"), std::string::npos) << e;
  e = error_of("grid: [{b: 0}]\n");
  EXPECT_NE(e.find("'name'"), std::string::npos) << e;
  e = error_of("name: x\ndefaults:\n  N_t: many\ngrid: [{b: 0}]\n");
  EXPECT_NE(e.find("bad.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("N_t"), std::string::npos) << e;
}

// ---- Replicas and search blocks (docs/sweep.md) ----

// The case id of a one-point campaign at b = 0, 6 m/s plus the given grid keys (", key: value, ...").
namespace {
std::string id(const std::string& extra) {
  return campaign_parse("name: r\ngrid:\n  - {b: 0, v_imp_mps: 6" + extra + "}\n", "r.yaml").cases.at(0).id;
}
} // namespace

TEST(Campaign, RetirementOffKeepsTheIdAndOnChangesIt) {
  // retire_beyond_Rt 0 is what every case before the key meant: left out of the id. Any other value is other
  // physics, the default 3 included (so a default case is not an old case without retirement).
  EXPECT_EQ(id(", retire_beyond_Rt: 3"), id(""));
  EXPECT_NE(id(", retire_beyond_Rt: 0"), id(""));
  EXPECT_NE(id(", retire_beyond_Rt: 3"), id(", retire_beyond_Rt: 5"));
  const nlohmann::json off = scene_identity_json(scene_to_json([] {
    SceneParams p;
    p.retire_beyond_Rt = 0.0;
    return p;
  }()));
  EXPECT_FALSE(off.contains("retire_beyond_Rt"));
  EXPECT_EQ(scene_identity_json(scene_to_json(SceneParams{})).at("retire_beyond_Rt"), 3.0);
}

TEST(Campaign, SpinRelaxationOffOrWithoutSpinKeepsTheId) {
  // Off (0) is the rigid spin-up every earlier case had; without spin there is nothing to relax.
  EXPECT_EQ(id(", P_spin_h: 3"), id(", P_spin_h: 3, spin_relax_tdyn: 0"));
  EXPECT_EQ(id(", P_spin_h: 3"), id(", P_spin_h: 3, spin_relax_tdyn: 0, spin_relax_round_tdyn: 0.25"));
  EXPECT_EQ(id(""), id(", spin_relax_tdyn: 2"));
  EXPECT_NE(id(", P_spin_h: 3"), id(", P_spin_h: 3, spin_relax_tdyn: 2"));
  EXPECT_NE(id(", P_spin_h: 3, spin_relax_tdyn: 2"),
            id(", P_spin_h: 3, spin_relax_tdyn: 2, spin_relax_round_tdyn: 0.25"));
}

TEST(Campaign, DefaultCollapseFrictionKeepsTheId) {
  EXPECT_EQ(id(""), id(", pile_collapse_mu_s: 0.5"));
  EXPECT_NE(id(""), id(", pile_collapse_mu_s: 0"));
}

TEST(Campaign, CollapseLawUnderTheScenesLawKeepsTheId) {
  // scene (the run's own law) is what the builder did before the key: left out. A named law is hashed even
  // when it is the run's, since the run's law keys can change beside it.
  EXPECT_EQ(id(""), id(", pile_collapse_law: scene"));
  EXPECT_EQ(id(""), id(", pile_collapse_law: Scene"));
  EXPECT_NE(id(""), id(", pile_collapse_law: study"));
  EXPECT_NE(id(", pile_collapse_law: study"), id(", pile_collapse_law: coulomb"));
  const std::string coulomb = ", slip_reset_b: 1, normal_clamp: true, spring_rotation: false";
  EXPECT_NE(id(coulomb), id(coulomb + ", pile_collapse_law: study"));
}

TEST(Campaign, SizeDistributionInGridsAndDefaults) {
  // Equal spheres are every case before the key: left out of the id, whichever way they are written.
  EXPECT_EQ(id(""), id(", size_dist: equal"));
  EXPECT_EQ(id(""), id(", size_dist: {kind: equal}"));
  EXPECT_NE(id(""), id(", size_dist: {kind: uniform, r_max_over_r_min: 2}"));
  EXPECT_EQ(id(", size_dist: uniform"), id(", size_dist: {kind: uniform, r_max_over_r_min: 2}"));
  // A list of mappings is an axis of the grid; a mapping in `defaults` applies to every block.
  const Campaign c =
      campaign_parse("name: s\ngrid:\n  - {b: 0, v_imp_mps: 6, size_dist: [equal, {kind: uniform}, "
                     "{kind: powerlaw, r_max_over_r_min: 3, slope: -3}]}\n",
                     "s.yaml");
  ASSERT_EQ(c.cases.size(), 3u);
  EXPECT_EQ(c.cases[2].params.size_dist.kind, SizeKind::PowerLaw);
  EXPECT_EQ(c.cases[2].params.size_dist.r_max_over_r_min, 3.0);
  const Campaign d = campaign_parse("name: d\ndefaults:\n  size_dist: {kind: lognormal, r_max_over_r_min: "
                                    "2}\ngrid:\n  - {b: 0, v_imp_mps: 6}\n",
                                    "d.yaml");
  EXPECT_EQ(d.cases.at(0).params.size_dist.kind, SizeKind::LogNormal);
  // A bad field names the file, the line and the key.
  const std::string e = error_of("name: x\ngrid:\n  - {b: 0, size_dist: {kind: uniform, slop: -3}}\n");
  EXPECT_NE(e.find("bad.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("size_dist"), std::string::npos) << e;
  EXPECT_NE(e.find("'slop'"), std::string::npos) << e;
  // Other keys still take plain values only.
  EXPECT_NE(error_of("name: x\ngrid:\n  - {b: 0, mu_s: {kind: uniform}}\n").find("mu_s"), std::string::npos);
}

TEST(Campaign, SearchNeedsTheContactCheck) {
  // A search with expect_contact: false could propose speeds whose runs end before the bodies touch.
  const std::string e = error_of("name: x\ndefaults: {expect_contact: false}\ngrid:\n  - {b: 0, search: "
                                 "{target: 0.5, v_imp_mps: [0.5, 16], max_runs: 10}}\n");
  EXPECT_NE(e.find("needs expect_contact: true"), std::string::npos) << e;
  EXPECT_NE(e.find("bad.yaml:4"), std::string::npos) << e;
}

TEST(Campaign, ReplicasMultiplyEveryPointAndReplicaZeroKeepsItsId) {
  const std::string plain = "name: r\ngrid:\n  - {b: 0, v_imp_mps: [6, 8]}\n";
  const auto one = campaign_parse(plain, "r.yaml");
  const auto three =
      campaign_parse("name: r\ndefaults: {replicas: 3}\ngrid:\n  - {b: 0, v_imp_mps: [6, 8]}\n", "r.yaml");
  ASSERT_EQ(one.cases.size(), 2u);
  ASSERT_EQ(three.cases.size(), 6u);
  std::set<std::string> ids;
  for (const auto& k : three.cases) ids.insert(k.id);
  EXPECT_EQ(ids.size(), 6u);
  // Replica 0 is the scene as given: databases from before replicas keep their results.
  EXPECT_TRUE(ids.count(one.cases[0].id) && ids.count(one.cases[1].id));
  std::map<int, int> per_replica;
  for (const auto& k : three.cases) {
    ++per_replica[k.params.replica];
    EXPECT_EQ(k.params.seed, 1u) << "rotation mode keeps the pile";
  }
  EXPECT_EQ(per_replica, (std::map<int, int>{{0, 2}, {1, 2}, {2, 2}}));
  // A block's own count overrides the defaults'; pile mode derives a new seed per replica.
  const auto block = campaign_parse(
      "name: r\ndefaults: {replicas: 3, seed: 5}\ngrid:\n  - {b: 0, v_imp_mps: 6, replicas: 2, replica_mode: "
      "pile}\n",
      "r.yaml");
  ASSERT_EQ(block.cases.size(), 2u);
  EXPECT_EQ(block.cases[0].params.seed, 5u);
  EXPECT_NE(block.cases[1].params.seed, 5u);
  EXPECT_LT(block.cases[1].params.seed, 1ULL << 53); // exact in JSON doubles
  EXPECT_EQ(block.cases[1].params.replica, 1);
}

TEST(Campaign, ReplicaBesideReplicasIsRefused) {
  // replicas: 2 gives the cases replica 0 and 1: a replica: 3 beside it used to vanish without a word.
  for (const char* text : {"name: r\ngrid:\n  - {v_imp_mps: 5, replicas: 2, replica: 3}\n",
                           "name: r\ndefaults: {replica: 3}\ngrid:\n  - {v_imp_mps: 5, replicas: 2}\n"}) {
    try {
      campaign_parse(text, "r.yaml");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("key 'replica' beside 'replicas: 2'"), std::string::npos)
          << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("r.yaml:", 0), 0u) << e.what();
    }
  }
  // One replica (the default) leaves an explicit replica alone: that is how a single turned pile is asked
  // for.
  EXPECT_EQ(
      campaign_parse("name: r\ngrid:\n  - {v_imp_mps: 5, replica: 3}\n", "r.yaml").cases.at(0).params.replica,
      3);
}

TEST(Campaign, ReplicaAndSearchErrorsNameTheKey) {
  EXPECT_NE(
      error_of("name: r\ndefaults: {replicas: 0}\ngrid:\n  - {b: 0}\n").find("bad.yaml:2: key 'replicas'"),
      std::string::npos);
  EXPECT_NE(error_of("name: r\ngrid:\n  - {b: 0, replica_mode: spin}\n").find("'replica_mode'"),
            std::string::npos);
  EXPECT_NE(error_of("name: r\ngrid:\n  - {b: 0, v_imp_mps: 6, search: {v_imp_mps: [4, 16]}}\n")
                .find("remove 'v_imp_mps'"),
            std::string::npos);
  EXPECT_NE(
      error_of("name: r\ngrid:\n  - {b: 0, search: {target: 0.5}}\n").find("'search.v_imp_mps': required"),
      std::string::npos);
  // A range whose slowest speed would end the run before contact: refused before any case exists.
  EXPECT_NE(
      error_of("name: r\ndefaults: {N_t: 50, t_end_tdyn: 0.3}\ngrid:\n  - {b: 0, search: {v_imp_mps: [0.8, "
               "16]}}\n")
          .find("key 'search.v_imp_mps': the range's lower end 0.8 m/s"),
      std::string::npos);
  EXPECT_NE(error_of("name: r\ngrid:\n  - {b: 0, search: {v_imp_mps: [9, 4]}}\n").find("0 < lo < hi"),
            std::string::npos);
  EXPECT_NE(
      error_of("name: r\ngrid:\n  - {b: 0, search: {v_imp_mps: [4, 9], tol: 1}}\n").find("'search.tol'"),
      std::string::npos);
  EXPECT_NE(error_of("name: r\ngrid:\n  - {b: 0, replicas: 4, search: {v_imp_mps: [4, 9], max_runs: 6}}\n")
                .find("two speeds of 4 replicas"),
            std::string::npos);
}

TEST(Campaign, SearchBlocksMakeGroupsNotCases) {
  const auto c = campaign_parse("name: s\ndefaults: {N_t: 50, replicas: 2}\ngrid:\n"
                                "  - {b: 0, v_imp_mps: 7}\n"
                                "  - {b: 0, P_spin_h: [inf, 3], search: {target: 0.5, v_imp_mps: [4, 16], "
                                "rel_tol: 0.05, max_runs: 20}}\n",
                                "s.yaml");
  EXPECT_EQ(c.cases.size(), 2u); // the fixed block's point, 2 replicas
  ASSERT_EQ(c.searches.size(), 2u);
  EXPECT_EQ(c.searches[0].label, "b=0 delta=90 P=inf");
  EXPECT_EQ(c.searches[1].label, "b=0 delta=90 P=3h");
  EXPECT_EQ(c.searches[1].replicas.count, 2);
  EXPECT_DOUBLE_EQ(c.searches[1].spec.v_hi_mps, 16);
  EXPECT_DOUBLE_EQ(c.searches[1].spec.rel_tol, 0.05);
  EXPECT_EQ(c.searches[1].spec.max_runs, 20);
  EXPECT_EQ(c.searches[1].base.N_t, 50);
  // A ladder: the block's other varying keys name its groups (they were indistinguishable in `status`).
  const auto l =
      campaign_parse("name: l\ngrid:\n  - {b: 0, N_t: [125, 250], search: {v_imp_mps: [4, 16]}}\n", "l.yaml");
  ASSERT_EQ(l.searches.size(), 2u);
  EXPECT_EQ(l.searches[0].label, "b=0 delta=90 P=inf N_t=125");
  EXPECT_EQ(l.searches[1].label, "b=0 delta=90 P=inf N_t=250");
}

TEST(Campaign, SetOverridesEveryCaseAsACampaignOfItsOwn) {
  const std::string text = "name: s\ndefaults: {N_t: 50}\n# a comment\ngrid:\n"
                           "  - {b: [0, 0.5], v_imp_mps: 5}\n  - {b: 0, v_imp_mps: 6, N_t: 60}\n";
  const auto plain = campaign_with_overrides(text, "s.yaml", {}, {});
  const auto varied = campaign_with_overrides(text, "s.yaml", {}, {"N_t=70", "mu_s=0.2"});
  EXPECT_EQ(plain.name, "s");
  EXPECT_EQ(varied.name, "s@N_t=70,mu_s=0.2");
  ASSERT_EQ(varied.cases.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    // --set wins over the block's own N_t, and every case is a new one (the scene, hence the id, changed).
    EXPECT_EQ(varied.cases[i].params.N_t, 70);
    EXPECT_DOUBLE_EQ(varied.cases[i].params.mu_s, 0.2);
    EXPECT_NE(varied.cases[i].id, plain.cases[i].id);
  }
  // The stored text re-parses to the same campaign: same name, same cases (status and analyze read it back).
  const auto again = campaign_parse(varied.text, "stored");
  EXPECT_EQ(again.name, varied.name);
  ASSERT_EQ(again.cases.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(again.cases[i].id, varied.cases[i].id);
  // The file's own `set` key does the same, under the file's name.
  const auto in_file = campaign_parse(text + "set: [N_t=70, mu_s=0.2]\n", "s.yaml");
  EXPECT_EQ(in_file.name, "s");
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(in_file.cases[i].id, varied.cases[i].id);
}

TEST(Campaign, SetErrorsNameTheItem) {
  const std::string text = "name: s\ngrid: [{v_imp_mps: 5}]\n";
  const auto error_with = [&](const std::vector<std::string>& set) {
    try {
      campaign_with_overrides(text, "s.yaml", {}, set);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_with({"N_tt=5"}).find("--set N_tt=5: unknown key 'N_tt'"), std::string::npos);
  EXPECT_NE(error_with({"N_t"}).find("expected key=value"), std::string::npos);
  // A second YAML document in the value is refused, not dropped.
  EXPECT_NE(error_with({"b=0.5\n---\nb: 1"}).find("2 YAML documents"), std::string::npos);
  // A searched block proposes its own speeds.
  const std::string search = "name: s\ndefaults: {N_t: 50, t_end_tdyn: 0.3}\n"
                             "grid: [{search: {target: 0.9, v_imp_mps: [4, 16], max_runs: 4}}]\n";
  try {
    campaign_with_overrides(search, "s.yaml", {}, {"v_imp_mps=5"});
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("s.yaml:3: a block with 'search'"), std::string::npos) << e.what();
  }
  // In the file: the key and its line.
  EXPECT_NE(error_of("name: s\nset: [N_tt=5]\ngrid: [{v_imp_mps: 5}]\n").find("bad.yaml:2: key 'set'"),
            std::string::npos);
  EXPECT_NE(error_of("name: s\nset: N_t=5\ngrid: [{v_imp_mps: 5}]\n").find("expected a list"),
            std::string::npos);
}

TEST(Campaign, PileFileGridReadsEachFileFromTheCampaignsFolder) {
  // Two small piles (a cube of 8 touching grains, and a looser one) as LAMMPS data files beside the campaign
  // file: a grid over them gives one case per pile, N_t from each file, and ids of their particles.
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("rubble-campaign-pile-file-" + std::to_string(::getpid()));
  fs::create_directories(dir / "piles");
  const auto cube = [&](const std::string& name, double spacing) {
    std::ofstream out(dir / "piles" / name);
    out << "cube\n\n8 atoms\n1 atom types\n\nAtoms # sphere\n\n";
    for (int i = 0; i < 8; ++i)
      out << i + 1 << " 1 2 2000 " << spacing * (i & 1) << " " << spacing * ((i >> 1) & 1) << " "
          << spacing * (i >> 2) << "\n";
  };
  cube("a.data", 2.0);
  cube("b.data", 2.5);
  const std::string source = (dir / "c.yaml").string();
  const Campaign c = campaign_parse("name: files\ndefaults: {N_p: 1, t_end_tdyn: 0.2}\ngrid:\n"
                                    "  - {pile_file: [piles/a.data, {target: piles/b.data}], v_imp_mps: 6}\n",
                                    source);
  ASSERT_EQ(c.cases.size(), 2u);
  EXPECT_NE(c.cases[0].id, c.cases[1].id);
  for (const auto& k : c.cases) {
    EXPECT_EQ(k.params.N_t, 8);
    EXPECT_TRUE(k.scene()["pile_file"].contains("target_xxh3"));
  }
  EXPECT_EQ(c.cases[0].params.pile_file.target.path, (dir / "piles" / "a.data").string());
  EXPECT_GT(c.cases[1].params.R_t_m, c.cases[0].params.R_t_m); // the looser cube is the larger body
  // A defaults key the file decides, given another value, is refused naming the grid's file and line.
  try {
    campaign_parse("name: files\ndefaults: {N_p: 1, N_t: 9}\ngrid:\n  - {pile_file: piles/a.data}\n", source);
    ADD_FAILURE() << "N_t: 9 beside an 8-grain pile_file was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(source + ":4: key 'pile_file': N_t = 9 is given"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}
