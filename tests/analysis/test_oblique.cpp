// Oblique impacts: alpha_geom by hand, (alpha, A) fitted back from data rescaled with known values, the
// shape of the chi^2 surface (one minimum, not a valley), the replica-bootstrap intervals on (alpha, A) and
// their coverage, the degeneracy numbers, recipe 2 (per-group Q*), and the published-study block.
#include "analysis/summary.hpp"
#include "tests/analysis/synthetic.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <iostream>

namespace rubble::analysis {
namespace {

const BodiesDerived bodies = bodies_derive(bodies_default());
const double qstar0 = bodies_Q_R(bodies, 8.5);
const double K = 0.3814;

TEST(Oblique, AlphaGeomAgainstHandValues) {
  // R_t = 1000 m, R_p = 1000 * 0.1^(1/3) = 464.1589 m, R_t + R_p = 1464.1589 m, R_p^3 = 1e8 m^3.
  // b = 0.5: l = 0.5 * 1464.1589 = 732.0794; l^2 = 535940.3; 3 R_p - l = 1392.4767 - 732.0794 = 660.3973;
  //          alpha = 535940.3 * 660.3973 / 4e8 = 0.884834.
  // b = 0.7: l = 0.3 * 1464.1589 = 439.2477; l^2 = 192938.5; 3 R_p - l = 953.2290;
  //          alpha = 192938.5 * 953.2290 / 4e8 = 0.459787.
  // Hand arithmetic to 6 digits: tolerance 1e-5.
  EXPECT_NEAR(alpha_geom(0.5, bodies.bodies.R_t_m, bodies.bodies.R_p_m), 0.884834, 1e-5);
  EXPECT_NEAR(alpha_geom(0.7, bodies.bodies.R_t_m, bodies.bodies.R_p_m), 0.459787, 1e-5);
  // With the study's R_p ~ 500 m, b = 0.7: l = 450, alpha = 202500 * 1050 / 5e8 = 0.42525 (the paper says
  // 0.44).
  EXPECT_NEAR(alpha_geom(0.7, 1000, 500), 0.42525, 1e-12);
  // Grazing enough that the whole projectile overlaps: l >= 2 R_p.
  EXPECT_EQ(alpha_geom(0.1, 1000, 464), 1.0);
}

TEST(Oblique, KnownAlphaAndAFittedBack) {
  struct Case {
    double abs_b, alpha, A;
  };
  // The study's constrained values. For |b| = 0.5 the truth (0.85) lies below alpha_geom = 0.885: the free
  // fit must find it and the constrained one must sit on the bound.
  for (const auto& c : {Case{0.5, 0.85, 0.94}, Case{0.7, 0.745, 0.845}}) {
    const auto s = summary_compute(test::oblique_campaign(bodies, qstar0, K, c.abs_b, c.alpha, c.A));
    ASSERT_EQ(s.oblique.size(), 1u);
    const auto& o = s.oblique[0];
    EXPECT_EQ(o.n_points, 24u);
    EXPECT_TRUE(o.warnings.empty());
    // Asked: within 0.02. Noise-free data, so the refinement (resolution ~1e-7) lands on the truth.
    EXPECT_NEAR(o.free.alpha, c.alpha, 0.02);
    EXPECT_NEAR(o.free.A, c.A, 0.02);
    EXPECT_NEAR(o.free.alpha, c.alpha, 1e-4);
    EXPECT_NEAR(o.free.A, c.A, 1e-4);
    EXPECT_LT(o.free.chi2, 1e-12);
    if (c.alpha < o.alpha_geom) {
      EXPECT_NEAR(o.constrained.alpha, o.alpha_geom, 1e-12);
      EXPECT_GT(o.constrained.chi2, o.free.chi2);
    } else {
      EXPECT_NEAR(o.constrained.alpha, c.alpha, 1e-4);
    }
  }
}

TEST(Oblique, Chi2SurfaceHasOneMinimumAtTheTruth) {
  const double alpha = 0.745, A = 0.845;
  const auto s = summary_compute(test::oblique_campaign(bodies, qstar0, K, 0.7, alpha, A));
  const auto& map = s.oblique.at(0).map;
  const int n = static_cast<int>(map.axis.size());
  ASSERT_EQ(n, 100);
  const auto at = [&](int i, int j) { return map.chi2[static_cast<std::size_t>(i) * n + j]; };
  // Local minima on the grid: strictly below all (up to 8) neighbours.
  int minima = 0, i_min = -1, j_min = -1;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      bool lowest = true;
      for (int di = -1; di <= 1 && lowest; ++di)
        for (int dj = -1; dj <= 1; ++dj) {
          const int ii = i + di, jj = j + dj;
          if ((di || dj) && ii >= 0 && jj >= 0 && ii < n && jj < n && at(ii, jj) <= at(i, j)) lowest = false;
        }
      if (lowest) ++minima, i_min = i, j_min = j;
    }
  EXPECT_EQ(minima, 1);
  // Within one grid step (0.01) of the truth.
  EXPECT_NEAR(map.axis[i_min], alpha, 0.01);
  EXPECT_NEAR(map.axis[j_min], A, 0.01);
  // Not a valley: 0.05 away in each of 8 directions chi^2 rises above the minimum by a margin. A 0.05 shift
  // in A changes M^A_tot, hence every y, by ~5%, i.e. residuals ~0.02 over 24 points: chi^2 ~ 1e-2; a 0.05
  // shift in alpha changes Q^A_R by ~5%, x up to 1.6: again ~1e-2. The margin asked, 1e-3, is 10x below that.
  const double c_min = at(i_min, j_min);
  for (int di = -5; di <= 5; di += 5)
    for (int dj = -5; dj <= 5; dj += 5) {
      if (!di && !dj) continue;
      EXPECT_GT(at(i_min + di, j_min + dj), c_min + 1e-3) << "direction " << di << "," << dj;
    }
}

TEST(Oblique, MissingReferenceIsReportedNotSilent) {
  // Oblique groups only: nothing to compare against, every point left out with a warning, no numbers.
  auto rows = test::oblique_campaign(bodies, qstar0, K, 0.7, 0.745, 0.845);
  std::erase_if(rows, [](const auto& r) { return r.b == 0.0; });
  const auto s = summary_compute(rows);
  ASSERT_EQ(s.oblique.size(), 1u);
  EXPECT_EQ(s.oblique[0].n_points, 0u);
  EXPECT_FALSE(std::isfinite(s.oblique[0].free.alpha));
  EXPECT_FALSE(s.oblique[0].warnings.empty());
}

bool holds(const Interval& i, double x) {
  return i.lo <= x && x <= i.hi;
}

TEST(Oblique, IntervalsCoverTheTruthOverReplicaCampaigns) {
  // 200 seeded campaigns: head-on + b = +-0.7, no spin, 6 replicas (as in campaigns/studies/
  // oblique-intervals.yaml), noise 0.02 per run and 0.02 per replica (the pile scale measured at N_t = 300,
  // docs/measurements.md), truth (0.745, 0.845), interior to the box and above alpha_geom = 0.46 (so the
  // constrained fit is the free one). The replica bootstrap (200 resamples each; the head-on reference
  // refitted in every resample) must cover alpha and A in >= 85% of them (the brief's floor: the binomial sd
  // at 95% over 200 is 1.5%, and an expanded percentile interval from 6 clusters runs a few % below nominal,
  // 93% for Q* in test_bootstrap) and <= 99.5% (not uselessly wide). The profile interval, which ignores the
  // reference's uncertainty and the replicas' correlation, is reported for comparison only.
  const double alpha = 0.745, A = 0.845;
  const int n = 200;
  int a_in = 0, A_in = 0, both_in = 0, pa_in = 0, pA_in = 0, ca_in = 0;
  double width_alpha = 0, width_A = 0;
  for (int i = 0; i < n; ++i) {
    std::mt19937_64 rng(1000 + i);
    const auto s = summary_compute(
        test::oblique_replica_campaign(bodies, qstar0, 0.7, alpha, A, 6, 0.02, 0.02, rng), "x", {200, 11});
    ASSERT_EQ(s.oblique.size(), 1u);
    const auto& o = s.oblique[0];
    a_in += holds(o.free.alpha_ci95, alpha);
    A_in += holds(o.free.A_ci95, A);
    both_in += holds(o.free.alpha_ci95, alpha) && holds(o.free.A_ci95, A);
    ca_in += holds(o.constrained.alpha_ci95, alpha);
    pa_in += holds(o.free.alpha_profile95, alpha);
    pA_in += holds(o.free.A_profile95, A);
    width_alpha += o.free.alpha_ci95.hi - o.free.alpha_ci95.lo;
    width_A += o.free.A_ci95.hi - o.free.A_ci95.lo;
  }
  std::cout << "coverage over " << n << ": alpha " << a_in << ", A " << A_in << ", both " << both_in
            << ", constrained alpha " << ca_in << "; profile alpha " << pa_in << ", A " << pA_in
            << "; mean widths alpha " << width_alpha / n << ", A " << width_A / n << "\n";
  EXPECT_GE(a_in, 0.85 * n);
  EXPECT_LE(a_in, 0.995 * n);
  EXPECT_GE(A_in, 0.85 * n);
  EXPECT_LE(A_in, 0.995 * n);
  EXPECT_GE(ca_in, 0.85 * n);
}

TEST(Oblique, DegeneracyIsMeasured) {
  std::mt19937_64 rng(7);
  const auto s = summary_compute(
      test::oblique_replica_campaign(bodies, qstar0, 0.7, 0.745, 0.845, 6, 0.02, 0.02, rng), "x", {400, 3});
  const auto& o = s.oblique.at(0);
  // Every resample gives a free minimum.
  EXPECT_EQ(o.spread.n, 400);
  EXPECT_GE(o.spread.corr_alpha_A, -1.0);
  EXPECT_LE(o.spread.corr_alpha_A, 1.0);
  EXPECT_GE(o.spread.sd_major, o.spread.sd_minor);
  // sd_major^2 + sd_minor^2 = sd_alpha^2 + sd_A^2 (the trace).
  EXPECT_NEAR(o.spread.sd_major * o.spread.sd_major + o.spread.sd_minor * o.spread.sd_minor,
              o.spread.sd_alpha * o.spread.sd_alpha + o.spread.sd_A * o.spread.sd_A, 1e-12);
  // The valley holds the minimum (within a map cell) and is longer than wide.
  EXPECT_GT(o.valley.n_nodes, 0u);
  EXPECT_GE(o.valley.length, o.valley.width);
  EXPECT_LE(o.valley.alpha.lo, o.free.alpha + 0.01);
  EXPECT_GE(o.valley.alpha.hi, o.free.alpha - 0.01);
  EXPECT_NEAR(o.valley.s2, o.free.chi2 / (o.n_points - 2.0), 1e-15);
  // The profile interval holds the minimum.
  EXPECT_TRUE(holds(o.free.alpha_profile95, o.free.alpha));
  EXPECT_TRUE(holds(o.free.A_profile95, o.free.A));
}

TEST(Oblique, SpreadOfAKnownLine) {
  // Points on A = 0.5 + 2 alpha: corr 1, major slope 2, minor sd 0.
  const std::vector<double> a{0.1, 0.2, 0.3, 0.4}, A{0.7, 0.9, 1.1, 1.3};
  const auto sp = oblique_spread(a, A);
  EXPECT_NEAR(sp.corr_alpha_A, 1.0, 1e-12);
  EXPECT_NEAR(sp.major_slope_dA_dalpha, 2.0, 1e-12);
  EXPECT_NEAR(sp.sd_minor, 0.0, 1e-7);
}

// Recipe 2: head-on law Q* q0; the +0.5 group follows the law with 1.8 q0, the -0.5 group with 2.5 q0.
std::vector<sweep::OutcomeRow> per_group_campaign(int replicas, double sigma, std::mt19937_64* rng) {
  std::vector<sweep::OutcomeRow> rows;
  const std::vector<double> f{0.7, 0.85, 1.0, 1.15, 1.3};
  for (int k = 0; k < replicas; ++k)
    for (const auto& [b, q] :
         {std::pair{0.0, qstar0}, std::pair{0.5, 1.8 * qstar0}, std::pair{-0.5, 2.5 * qstar0}}) {
      auto g = test::law_group(bodies, b, 90, test::no_spin, q, f, sigma, rng);
      for (auto& r : g) r.replica = k;
      rows.insert(rows.end(), g.begin(), g.end());
    }
  return rows;
}

TEST(Oblique, PerGroupRecipeRecoversKnownQstar) {
  {
    // Noise-free: exact.
    const auto s = summary_compute(per_group_campaign(1, 0, nullptr));
    const auto& o = s.oblique.at(0);
    ASSERT_EQ(o.per_group.size(), 2u); // b = -0.5, +0.5 (groups sorted by b)
    for (const auto& q : o.per_group) {
      const double want = q.key.b > 0 ? 1.8 : 2.5;
      EXPECT_NEAR(q.qstar_law / (want * qstar0), 1.0, 1e-9) << q.key.b;
      EXPECT_NEAR(q.qstar_ref_law / qstar0, 1.0, 1e-9);
      EXPECT_NEAR(q.ratio_law, want, 1e-9);
    }
    EXPECT_NEAR(o.ratio_law_mean, std::sqrt(1.8 * 2.5), 1e-9);
    EXPECT_NEAR(o.per_group_rms_residual, 0.0, 1e-9);
  }
  {
    // 6 replicas, noise 0.02 per run: the own Q* within 5% and the intervals hold the truth.
    std::mt19937_64 rng(21);
    const auto s = summary_compute(per_group_campaign(6, 0.02, &rng), "x", {1000, 5});
    const auto& o = s.oblique.at(0);
    for (const auto& q : o.per_group) {
      const double want = q.key.b > 0 ? 1.8 : 2.5;
      EXPECT_NEAR(q.qstar_law / (want * qstar0), 1.0, 0.05) << q.key.b;
      EXPECT_TRUE(holds(q.qstar_law_ci95, want * qstar0)) << q.key.b;
      EXPECT_TRUE(holds(q.ratio_law_ci95, want)) << q.key.b;
      EXPECT_EQ(q.n_runs, 30u);
    }
    EXPECT_TRUE(holds(o.ratio_law_mean_ci95, std::sqrt(1.8 * 2.5)));
  }
}

TEST(Oblique, SummaryJsonCarriesIntervalsDegeneracyAndBothRecipes) {
  std::mt19937_64 rng(9);
  const auto s = summary_compute(
      test::oblique_replica_campaign(bodies, qstar0, 0.7, 0.745, 0.845, 6, 0.02, 0.02, rng), "x", {200, 1});
  const auto j = summary_to_json(s);
  ASSERT_EQ(j["oblique"].size(), 1u);
  const auto& o = j["oblique"][0];
  EXPECT_TRUE(o["recipe"].is_string());
  for (const char* fit : {"free", "constrained"})
    for (const char* p : {"alpha", "A"}) {
      const auto& ci = o[fit]["ci95"][p];
      ASSERT_TRUE(ci.is_array()) << fit << " " << p;
      EXPECT_LE(ci[0].get<double>(), o[fit][p].get<double>());
      EXPECT_GE(ci[1].get<double>(), o[fit][p].get<double>());
      EXPECT_TRUE(o[fit]["profile_ci95"][p].is_array());
    }
  EXPECT_TRUE(o["degeneracy"]["bootstrap_free"]["corr_alpha_A"].is_number());
  EXPECT_TRUE(o["degeneracy"]["chi2_valley"]["length"].is_number());
  EXPECT_TRUE(o["per_group_qstar"]["recipe"].is_string());
  EXPECT_EQ(o["per_group_qstar"]["groups"].size(), 2u);
  EXPECT_TRUE(o["per_group_qstar"]["groups"][0]["ratio_law"]["ci95"].is_array());
  EXPECT_FALSE(j.contains("published"));
  EXPECT_NE(summary_to_markdown(s).find("Recipe 2"), std::string::npos);
}

TEST(Published, BallouzCampaignsGetTheStudysNumbersBeside) {
  std::mt19937_64 rng(3);
  const auto rows = test::replica_campaign(bodies, qstar0, K, 4, 0.02, rng);
  const auto s = summary_compute(rows, "ballouz2014-lowres", {200, 1});
  const auto j = summary_to_json(s);
  ASSERT_TRUE(j.contains("published"));
  const auto& p = j["published"];
  EXPECT_EQ(p["K"]["published"], 0.3814);
  EXPECT_EQ(p["cstar"]["published"], 4.83);
  EXPECT_EQ(p["K"]["law"]["value"], j["spin"]["K_law"]["value"]);
  ASSERT_TRUE(p["K"]["law"]["ci95"].is_array());
  // The data were drawn with K = 0.3814: the interval holds it.
  EXPECT_TRUE(p["K"]["law"]["published_in_ci95"].get<bool>());
  EXPECT_EQ(p["qstar_per_group"].size(), j["groups"].size());
  EXPECT_EQ(p["oblique"].size(), 2u);
  EXPECT_TRUE(p["oblique"][0]["measured_constrained"].is_null()); // no oblique groups here
  EXPECT_NE(summary_to_markdown(s).find("The published study"), std::string::npos);
  EXPECT_FALSE(summary_to_json(summary_compute(rows, "quick", {50, 1})).contains("published"));
}

} // namespace
} // namespace rubble::analysis
