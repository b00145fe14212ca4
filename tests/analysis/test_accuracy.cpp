// The accuracy study's bookkeeping (analysis/accuracy.cpp): which knob a case varies, errors against the
// reference of its scene, the noise floor, speed-ups, the Pareto front, the preset table; and
// `rubble analyze --accuracy` against a real results database.
#include "analysis/accuracy.hpp"
#include "analysis/commands.hpp"
#include "solver/scene/scene_config.hpp"
#include "sweep/campaign.hpp"
#include "sweep/store.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>
#include <unistd.h>

namespace rubble::analysis {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

SceneParams reference_params() {
  SceneParams p;
  scene_apply(p, YAML::Load("{N_t: 500, preset: standard, gravity: direct}"), "test");
  return p;
}

// A run of the reference with `changes` (a YAML mapping of scene keys) applied, as the sweep records it.
AccuracyRun run_make(const std::string& id, const std::string& changes, double M_LR, double cpu_s) {
  SceneParams p = reference_params();
  if (!changes.empty()) scene_apply(p, YAML::Load(changes), "test");
  AccuracyRun r;
  r.case_id = id;
  r.scene = scene_to_json(p);
  r.result = {
      {"outcome", {{"M_LR_over_M_tot", M_LR}}},
      {"diagnostics", {{"energy_drift_rel", 1e-3}, {"angmom_drift_rel", 1e-12}, {"max_overlap_frac", 0.01}}},
      {"numerics", {{"t_sim_s", 2000.0}, {"steps", 1000}}},
      {"bodies", {{"t_dyn_s", 1000.0}}},
      {"timing", {{"wall_s", cpu_s + 5.0}, {"phases_s", {{"pile", 5.0}}}, {"particle_steps_per_s", 1e6}}}};
  r.cpu_s = cpu_s + 5.0; // the pile phase (5 s) is taken off both
  return r;
}

const AccuracyRow& row_find(const AccuracyScene& s, const std::string& knob, const std::string& value) {
  for (const auto& r : s.rows)
    if (r.knob == knob && r.value == value) return r;
  throw std::runtime_error("no row " + knob + "=" + value);
}

TEST(Accuracy, NamesTheKnobEachCaseVariesAndMeasuresItAgainstTheReference) {
  const std::vector<AccuracyRun> runs = {
      run_make("ref", "", 0.50, 100),
      run_make("s2", "{seed: 2}", 0.52, 100),
      run_make("s3", "{seed: 3}", 0.48, 100),
      run_make("n250", "{N_t: 250}", 0.45, 30),
      run_make("spc10", "{steps_per_contact: 10}", 0.505, 33),
      run_make("tree", "{gravity: tree, theta: 0.7}", 0.49, 80),
      run_make("tree5", "{gravity: tree}", 0.501, 90), // the reference's theta 0.5, now used
      run_make("fast", "{preset: fast}", 0.51, 10),
      run_make("fastx", "{preset: fast, x_max_frac: 0.02}", 0.53, 5),
      run_make("two", "{steps_per_contact: 20, gravity_every: 5}", 0.50, 200),
  };
  const auto report = accuracy_compute(runs, scene_to_json(reference_params()));
  ASSERT_EQ(report.scenes.size(), 1u);
  const auto& s = report.scenes[0];
  EXPECT_EQ(s.scene, "b=0 delta=90 P=inf v=9");
  ASSERT_TRUE(s.has_reference);
  EXPECT_EQ(s.rows.front().knob, "reference"); // the reference heads the table
  // Noise floor: sample standard deviation of {0.50, 0.52, 0.48} = 0.02 (exact up to round-off).
  EXPECT_EQ(s.seeds, 3);
  EXPECT_NEAR(s.noise_floor, 0.02, 1e-12);
  // Knob names and errors (|M - 0.50|, exact up to round-off).
  EXPECT_NEAR(row_find(s, "N_t", "250").error, 0.05, 1e-12);
  EXPECT_NEAR(row_find(s, "steps_per_contact", "10").error, 0.005, 1e-12);
  EXPECT_NEAR(row_find(s, "theta", "0.7").error, 0.01, 1e-12); // gravity: tree goes with theta
  EXPECT_NO_THROW(row_find(s, "theta", "0.5"));
  EXPECT_NEAR(row_find(s, "preset", "fast").error, 0.01, 1e-12);
  EXPECT_NO_THROW(row_find(s, "preset", "fast + x_max_frac=0.02"));
  EXPECT_NO_THROW(row_find(s, "several", "gravity_every=5, steps_per_contact=20"));
  // Cost without the pile phase; speed-up against the reference's 100 s.
  EXPECT_DOUBLE_EQ(row_find(s, "preset", "fast").cost_s, 10.0);
  EXPECT_DOUBLE_EQ(row_find(s, "preset", "fast").speedup, 10.0);
  // Pareto front: the reference (error 0), spc 10 (0.005 at 33 s), fast (0.01 at 10 s), fast + x 2%
  // (0.03 at 5 s) are not dominated; N_t 250 (0.05 at 30 s) is dominated by fast, "several" (0 at 200 s)
  // by the reference.
  EXPECT_TRUE(row_find(s, "reference", "").pareto);
  EXPECT_FALSE(row_find(s, "seed", "2").pareto); // the scatter is not a choice
  EXPECT_TRUE(row_find(s, "steps_per_contact", "10").pareto);
  EXPECT_TRUE(row_find(s, "preset", "fast").pareto);
  EXPECT_TRUE(row_find(s, "preset", "fast + x_max_frac=0.02").pareto);
  EXPECT_FALSE(row_find(s, "N_t", "250").pareto);
  EXPECT_FALSE(row_find(s, "several", "gravity_every=5, steps_per_contact=20").pareto);
  // Presets: fast measured alone (the x_max variant does not count), standard is the reference itself,
  // paper was not run.
  for (const auto& p : report.presets) {
    if (p.name == "fast") {
      EXPECT_EQ(p.scenes, 1);
      EXPECT_NEAR(p.max_error, 0.01, 1e-12);
      EXPECT_NEAR(p.max_bias, 0.01, 1e-12);
      EXPECT_TRUE(std::isnan(p.max_bias_stderr)); // one seed: no standard error
      EXPECT_DOUBLE_EQ(p.median_speedup, 10.0);
    } else if (p.name == "standard") {
      EXPECT_EQ(p.scenes, 1);
      EXPECT_EQ(p.max_error, 0.0);
    } else {
      EXPECT_EQ(p.scenes, 0) << p.name;
    }
  }
  EXPECT_TRUE(report.warnings.empty());
}

TEST(Accuracy, KnobRunsArePairedWithTheReferenceOfTheirSeedAndAveragedIntoABias) {
  const std::vector<AccuracyRun> runs = {
      run_make("ref1", "", 0.50, 100),
      run_make("ref2", "{seed: 2}", 0.60, 100),
      run_make("fast1", "{preset: fast}", 0.52, 10),
      run_make("fast2", "{preset: fast, seed: 2}", 0.63, 10),
      run_make("fast3", "{preset: fast, seed: 3}", 0.40, 10), // no seed-3 reference: against seed 1
  };
  const auto report = accuracy_compute(runs, scene_to_json(reference_params()));
  ASSERT_EQ(report.scenes.size(), 1u);
  const auto& s = report.scenes[0];
  // Seed rows are the noise (against the reference itself); fast with seed 2 against the seed-2 reference.
  EXPECT_NEAR(row_find(s, "seed", "2").error, 0.10, 1e-12);
  for (const auto& r : s.rows) {
    if (r.case_id == "fast2") {
      EXPECT_TRUE(r.paired);
      EXPECT_NEAR(r.error, 0.03, 1e-12);
    }
    if (r.case_id == "fast3") {
      EXPECT_FALSE(r.paired);
      EXPECT_NEAR(r.error, 0.10, 1e-12);
    }
  }
  // One group for fast: differences +0.02, +0.03, -0.10: bias -0.05/3, sample sd / sqrt(3).
  ASSERT_EQ(s.groups.size(), 1u);
  const auto& g = s.groups[0];
  EXPECT_EQ(g.knob, "preset");
  EXPECT_EQ(g.n, 3);
  EXPECT_NEAR(g.bias, -0.05 / 3, 1e-12);
  const double m = -0.05 / 3;
  const double sd =
      std::sqrt(((0.02 - m) * (0.02 - m) + (0.03 - m) * (0.03 - m) + (-0.10 - m) * (-0.10 - m)) / 2);
  EXPECT_NEAR(g.bias_stderr, sd / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(g.max_error, 0.10, 1e-12);
  EXPECT_DOUBLE_EQ(g.speedup, 10.0);
  for (const auto& p : report.presets)
    if (p.name == "fast") {
      EXPECT_EQ(p.runs, 3);
      EXPECT_NEAR(p.max_bias, 0.05 / 3, 1e-12);
    }
}

TEST(Accuracy, AGroupsSpeedUpIsAgainstTheReferenceRunsItWasComparedWith) {
  // The seed-2 reference cost twice seed 1's: fast with seed 2 is compared with it, fast with seed 3 (no
  // seed-3 reference) with seed 1. Group speed-up: (100 + 200 + 100) / (10 + 10 + 10), whatever the order
  // of the runs.
  std::vector<AccuracyRun> runs = {
      run_make("fast2", "{preset: fast, seed: 2}", 0.63, 10), run_make("ref2", "{seed: 2}", 0.60, 200),
      run_make("fast1", "{preset: fast}", 0.52, 10),          run_make("ref1", "", 0.50, 100),
      run_make("fast3", "{preset: fast, seed: 3}", 0.40, 10),
  };
  for (int order = 0; order < 2; ++order) {
    const auto report = accuracy_compute(runs, scene_to_json(reference_params()));
    ASSERT_EQ(report.scenes.size(), 1u);
    ASSERT_EQ(report.scenes[0].groups.size(), 1u);
    EXPECT_DOUBLE_EQ(report.scenes[0].groups[0].speedup, 400.0 / 30.0) << "order " << order;
    std::reverse(runs.begin(), runs.end());
  }
}

TEST(Accuracy, ScenesAreComparedOnlyWithTheirOwnReference) {
  const std::vector<AccuracyRun> runs = {
      run_make("a", "", 0.50, 100), run_make("b", "{P_spin_h: 3}", 0.30, 100),
      run_make("c", "{P_spin_h: 3, N_t: 250}", 0.35, 30),
      run_make("d", "{b: 0.7, v_imp_mps: 20, P_spin_h: 3, N_t: 250}", 0.90,
               30), // its reference has not finished
  };
  const auto report = accuracy_compute(runs, scene_to_json(reference_params()));
  ASSERT_EQ(report.scenes.size(), 2u);
  EXPECT_EQ(report.scenes[1].scene, "b=0 delta=90 P=3 v=9");
  EXPECT_NEAR(row_find(report.scenes[1], "N_t", "250").error, 0.05, 1e-12);
  EXPECT_EQ(report.scenes[0].seeds, 1);
  EXPECT_EQ(report.scenes[0].noise_floor, 0.0); // one run: no scatter measured, and the tables say so
  ASSERT_EQ(report.warnings.size(), 1u);
  EXPECT_NE(report.warnings[0].find("b=0.7 delta=90 P=3 v=20"), std::string::npos) << report.warnings[0];
  EXPECT_NE(accuracy_to_markdown(report).find("not measured"), std::string::npos);
}

TEST(Accuracy, CsvHasOneLinePerRunWithTheDocumentedHeader) {
  const auto report = accuracy_compute({run_make("ref", "", 0.5, 100), run_make("n", "{N_t: 250}", 0.4, 20)},
                                       scene_to_json(reference_params()));
  std::istringstream csv(accuracy_to_csv(report));
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("scene,knob,value,seed,case_id,M_LR_over_M_tot,reference_M_LR,paired,error,", 0), 0u)
      << header;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 2);
}

TEST(AccuracyCommand, ReadsTheCampaignDefaultsFromTheDatabaseAndWritesTableAndFigure) {
  const fs::path dir =
      fs::temp_directory_path() / ("rubble_test_accuracy_command_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string db = (dir / "a.sqlite").string();
  const auto c = sweep::campaign_parse("name: acc\ndefaults: {N_t: 50, preset: standard, gravity: direct}\n"
                                       "grid:\n  - {v_imp_mps: 9}\n  - {v_imp_mps: 9, N_t: [25, 100]}\n"
                                       "  - {v_imp_mps: 9, preset: fast}\n",
                                       "acc.yaml");
  ASSERT_EQ(c.cases.size(), 4u);
  {
    auto store = sweep::Store::open(db);
    store.campaign_cases_add(store.campaign_ensure(c.name, c.description), c.text, c.cases);
    const double M[] = {0.5, 0.4, 0.55, 0.52};
    for (std::size_t i = 0; i < c.cases.size(); ++i) {
      sweep::Store::Attempt a;
      a.case_id = c.cases[i].id;
      a.status = "ok";
      a.threads = 1;
      a.cpu_user_s = 10.0 * static_cast<double>(i + 1);
      const std::string result =
          json{{"outcome", {{"M_LR_over_M_tot", M[i]}}}, {"timing", {{"wall_s", 1.0}}}}.dump();
      store.attempt_record(a, "done", &result);
    }
  }
  AnalyzeOptions opt;
  opt.db = db;
  opt.campaign = "acc";
  opt.out = (dir / "out").string();
  opt.accuracy = true;
  std::ostringstream out, err;
  const int rc = accuracy_command_run(opt, out, err);
  EXPECT_EQ(rc, 0) << err.str();
  std::ifstream csv(dir / "out" / "accuracy.csv");
  std::string text((std::istreambuf_iterator<char>(csv)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find(",N_t,\"25\","), std::string::npos) << text;
  EXPECT_NE(text.find(",preset,\"fast\","), std::string::npos) << text;
  EXPECT_NE(text.find(",reference,\"\","), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(dir / "out" / "accuracy.md"));
  ASSERT_TRUE(fs::exists(dir / "out" / "accuracy.png"));
  EXPECT_GT(fs::file_size(dir / "out" / "accuracy.png"), 1000u);
  EXPECT_NE(out.str().find("fast"), std::string::npos);

  // Without --campaign, or a campaign the database does not hold: a clear error, nothing written.
  opt.campaign = "";
  std::ostringstream err2;
  EXPECT_EQ(accuracy_command_run(opt, out, err2), exit_bad_input);
  EXPECT_NE(err2.str().find("--accuracy needs --campaign"), std::string::npos) << err2.str();
  opt.campaign = "nope";
  std::ostringstream err3;
  EXPECT_EQ(accuracy_command_run(opt, out, err3), exit_bad_input);
  EXPECT_NE(err3.str().find("no campaign file for 'nope'"), std::string::npos) << err3.str();
  fs::remove_all(dir);
}

} // namespace
} // namespace rubble::analysis
