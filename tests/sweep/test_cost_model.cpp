// The cost model (sweep/cost_model.hpp): the fit recovers a known model, falls back to a scale when the runs
// cannot tell its terms apart, and predicts held-back real runs of this project (tests/sweep/data).
#include "sweep/cost_model.hpp"

#include <cmath>
#include <fstream>
#include <gtest/gtest.h>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace rubble::sweep;

namespace {

CostSample sample_of(const CostModel& m, double particles, double gravity_every, double steps, bool early,
                     double fraction) {
  CostSample s;
  s.features = {particles * steps, particles, gravity_every, early};
  s.steps_fraction = fraction;
  CostModel full = m;
  full.stop_fraction = fraction;
  s.core_s = full.formula_seconds(s.features);
  return s;
}

} // namespace

TEST(CostModel, FitRecoversAKnownModel) {
  CostModel truth;
  truth.a = 7e-9, truth.b = 2e-8, truth.c = 5e-4;
  std::vector<CostSample> samples;
  // Steps differ between runs (t_end / dt), else the per-particle term is a multiple of the per-step one.
  double steps = 1e5;
  for (const double n : {1100.0, 4400.0, 11000.0})
    for (const double g : {10.0, 50.0, 100.0}) {
      samples.push_back(sample_of(truth, n, g, steps, false, 1.0));
      steps *= 1.3;
    }
  const CostModel fit = cost_model_fit(samples, CostModel{});
  // Exact data: the least-squares solution is the truth up to rounding (QR on ~9 rows, condition ~1e4).
  EXPECT_NEAR(fit.a, truth.a, 1e-6 * truth.a);
  EXPECT_NEAR(fit.b, truth.b, 1e-6 * truth.b);
  EXPECT_NEAR(fit.c, truth.c, 1e-4 * truth.c);
  EXPECT_NE(fit.source.find("fitted to 9"), std::string::npos) << fit.source;
}

TEST(CostModel, CoefficientsStayNonNegative) {
  // Runs whose cost falls with N per particle-step would ask for a negative gravity term: it is dropped.
  std::vector<CostSample> samples;
  CostModel m;
  for (const double n : {1000.0, 4000.0, 16000.0})
    for (const double g : {10.0, 100.0}) {
      CostSample s = sample_of(m, n, g, 1e5, false, 1.0);
      s.core_s = 1e-8 * s.features.particle_steps * (1.0 + 1000.0 / n);
      samples.push_back(s);
    }
  const CostModel fit = cost_model_fit(samples, m);
  EXPECT_GE(fit.a, 0);
  EXPECT_GE(fit.b, 0);
  EXPECT_GE(fit.c, 0);
  EXPECT_GT(fit.a + fit.b, 0);
}

TEST(CostModel, FewSettingsScaleTheStartingShape) {
  // One setting cannot separate the terms: the start's shape, scaled by the measured factor (here 3x).
  const CostModel start;
  CostModel slow = start;
  slow.a *= 3, slow.b *= 3, slow.c *= 3;
  std::vector<CostSample> samples;
  for (int i = 0; i < 5; ++i) samples.push_back(sample_of(slow, 1100, 50, 6e5, false, 1.0));
  const CostModel fit = cost_model_fit(samples, start);
  EXPECT_NEAR(fit.a, slow.a, 1e-9 * slow.a);
  EXPECT_NEAR(fit.b, slow.b, 1e-9 * slow.b);
  EXPECT_NE(fit.source.find("scaled to 5"), std::string::npos) << fit.source;
}

TEST(CostModel, EarlyStoppedRunsSetTheStopFraction) {
  const CostModel m;
  std::vector<CostSample> samples;
  for (const double f : {0.3, 0.4, 0.5, 0.9}) samples.push_back(sample_of(m, 1100, 100, 6e5, true, f));
  samples.push_back(sample_of(m, 1100, 50, 6e5, false, 1.0)); // runs to t_end: not in the median
  const CostModel fit = cost_model_fit(samples, m);
  EXPECT_DOUBLE_EQ(fit.stop_fraction, 0.45); // median of 0.3, 0.4, 0.5, 0.9
  // A pending early-stop case is planned at that fraction of its particle-steps; one without at all of them.
  CostFeatures f{1e9, 1100, 100, true};
  CostFeatures g = f;
  g.early_stop = false;
  EXPECT_NEAR(fit.formula_seconds(f) - fit.c * 1100, 0.45 * (fit.formula_seconds(g) - fit.c * 1100),
              1e-9 * fit.formula_seconds(g));
}

TEST(CostModel, RunsLikeTheCaseCalibrateItBeyondTheFormula) {
  // Runs at N = 11000, gravity every 100, early stop: 3e-8 thread-s per particle-step taken, stop fractions
  // 0.4, 0.5, 0.6. A case like them is their median cost times its particle-steps times their median
  // fraction; a case unlike them (N = 1100, or no early stop) falls back to the formula.
  std::vector<CostSample> samples;
  for (const double f : {0.4, 0.5, 0.6}) {
    CostSample s;
    s.features = {1e10, 11000, 100, true};
    s.steps_fraction = f;
    s.threads = 2;
    const CostModel m;
    s.core_s = 3e-8 * 1e10 * f / m.speedup(2) * 2; // wall x threads of a 2-thread run
    samples.push_back(s);
  }
  const CostModel fit = cost_model_fit(samples, CostModel{});
  const CostFeatures like{2e10, 9000, 100, true};
  EXPECT_NEAR(fit.thread_seconds(like), 3e-8 * 2e10 * 0.5, 1e-9 * 3e-8 * 2e10);
  EXPECT_NEAR(fit.wall_seconds(like, 2), fit.thread_seconds(like) / fit.speedup(2), 1e-9);
  // Another N: the formula. The same N with other settings: their cost per particle-step with the formula's
  // gravity term moved to the case's gravity_every, at all of t_end without the early stop.
  const CostFeatures other_n{2e10, 1100, 100, true}, no_stop{2e10, 11000, 100, false},
      g50{2e10, 11000, 50, true};
  EXPECT_DOUBLE_EQ(fit.thread_seconds(other_n), fit.formula_seconds(other_n));
  EXPECT_NEAR(fit.thread_seconds(no_stop), 3e-8 * 2e10, 1e-9 * 3e-8 * 2e10);
  // Gravity every 50 steps instead of 100: the formula's gravity cost per particle-step once more.
  const double gravity_100 =
      fit.formula_seconds({2e10, 11000, 100, false}) - fit.formula_seconds({2e10, 11000, 1e300, false});
  EXPECT_NEAR(fit.thread_seconds(g50), (3e-8 * 2e10 + gravity_100) * 0.5, 1e-9 * 3e-8 * 2e10);
  EXPECT_EQ(fit.like_runs(like), 3u);
  EXPECT_EQ(fit.like_runs(g50), 0u);
}

TEST(CostModel, NoSamplesKeepTheStart) {
  CostModel start;
  start.source = "x";
  EXPECT_EQ(cost_model_fit({}, start).source, "x");
}

namespace {

struct FixtureRun {
  std::string source;
  CostSample sample;
};

// tests/sweep/data/cost_runs.csv: this project's runs (benchmarks/cost_runs.py wrote it; docs/sweep.md says
// which runs and where they were measured).
std::vector<FixtureRun> fixture_runs() {
  std::ifstream in(COST_RUNS);
  std::string line;
  std::getline(in, line); // header
  std::vector<FixtureRun> out;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    std::vector<std::string> c;
    while (std::getline(ss, cell, ',')) c.push_back(cell);
    if (c.size() != 8) continue;
    FixtureRun r;
    r.source = c[0];
    r.sample.features = {std::stod(c[2]), std::stod(c[1]), std::stod(c[3]), c[4] == "1"};
    r.sample.steps_fraction = std::stod(c[5]);
    r.sample.core_s = std::stod(c[6]);
    r.sample.threads = std::stoi(c[7]);
    out.push_back(r);
  }
  return out;
}

} // namespace

TEST(CostModel, ThePriorIsTheFitToThisProjectsRuns) {
  const auto runs = fixture_runs();
  ASSERT_GT(runs.size(), 100u) << COST_RUNS;
  std::vector<CostSample> all;
  for (const auto& r : runs) all.push_back(r.sample);
  const CostModel prior;
  const CostModel fit = cost_model_fit(all, prior);
  std::cout << fit.describe() << "\n";
  // The prior's constants are this fit, rounded to two digits (5% covers the rounding).
  EXPECT_NEAR(fit.a, prior.a, 0.05 * prior.a);
  EXPECT_NEAR(fit.b, prior.b, 0.05 * prior.b);
  EXPECT_NEAR(fit.c, prior.c, 0.05 * prior.c + 1e-6);
  EXPECT_NEAR(fit.stop_fraction, prior.stop_fraction, 0.05);
}

TEST(CostModel, HeldBackRunsArePredictedWithinTwentyPercent) {
  // Each run held back in turn, predicted by the model fitted to all the others from what is known before it
  // runs (planned particle-steps, N, gravity_every, early stop, threads).
  // - A campaign's total (the dry run's and the ETA's number): within 20% for each campaign of the fixture.
  // - A single run without the early stop: within 20% (the VM's speed drifts ~16% by itself).
  // - A single early-stopped run is not: its stop fraction scatters 0.26-0.70 with the outcome (and retired
  //   debris makes a disruptive run cheaper), so those are judged by their campaign's total only.
  const auto runs = fixture_runs();
  std::map<std::string, std::pair<double, double>> total; // predicted, measured
  std::map<std::string, int> count;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::vector<CostSample> rest;
    for (std::size_t j = 0; j < runs.size(); ++j)
      if (j != i) rest.push_back(runs[j].sample);
    const CostModel fit = cost_model_fit(rest, CostModel{});
    const auto& r = runs[i];
    const double predicted = fit.wall_seconds(r.sample.features, r.sample.threads);
    const double measured = r.sample.core_s / r.sample.threads;
    total[r.source].first += predicted;
    total[r.source].second += measured;
    ++count[r.source];
    // (whole runs with a like run among the others: the two `standard` runs with gravity every 50 steps)
    if (!r.sample.features.early_stop && r.source.rfind("whole-", 0) == 0 &&
        fit.like_runs(r.sample.features) > 0) {
      EXPECT_NEAR(predicted / measured, 1.0, 0.20)
          << r.source << ": " << predicted << " s against " << measured;
    }
  }
  for (const auto& [source, pm] : total) {
    std::cout << source << " (" << count[source] << " runs): predicted " << pm.first << " s, measured "
              << pm.second << " s, ratio " << pm.first / pm.second << "\n";
    if (count[source] >= 5) {
      EXPECT_NEAR(pm.first / pm.second, 1.0, 0.20) << source;
    }
  }
}
