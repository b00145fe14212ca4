// Settings and the resolution ladder (analysis/ladder.hpp): outcomes split by the varying scene keys, the
// extrapolation value(N) = limit + slope N^(-1/3) against known answers, its coverage, and Q*_RD(N), K(N)
// from synthetic rungs.
#include "analysis/ladder.hpp"
#include "synthetic.hpp"

#include <gtest/gtest.h>

using namespace rubble;
using namespace rubble::analysis;
using namespace rubble::analysis::test;

namespace {

// A half-width h/1.96 = sigma interval about v.
Interval around(double v, double sigma) {
  return {v - 1.96 * sigma, v + 1.96 * sigma};
}

} // namespace

TEST(Settings, SplitByVaryingKeysInNumericOrder) {
  std::vector<sweep::OutcomeRow> rows(5);
  const char* ids[] = {"a", "b", "c", "d", "e"};
  for (int i = 0; i < 5; ++i) rows[i].case_id = ids[i];
  // As text "1000" < "250"; the ladder needs 250 first.
  const std::map<std::string, std::map<std::string, std::string>> keys{
      {"a", {{"N_t", "1000"}}}, {"b", {{"N_t", "250"}}}, {"c", {{"N_t", "1000"}}}, {"d", {{"N_t", "500"}}}};
  const auto s = settings_split(rows, keys);
  ASSERT_EQ(s.size(), 4u); // e has no scene keys: a setting of its own
  EXPECT_TRUE(s[0].keys.empty());
  EXPECT_EQ(setting_label(s[1]), "N_t=250");
  EXPECT_EQ(setting_label(s[2]), "N_t=500");
  EXPECT_EQ(setting_label(s[3]), "N_t=1000");
  EXPECT_EQ(s[3].rows.size(), 2u);
  EXPECT_EQ(setting_slug(s[3]), "N_t-1000");
  Setting odd{{{"mode", "\"a b/c\""}, {"eps_n", "0.5"}}, {}};
  EXPECT_EQ(setting_label(odd), "eps_n=0.5 mode=a b/c");
  EXPECT_EQ(setting_slug(odd), "eps_n-0.5_mode-a_b_c");
}

TEST(Ladder, ExtrapolationOfAnExactLineIsExact) {
  // value = 3 + 6 N^(-1/3): limit 3, slope 6, chi^2 0, whatever the (equal or unequal) intervals.
  const std::vector<double> N{250, 500, 1000, 2000};
  std::vector<double> v;
  for (double n : N) v.push_back(3 + 6 * std::pow(n, -1.0 / 3.0));
  const auto e = extrapolate_inverse_cbrt(
      N, v, {around(v[0], 0.3), around(v[1], 0.2), around(v[2], 0.1), around(v[3], 0.05)});
  EXPECT_NEAR(e.limit, 3, 1e-12);
  EXPECT_NEAR(e.slope, 6, 1e-11);
  EXPECT_NEAR(e.chi2, 0, 1e-20);
  EXPECT_EQ(e.dof, 2);
  EXPECT_EQ(e.n_rungs, 4u);
  EXPECT_TRUE(e.warning.empty());
}

TEST(Ladder, TwoRungsStandardErrorByHand) {
  // Equal sigma s at x1, x2: var(limit) = s^2 (x1^2 + x2^2) / (x1 - x2)^2 (the straight line through both).
  const double s = 0.1, x1 = std::pow(250.0, -1.0 / 3.0), x2 = std::pow(1000.0, -1.0 / 3.0);
  const auto e = extrapolate_inverse_cbrt({250, 1000}, {2.0, 2.5}, {around(2.0, s), around(2.5, s)});
  const double slope = (2.0 - 2.5) / (x1 - x2);
  EXPECT_NEAR(e.slope, slope, 1e-12);
  EXPECT_NEAR(e.limit, 2.0 - slope * x1, 1e-12);
  EXPECT_NEAR(e.stderr_limit, s * std::sqrt(x1 * x1 + x2 * x2) / std::abs(x1 - x2), 1e-12);
  EXPECT_NEAR(e.limit_ci.hi - e.limit, 1.96 * e.stderr_limit, 1e-12);
  EXPECT_EQ(e.dof, 0);
  EXPECT_FALSE(e.warning.empty()); // nothing tests the form
}

TEST(Ladder, RungsWithoutIntervalsAreLeftOutAndOneIsNotEnough) {
  const auto e = extrapolate_inverse_cbrt({250, 500}, {2.0, 2.2}, {around(2.0, 0.1), Interval{}});
  EXPECT_EQ(e.n_rungs, 1u);
  EXPECT_TRUE(std::isnan(e.limit));
  EXPECT_FALSE(e.warning.empty());
}

TEST(Ladder, ScatterBeyondTheIntervalsWidensTheLimitsInterval) {
  // Same rungs, the middle ones moved off the line by 3 sigma: chi^2/dof > 1, so the interval is scaled by
  // sqrt(chi^2/dof) and t(2) (never narrower than the known-sigma one).
  const std::vector<double> N{250, 500, 1000, 2000};
  std::vector<double> v, w;
  for (double n : N) v.push_back(3 + 6 * std::pow(n, -1.0 / 3.0));
  w = v;
  w[1] += 0.3;
  w[2] -= 0.3;
  const std::vector<Interval> ci{around(0, 0.1), around(0, 0.1), around(0, 0.1), around(0, 0.1)};
  const auto clean = extrapolate_inverse_cbrt(N, v, ci);
  const auto noisy = extrapolate_inverse_cbrt(N, w, ci);
  ASSERT_GT(noisy.chi2 / noisy.dof, 1);
  const double known = clean.stderr_limit; // the weights alone: same for both
  EXPECT_NEAR(noisy.stderr_limit, known * std::sqrt(noisy.chi2 / noisy.dof), 1e-12);
  // t(2, 0.975) in closed form: (2p - 1) / sqrt(2 p (1 - p)) = 4.3027
  const double t2 = 0.95 / std::sqrt(2 * 0.975 * 0.025);
  EXPECT_NEAR((noisy.limit_ci.hi - noisy.limit_ci.lo) / 2, t2 * noisy.stderr_limit, 1e-9);
}

TEST(Ladder, LimitIntervalCoversTheTruth) {
  // 2000 ladders of 4 rungs, Gaussian noise with the sigma each rung's interval states. With known sigmas
  // the plain interval covers exactly 95%; the Birge scaling (when chi^2/dof > 1, ~37% of the time with
  // 2 dof) only widens it, so coverage is in [0.95, ~0.98]. Binomial sd over 2000 trials is 0.5%: accept
  // [0.935, 0.99].
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  const std::vector<double> N{250, 500, 1000, 2000}, sigma{0.4, 0.3, 0.2, 0.2};
  int covered = 0;
  const int trials = 2000;
  for (int t = 0; t < trials; ++t) {
    std::vector<double> v;
    std::vector<Interval> ci;
    for (std::size_t i = 0; i < N.size(); ++i) {
      v.push_back(4 - 5 * std::pow(N[i], -1.0 / 3.0) + sigma[i] * normal(rng));
      ci.push_back(around(v.back(), sigma[i]));
    }
    const auto e = extrapolate_inverse_cbrt(N, v, ci);
    covered += e.limit_ci.lo <= 4 && 4 <= e.limit_ci.hi;
  }
  const double coverage = static_cast<double>(covered) / trials;
  EXPECT_GE(coverage, 0.935);
  EXPECT_LE(coverage, 0.99);
}

namespace {

// One rung: head-on no spin and P = 3 h, Q*_norot(N) = q_inf (1 - 2 N^(-1/3)), K(N) = 0.3 + 2 N^(-1/3),
// 4 replicas, per-run noise 0.01 and a per-replica offset of sd 0.01.
std::vector<sweep::OutcomeRow> rung_rows(const BodiesDerived& d, double N, std::mt19937_64& rng) {
  const double x = std::pow(N, -1.0 / 3.0);
  return replica_campaign(d, 4.0 * (1 - 2 * x), 0.3 + 2 * x, 4, 0.01, rng, 0.01);
}

} // namespace

TEST(Ladder, QstarAndKAgainstNFromSyntheticRungs) {
  const auto d = bodies_derive(bodies_default());
  std::mt19937_64 rng(5);
  std::vector<Summary> sums;
  const std::vector<double> N{1000, 250, 500, 2000}; // any order in, sorted out
  for (double n : N) sums.push_back(summary_compute(rung_rows(d, n, rng), "ladder", {400, 7}));
  std::vector<std::pair<double, const Summary*>> rungs;
  for (std::size_t i = 0; i < N.size(); ++i) rungs.push_back({N[i], &sums[i]});
  const auto L = ladder_compute(rungs);
  EXPECT_EQ(L.N_t, (std::vector<double>{250, 500, 1000, 2000}));
  // law and line for both spins, then K law and line.
  ASSERT_EQ(L.series.size(), 6u);
  EXPECT_EQ(L.series[0].quantity, "qstar_law");
  EXPECT_EQ(L.series[0].P_spin_h, 3.0);
  EXPECT_TRUE(std::isinf(L.series[1].P_spin_h));
  EXPECT_EQ(L.series[4].quantity, "K_law");
  // The rungs carry their summary's numbers (rung 250 is sums[1]; no spin is its second group).
  const auto& norot = L.series[1];
  EXPECT_EQ(norot.rungs[0].value, sums[1].fits[1].law.value_J_kg);
  EXPECT_EQ(norot.rungs[0].ci95.lo, sums[1].bootstrap.law[1].lo);
  EXPECT_EQ(norot.rungs[0].n_runs, 20u);
  EXPECT_NEAR(norot.rungs[1].rel_change, norot.rungs[1].value / norot.rungs[0].value - 1, 1e-12);
  // The limits: truth 4 J/kg and K = 0.3, within their 95% intervals (fixed seeds: deterministic), and the
  // intervals no wider than +-10% / +-0.15 (noise 0.01 per run on 20 runs per group and rung).
  EXPECT_LE(norot.fit.limit_ci.lo, 4.0);
  EXPECT_GE(norot.fit.limit_ci.hi, 4.0);
  EXPECT_LT(norot.fit.limit_ci.hi - norot.fit.limit_ci.lo, 0.8);
  EXPECT_LT(norot.fit.slope, 0); // Q* grows with N here
  const auto& K = L.series[4];
  EXPECT_EQ(K.rungs[2].value, sums[0].spin.K_law.value);
  EXPECT_EQ(K.rungs[2].n_runs, 40u);
  EXPECT_LE(K.fit.limit_ci.lo, 0.3);
  EXPECT_GE(K.fit.limit_ci.hi, 0.3);
  EXPECT_LT(K.fit.limit_ci.hi - K.fit.limit_ci.lo, 0.3);
  // Converged-from: the rungs that hold the limit, walking down from the largest.
  for (const auto& s : L.series) {
    if (std::isnan(s.converged_from_N_t)) {
      EXPECT_FALSE(s.rungs.back().holds_limit);
      continue;
    }
    for (const auto& r : s.rungs) {
      if (r.N_t >= s.converged_from_N_t) {
        EXPECT_TRUE(r.holds_limit);
      }
    }
  }
  // K = 0.3 + 2 N^(-1/3) is 0.62 at N = 250 against 0.3 in the limit: the smallest rung cannot hold it.
  EXPECT_FALSE(K.rungs[0].holds_limit);
  // A larger rung with no spin only (the study's budget case) has no K: it leaves K's fit and convergence as
  // they were, and Q* at P = 3 h has no value there.
  auto rows = rung_rows(d, 4000, rng);
  std::erase_if(rows, [](const sweep::OutcomeRow& r) { return !std::isinf(r.P_spin_h); });
  const auto extra = summary_compute(rows, "ladder", {400, 7});
  rungs.push_back({4000, &extra});
  const auto L2 = ladder_compute(rungs);
  ASSERT_EQ(L2.series.size(), 6u);
  EXPECT_TRUE(std::isnan(L2.series[0].rungs.back().value)); // Q* P = 3 h at N = 4000
  EXPECT_TRUE(std::isfinite(L2.series[1].rungs.back().value));
  EXPECT_EQ(L2.series[1].fit.n_rungs, 5u);
  EXPECT_EQ(L2.series[4].fit.n_rungs, 4u);
  EXPECT_EQ(L2.series[4].fit.limit, K.fit.limit);
  const double c1 = L2.series[4].converged_from_N_t, c0 = K.converged_from_N_t;
  EXPECT_TRUE(c1 == c0 || (std::isnan(c1) && std::isnan(c0))) << c1 << " vs " << c0;
  // Reports: JSON fields, the figure's CSV (4 rungs + 1 limit row per series).
  const auto j = ladder_to_json(L);
  EXPECT_EQ(j["rungs_N_t"].size(), 4u);
  EXPECT_EQ(j["qstar"].size(), 4u);
  EXPECT_EQ(j["K"].size(), 2u);
  EXPECT_TRUE(j["qstar"][1]["P_spin_h"].is_null()); // no spin
  EXPECT_EQ(j["qstar"][1]["points"][0]["ci95"][0].get<double>(), norot.rungs[0].ci95.lo);
  EXPECT_EQ(j["K"][0]["extrapolation"]["value"].get<double>(), K.fit.limit);
  // Each rung's one-target spread rides along with K (the rungs have replicas), not with Q*.
  EXPECT_GT(j["K"][0]["points"][0]["sd_one_target"].get<double>(), 0.0);
  EXPECT_FALSE(j["qstar"][0]["points"][0].contains("sd_one_target"));
  const auto csv = ladder_to_csv(L);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 6 * 5);
  EXPECT_NE(ladder_to_markdown(L).find("K, universal law"), std::string::npos);
}

TEST(Ladder, SettingsFormALadderWhenOnlyNtVariesOrNpKeepsItsFraction) {
  const auto setting = [](std::map<std::string, std::string> keys) { return Setting{std::move(keys), {}}; };
  EXPECT_TRUE(settings_form_ladder({setting({{"N_t", "500"}}), setting({{"N_t", "1000"}})}));
  // N_p = N_t / 10 written out (k-ladder-16), or -1 beside an explicit tenth: the same mass ratio.
  EXPECT_TRUE(settings_form_ladder(
      {setting({{"N_t", "500"}, {"N_p", "50"}}), setting({{"N_t", "4000"}, {"N_p", "400"}})}));
  EXPECT_TRUE(settings_form_ladder(
      {setting({{"N_t", "500"}, {"N_p", "-1"}}), setting({{"N_t", "2000"}, {"N_p", "200"}})}));
  // Another mass ratio, another key, or no N_t change: not a ladder.
  EXPECT_FALSE(settings_form_ladder(
      {setting({{"N_t", "500"}, {"N_p", "50"}}), setting({{"N_t", "1000"}, {"N_p", "200"}})}));
  EXPECT_FALSE(settings_form_ladder(
      {setting({{"N_t", "500"}, {"eps_n", "0.5"}}), setting({{"N_t", "1000"}, {"eps_n", "0.8"}})}));
  EXPECT_FALSE(settings_form_ladder({setting({{"eps_n", "0.5"}}), setting({{"eps_n", "0.8"}})}));
}
