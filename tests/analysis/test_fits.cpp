// Q* estimators and the spin law on synthetic campaigns with known answers.
#include "analysis/spin.hpp"
#include "analysis/summary.hpp"
#include "solver/core/stats.hpp"
#include "tests/analysis/synthetic.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <random>

namespace rubble::analysis {
namespace {

using test::law_group;
using test::no_spin;

const BodiesDerived bodies = bodies_derive(bodies_default());
// A threshold near the study's head-on one: Q_R at 8.5 m/s.
const double qstar0 = bodies_Q_R(bodies, 8.5);
// Narrow sampling around v*: the line estimator's curvature bias is var(v)/(2 v*^2) relative in v (see
// StudyGridLineBiasMatchesPrediction), 0.1% in v for these, well inside the 1% asked.
const std::vector<double> near_v_star{0.94, 0.98, 1.02, 1.06};

TEST(Bodies, StudyDefaultsAndDerivedQuantities) {
  const auto& b = bodies.bodies;
  // 4/3 pi (1000 m)^3 2000 kg/m^3 = 8.37758e12 kg; R_p = 1000 m * 0.1^(1/3) = 464.159 m.
  EXPECT_NEAR(b.M_t_kg, 8.37758e12, 1e7);
  EXPECT_NEAR(b.M_p_kg / b.M_t_kg, 0.1, 1e-15);
  EXPECT_NEAR(b.R_p_m, 464.1589, 1e-3);
  // R_C1 = (3 * 9.21534e12 / (4 pi 1000))^(1/3) = 1300.5 m; omega_crit = sqrt(G M_t / R_t^3) = 7.4775e-4
  // rad/s.
  EXPECT_NEAR(bodies.R_C1_m, 1300.5, 0.1);
  EXPECT_NEAR(bodies.omega_crit_rad_s, 7.4775e-4, 1e-7);
  // Q_R and its inverse are consistent to rounding.
  EXPECT_NEAR(bodies_v_for_Q_R(bodies, bodies_Q_R(bodies, 7.3)), 7.3, 1e-12);
}

TEST(Qstar, BothEstimatorsRecoverKnownThresholdWithoutNoise) {
  for (double q : {0.5 * qstar0, qstar0, 2.0 * qstar0}) {
    const auto rows = law_group(bodies, 0, 90, no_spin, q, near_v_star);
    const auto groups = groups_from_outcomes(rows);
    ASSERT_EQ(groups.size(), 1u);
    const auto fit = group_fit(groups[0], bodies);
    EXPECT_EQ(fit.n, 4u);
    // Asked: within 1%. The line's curvature bias here is 0.2% in Q* (see near_v_star).
    EXPECT_NEAR(fit.vline.value_J_kg / q, 1.0, 0.01);
    EXPECT_FALSE(fit.vline.extrapolated);
    // The law fit is exact for law data, up to rounding.
    EXPECT_NEAR(fit.law.value_J_kg / q, 1.0, 1e-12);
    EXPECT_NEAR(fit.law.max_residual, 0.0, 1e-14);
    EXPECT_TRUE(fit.law.warning.empty());
  }
}

TEST(Qstar, StudyGridLineBiasMatchesPrediction) {
  // On v = 6..11 m/s with v* = 8.5 (the mean), the least-squares line through f = 1 - c v^2 has slope -2 c
  // v_c and passes mean(f) = 1 - c (v_c^2 + var v) at v_c, so it crosses 0.5 at v_c - var(v) / (2 v_c): var =
  // 35/12 m^2/s^2, v*_line = 8.5 - 2.91667/17 = 8.32843 m/s. The study's estimator is ~4% low there.
  std::vector<sweep::OutcomeRow> rows;
  for (double v : {6.0, 7.0, 8.0, 9.0, 10.0, 11.0})
    rows.push_back(law_group(bodies, 0, 90, no_spin, qstar0, {v / 8.5})[0]);
  const auto fit = group_fit(groups_from_outcomes(rows)[0], bodies);
  EXPECT_NEAR(fit.vline.v_star_mps, 8.5 - (35.0 / 12.0) / 17.0, 1e-9);
  EXPECT_NEAR(fit.law.value_J_kg / qstar0, 1.0, 1e-12);
}

TEST(Qstar, UncertaintiesCoverTheTruthWithNoise) {
  // 400 seeded groups, 6 points within +-6% of v*, noise 0.01 in M_LR/M_tot. With 4 (line) and 5 (law)
  // residual degrees of freedom, |error| < 2 stderr has probability 0.88 and 0.90 (Student t); binomial sd
  // over 400 is 0.016, so the accepted band [0.80, 0.97] is ~5 sd wide each way and fails when the stderr is
  // off by ~25%.
  std::mt19937_64 rng(12345);
  int in_line = 0, in_law = 0;
  const int trials = 400;
  for (int t = 0; t < trials; ++t) {
    const auto rows =
        law_group(bodies, 0, 90, no_spin, qstar0, {0.94, 0.964, 0.988, 1.012, 1.036, 1.06}, 0.01, &rng);
    const auto fit = group_fit(groups_from_outcomes(rows)[0], bodies);
    ASSERT_TRUE(std::isfinite(fit.vline.std_error_J_kg));
    ASSERT_TRUE(std::isfinite(fit.law.std_error_J_kg));
    in_line += std::abs(fit.vline.value_J_kg - qstar0) < 2 * fit.vline.std_error_J_kg;
    in_law += std::abs(fit.law.value_J_kg - qstar0) < 2 * fit.law.std_error_J_kg;
  }
  EXPECT_GT(in_line, 0.80 * trials);
  EXPECT_LT(in_line, 0.97 * trials);
  EXPECT_GT(in_law, 0.80 * trials);
  EXPECT_LT(in_law, 0.97 * trials);
}

TEST(Qstar, DegenerateGroupsAreFlaggedNotSilent) {
  // One point: no line, the law pinned through the point, both flagged.
  auto one = group_fit(groups_from_outcomes(law_group(bodies, 0, 90, no_spin, qstar0, {1.1}))[0], bodies);
  EXPECT_FALSE(std::isfinite(one.vline.value_J_kg));
  EXPECT_TRUE(one.vline.extrapolated);
  EXPECT_FALSE(one.vline.warning.empty());
  EXPECT_NEAR(one.law.value_J_kg / qstar0, 1.0, 1e-12);
  EXPECT_TRUE(one.law.extrapolated);
  EXPECT_FALSE(std::isfinite(one.law.std_error_J_kg));
  // Never crossing 0.5 (all points above): a number, flagged extrapolated.
  auto above =
      group_fit(groups_from_outcomes(law_group(bodies, 0, 90, no_spin, qstar0, {0.3, 0.5, 0.7}))[0], bodies);
  EXPECT_TRUE(above.vline.extrapolated);
  EXPECT_TRUE(above.law.extrapolated);
  EXPECT_NE(above.law.warning.find("never cross"), std::string::npos);
  EXPECT_NEAR(above.law.value_J_kg / qstar0, 1.0, 1e-12);
  // Mass rising with speed: no Q*, a warning.
  auto rows = law_group(bodies, 0, 90, no_spin, qstar0, {0.9, 1.0, 1.1});
  std::swap(rows[0].M_LR_over_M_tot, rows[2].M_LR_over_M_tot);
  auto rising = group_fit(groups_from_outcomes(rows)[0], bodies);
  EXPECT_FALSE(std::isfinite(rising.vline.value_J_kg));
  EXPECT_FALSE(rising.vline.warning.empty());
  // The law too: through (0, 1) it always finds some 1/Q* > 0, but rising or flat points show no threshold
  // (its interval ran through zero, [-7.3, 7.7] J/kg, in the hostile review): no value, said so.
  EXPECT_FALSE(std::isfinite(rising.law.value_J_kg));
  EXPECT_NE(rising.law.warning.find("does not fall with v_imp"), std::string::npos) << rising.law.warning;
  auto flat_rows = law_group(bodies, 0, 90, no_spin, qstar0, {0.9, 1.0, 1.1});
  for (auto& r : flat_rows) r.M_LR_over_M_tot = 0.8;
  auto flat = group_fit(groups_from_outcomes(flat_rows)[0], bodies);
  EXPECT_FALSE(std::isfinite(flat.law.value_J_kg));
  // The points cross 0.5 but the noisy line does so below the slowest speed (the hostile review's AVX2-pile
  // group, 0.636, 0.145, 0.236, 0.164 at 5, 7, 9, 12 m/s: v* = 4.5 m/s): flagged extrapolated, said so.
  const QstarFit outside = qstar_vline_fit({5, 7, 9, 12}, {0.636, 0.145, 0.236, 0.164}, bodies);
  EXPECT_LT(outside.v_star_mps, 5.0);
  EXPECT_TRUE(outside.extrapolated);
  EXPECT_NE(outside.warning.find("outside the speeds run (5-12 m/s)"), std::string::npos) << outside.warning;
  // Two points: a value, no uncertainty, said so.
  auto two =
      group_fit(groups_from_outcomes(law_group(bodies, 0, 90, no_spin, qstar0, {0.9, 1.1}))[0], bodies);
  EXPECT_TRUE(std::isfinite(two.vline.value_J_kg));
  EXPECT_FALSE(std::isfinite(two.vline.std_error_J_kg));
  EXPECT_NE(two.vline.warning.find("no uncertainty"), std::string::npos);
}

// A head-on equatorial spin series with Q*(P) = Q0 (1 - K s(P)) plus the other b = 0 geometries.
std::vector<sweep::OutcomeRow> spin_campaign(double K, double sigma, std::mt19937_64* rng,
                                             const std::vector<double>& v_factors) {
  std::vector<sweep::OutcomeRow> rows;
  for (double P : {no_spin, 6.0, 4.5, 3.0}) {
    const double q = qstar0 * (1.0 - K * test::omega_ratio_sq(bodies, P));
    const auto g = law_group(bodies, 0, 90, P, q, v_factors, sigma, rng);
    rows.insert(rows.end(), g.begin(), g.end());
  }
  // A polar series with a different (unfitted) spin dependence: must not enter K.
  for (double P : {no_spin, 3.0}) {
    const auto g =
        law_group(bodies, 0, 0, P, qstar0 * (1.0 - 0.1 * test::omega_ratio_sq(bodies, P)), v_factors);
    rows.insert(rows.end(), g.begin(), g.end());
  }
  return rows;
}

TEST(Spin, KAndCstarRecoveredWithoutNoise) {
  const double K = 0.3814; // the study's value
  const auto s = summary_compute(spin_campaign(K, 0, nullptr, near_v_star));
  // Asked: within 2%. The line's curvature bias (0.2%, same factor in every group) cancels in the ratios.
  EXPECT_NEAR(s.spin.K_vline.value / K, 1.0, 0.02);
  EXPECT_NEAR(s.spin.K_law.value / K, 1.0, 1e-9); // exact for law data
  EXPECT_EQ(s.spin.K_law.n_groups, 3u);
  EXPECT_EQ(s.spin.points.size(), 4u); // 3 equatorial + 1 polar, the polar one not in the fit
  // c* = (5/3)(R_C1/R_t)(M_t/M_tot)/K = (5/3)(1.30050)(1/1.1)/0.3814 = 5.1663.
  EXPECT_NEAR(s.spin.cstar_law.value, 5.1663, 1e-3);
  EXPECT_NEAR(s.spin.cstar_law.std_error / s.spin.cstar_law.value, s.spin.K_law.std_error / K, 1e-12);
}

TEST(Spin, KFromExtrapolatedQstarIsFlagged) {
  // Every group's speeds above its threshold (all remnants below 0.5): each Q*_RD is extrapolated, and so is
  // the K made of them: flagged (`*` in summary.md and on the terminal, "extrapolated" in summary.json).
  const auto s = summary_compute(spin_campaign(0.3814, 0, nullptr, {1.3, 1.4, 1.5}));
  for (const auto* k : {&s.spin.K_vline, &s.spin.K_law}) {
    ASSERT_TRUE(std::isfinite(k->value));
    EXPECT_TRUE(k->from_extrapolated);
    EXPECT_NE(k->warning.find("from extrapolated Q*_RD"), std::string::npos) << k->warning;
  }
  const auto ok = summary_compute(spin_campaign(0.3814, 0, nullptr, near_v_star));
  EXPECT_FALSE(ok.spin.K_vline.from_extrapolated);
  EXPECT_FALSE(ok.spin.K_law.from_extrapolated);
}

TEST(Spin, KUncertaintyCoversTheTruthWithNoise) {
  // 200 seeded campaigns, noise 0.01. The stated stderr is the larger of residual (2 dof) and propagated; it
  // must cover the truth at 2 stderr at least 85% of the time, and stay informative (mean < 0.1 for K ~ 0.38,
  // i.e. the fit still says something).
  std::mt19937_64 rng(777);
  const double K = 0.3814;
  int covered = 0;
  double mean_err = 0;
  const int trials = 200;
  for (int t = 0; t < trials; ++t) {
    const auto s = summary_compute(spin_campaign(K, 0.01, &rng, {0.94, 0.964, 0.988, 1.012, 1.036, 1.06}));
    for (const auto* k : {&s.spin.K_law, &s.spin.K_vline}) {
      ASSERT_TRUE(std::isfinite(k->std_error));
      covered += std::abs(k->value - K) < 2 * k->std_error;
      mean_err += k->std_error / (2.0 * trials);
    }
  }
  EXPECT_GT(covered, 0.85 * 2 * trials);
  EXPECT_LT(mean_err, 0.1);
}

} // namespace
} // namespace rubble::analysis

TEST(Stats, StudentTAgainstClosedForms) {
  // dof 1 (Cauchy): t = tan(pi (p - 1/2)); dof 2: t = (2p - 1) / sqrt(2 p (1 - p)); large dof: the normal's
  // 1.959964. Boost.Math is exact to ~1e-15; 1e-12 leaves room for the closed forms' own rounding.
  for (double p : {0.9, 0.975, 0.995}) {
    EXPECT_NEAR(rubble::stats::t_quantile(p, 1), std::tan(M_PI * (p - 0.5)),
                1e-12 * rubble::stats::t_quantile(p, 1));
    EXPECT_NEAR(rubble::stats::t_quantile(p, 2), (2 * p - 1) / std::sqrt(2 * p * (1 - p)), 1e-12);
  }
  EXPECT_NEAR(rubble::stats::t_quantile(0.975, 100000), 1.959964, 1e-4);
  EXPECT_TRUE(std::isinf(rubble::stats::t_quantile(0.975, 0)));
}

TEST(Stats, WeightedLineFitAndItsCrossing) {
  // y = 2 - 0.5 x exactly: the fit returns it for any weights; a weight of 0 drops a point.
  const std::vector<double> x{1, 2, 3, 4}, y{1.5, 1.0, 0.5, 0.0};
  const auto f = rubble::stats::line_fit(x, y, {1, 2, 3, 4});
  EXPECT_NEAR(f.slope, -0.5, 1e-14);
  EXPECT_NEAR(f.intercept, 2.0, 1e-14);
  EXPECT_NEAR(f.crossing(0.5), 3.0, 1e-14);
  EXPECT_NEAR(f.rss, 0.0, 1e-28);
  EXPECT_NEAR(f.W, 10.0, 0);
  EXPECT_NEAR(f.x_mean, 3.0, 1e-14); // (1 + 4 + 9 + 16) / 10
  auto y2 = y;
  y2[0] = 99;
  const auto g = rubble::stats::line_fit(x, y2, {0, 1, 1, 1});
  EXPECT_NEAR(g.slope, -0.5, 1e-14);
  // The crossing's variance by hand for unit weights: s2 / b^2 (1/n + (x_c - x_mean)^2 / Sxx).
  const auto u = rubble::stats::line_fit(x, y);
  EXPECT_NEAR(u.crossing_variance(4.0, 0.01), 0.01 / 0.25 * (0.25 + 1.5 * 1.5 / 5.0), 1e-15);
  EXPECT_NEAR(u.intercept_variance(0.01), 0.01 * (0.25 + 2.5 * 2.5 / 5.0), 1e-15);
  EXPECT_FALSE(rubble::stats::line_fit({2, 2}, {1, 0}).has_slope());
}

namespace rubble::analysis {
namespace {

// Rows at the given speeds and remnant fractions (one group), as an import gives them.
std::vector<sweep::OutcomeRow> rows_at(double P, const std::vector<double>& v, const std::vector<double>& f) {
  std::vector<sweep::OutcomeRow> rows;
  for (std::size_t i = 0; i < v.size(); ++i) {
    sweep::OutcomeRow r;
    r.case_id = std::to_string(i);
    r.P_spin_h = P;
    r.v_imp_mps = v[i];
    r.M_LR_over_M_tot = f[i];
    r.bodies = bodies.bodies;
    rows.push_back(r);
  }
  return rows;
}

TEST(Spin, ASpinBeyondBreakUpIsLeftOutOfKAndSaidSo) {
  // P = 1 h is beyond break-up (P_crit = 2.33 h for the study's bodies): its ratio is listed, not fitted.
  auto rows = spin_campaign(0.3814, 0, nullptr, near_v_star);
  const double P_crit = 2 * M_PI / bodies.omega_crit_rad_s / 3600;
  ASSERT_GT(P_crit, 1.0);
  const auto fast = law_group(bodies, 0, 90, 1.0, 0.2 * qstar0, near_v_star);
  rows.insert(rows.end(), fast.begin(), fast.end());
  const auto s = summary_compute(rows);
  EXPECT_NEAR(s.spin.K_law.value, 0.3814, 1e-9); // as without the P = 1 h group (exact for law data)
  EXPECT_EQ(s.spin.K_law.n_groups, 3u);
  const auto it = std::find_if(s.spin.points.begin(), s.spin.points.end(),
                               [](const SpinPoint& p) { return p.key.P_spin_h == 1.0; });
  ASSERT_NE(it, s.spin.points.end());
  EXPECT_FALSE(it->in_K_fit);
  EXPECT_GT(it->omega_ratio_sq, 1.0);
  const bool said = std::any_of(s.warnings.begin(), s.warnings.end(), [](const std::string& w) {
    return w.find("beyond break-up") != std::string::npos && w.find("left out of K") != std::string::npos;
  });
  EXPECT_TRUE(said);
}

TEST(Spin, KFromAnExtrapolatedGroupQuotesTheGroupsReason) {
  // The hostile review's data: the spinning group's points cross 0.5, its line crosses at 4.5 m/s, outside
  // 5-12 m/s. The K warning must give that reason, not "the points never cross".
  auto rows = rows_at(no_spin, {5, 7, 9, 12}, {0.80, 0.53, 0.18, 0.07});
  const auto spin = rows_at(3, {5, 7, 9, 12}, {0.636, 0.145, 0.236, 0.164});
  rows.insert(rows.end(), spin.begin(), spin.end());
  const auto s = summary_compute(rows);
  EXPECT_TRUE(s.spin.K_vline.from_extrapolated);
  EXPECT_NE(s.spin.K_vline.warning.find("outside the speeds run"), std::string::npos)
      << s.spin.K_vline.warning;
  EXPECT_EQ(s.spin.K_vline.warning.find("never cross"), std::string::npos) << s.spin.K_vline.warning;
}

TEST(Qstar, AnIntervalMostResamplesCannotGiveIsWarnedAndFlagged) {
  // The hostile review's NW5 data (one run per speed, so runs are resampled in pairs): most resamples of the
  // spinning group give no crossing of the line. No interval, and the analysis says why and flags Q* and K.
  auto rows = rows_at(no_spin, {5, 7, 9, 12}, {0.781818, 0.472727, 0.163636, 0.072727});
  const auto spin = rows_at(3, {5, 7, 9, 12}, {0.636364, 0.272727, 0.218182, 0.163636});
  rows.insert(rows.end(), spin.begin(), spin.end());
  const auto s = summary_compute(rows);
  ASSERT_EQ(s.bootstrap.vline_finite.size(), 2u);
  ASSERT_EQ(s.groups[0].key.P_spin_h, 3.0); // spins by period, no spin last
  EXPECT_LT(s.bootstrap.vline_finite[0], kResolvedFraction);
  EXPECT_FALSE(std::isfinite(s.bootstrap.vline[0].lo));
  const bool said = std::any_of(s.warnings.begin(), s.warnings.end(), [](const std::string& w) {
    return w.find("P=3h, line: ") != std::string::npos &&
           w.find("of the bootstrap resamples give no Q*_RD") != std::string::npos;
  });
  EXPECT_TRUE(said) << ::testing::PrintToString(s.warnings);
  const auto md = summary_to_markdown(s);
  EXPECT_NE(md.find("or not resolved"), std::string::npos);
  const auto j = summary_to_json(s);
  EXPECT_FALSE(j["groups"][0]["qstar_vline"]["resolved"].get<bool>()) << j["groups"][0].dump();
  EXPECT_FALSE(j["spin"]["K_vline"]["resolved"].get<bool>());
  EXPECT_TRUE(j["groups"][1]["qstar_vline"]["resolved"].get<bool>());
  // The law's interval reaches Q* <= 0 and its K's is wider than 0-1: not resolved either (N4-W1).
  EXPECT_FALSE(j["groups"][0]["qstar_law"]["resolved"].get<bool>()) << j["groups"][0]["qstar_law"].dump();
  EXPECT_FALSE(j["spin"]["K_law"]["resolved"].get<bool>()) << j["spin"]["K_law"].dump();
  const auto t = summary_to_terminal(s); // the group's Q* in the table, and its K, are flagged too
  const auto row = t.find("\n     0     90      3 ");
  ASSERT_NE(row, std::string::npos) << t;
  EXPECT_NE(t.substr(row, t.find('\n', row + 1) - row).find(" *"), std::string::npos) << t;
  const auto k = t.find("K (line) = ");
  ASSERT_NE(k, std::string::npos) << t;
  EXPECT_NE(t.substr(k, t.find('\n', k) - k).find(" *"), std::string::npos) << t;
}

TEST(Summary, RunsOfTwoSimdTargetsAreSaidToBeTwoSetsOfPiles) {
  auto rows = spin_campaign(0.3814, 0, nullptr, near_v_star);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].simd_target = i % 3 ? "AVX3" : "AVX2";
  const auto s = summary_compute(rows);
  const bool said = std::any_of(s.warnings.begin(), s.warnings.end(), [](const std::string& w) {
    return w.find("ran on 2 SIMD targets") != std::string::npos;
  });
  EXPECT_TRUE(said) << ::testing::PrintToString(s.warnings);
  for (auto& r : rows) r.simd_target = "AVX3";
  const auto one = summary_compute(rows);
  EXPECT_TRUE(std::none_of(one.warnings.begin(), one.warnings.end(),
                           [](const std::string& w) { return w.find("SIMD") != std::string::npos; }));
}

} // namespace
} // namespace rubble::analysis
