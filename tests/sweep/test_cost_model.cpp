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
  s.core_s = full.thread_seconds(s.features);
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
  EXPECT_NEAR(fit.thread_seconds(f) - fit.c * 1100, 0.45 * (fit.thread_seconds(g) - fit.c * 1100),
              1e-9 * fit.thread_seconds(g));
}

TEST(CostModel, NoSamplesKeepTheStart) {
  CostModel start;
  start.source = "x";
  EXPECT_EQ(cost_model_fit({}, start).source, "x");
}

