// The paired comparison (analysis/compare.hpp): pairing by (b, delta, P, v, replica), per-point differences,
// the paired bootstrap's intervals (the same replicas on both sides cancel the pile-to-pile scatter), and
// unpaired runs named rather than dropped.
#include "analysis/compare.hpp"
#include "synthetic.hpp"

#include <gtest/gtest.h>

using namespace rubble;
using namespace rubble::analysis;
using namespace rubble::analysis::test;

namespace {

const BodiesDerived& study_bodies() {
  static const auto d = bodies_derive(bodies_default());
  return d;
}

// 16 replicas, the measured N_t = 1000 scale (docs/measurements.md 7b): sd 0.01 per run, 0.03 per pile.
std::vector<sweep::OutcomeRow> side_a(std::uint64_t seed = 5) {
  std::mt19937_64 rng(seed);
  return replica_campaign(study_bodies(), 3.5, 0.3, 16, 0.01, rng, 0.03);
}

// The same targets, every run moved by `shift` plus its own noise of sd `sigma`.
std::vector<sweep::OutcomeRow> shifted(std::vector<sweep::OutcomeRow> rows, double shift, double sigma) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, sigma);
  for (auto& r : rows) r.M_LR_over_M_tot += shift + noise(rng);
  return rows;
}

bool inside(const Interval& i, double x) {
  return i.lo <= x && x <= i.hi;
}

} // namespace

TEST(Compare, IdenticalSidesDifferByNothing) {
  const auto a = side_a();
  const auto c = compare_compute(a, a, {300, 1});
  EXPECT_TRUE(c.unpaired.empty());
  ASSERT_EQ(c.points.size(), 10u); // 2 spins x 5 speeds
  for (const auto& p : c.points) {
    EXPECT_EQ(p.n_pairs, 16);
    EXPECT_EQ(p.d_mean, 0.0);
    EXPECT_EQ(p.sd, 0.0);
  }
  ASSERT_EQ(c.groups.size(), 2u);
  for (const auto& g : c.groups) {
    EXPECT_EQ(g.qstar_vline.d, 0.0);
    EXPECT_EQ(g.qstar_vline.d_ci95.lo, 0.0); // every resample draws the same runs on both sides
    EXPECT_EQ(g.qstar_vline.d_ci95.hi, 0.0);
  }
  EXPECT_EQ(c.K_vline.d, 0.0);
  EXPECT_EQ(c.K_vline.d_ci95.lo, 0.0);
  EXPECT_EQ(c.unit, "replicas (16 targets, each drawn with all its runs on both sides)");
}

TEST(Compare, PairingCancelsThePileScatter) {
  // B = A - 0.04 with its own run noise (sd 0.005): the pile offsets (sd 0.03) are shared, so the paired
  // interval on dQ* must be far narrower than either side's own interval, and it must hold the difference
  // that the noise-free model gives.
  const auto a = side_a();
  const auto b = shifted(a, -0.04, 0.005);
  const auto c = compare_compute(a, b, {1000, 2});
  for (const auto& p : c.points) {
    // Each point's mean difference: -0.04 within 4 of its standard errors (se ~ 0.005 * sqrt(2) / 4).
    EXPECT_NEAR(p.d_mean, -0.04, 4 * p.se) << p.v_imp_mps;
    EXPECT_LT(p.sd, 0.01); // the run noise of both sides, not the piles' 0.03
  }
  const auto groups_a = groups_from_outcomes(a);
  const auto single = bootstrap_compute(groups_a, study_bodies(), {1000, 2});
  // The noise-free difference: the generating curve's line fit, then the same curve moved by -0.04.
  const auto d = study_bodies();
  const auto clean = law_group(d, 0, 90, no_spin, 3.5, {0.8, 0.9, 1.0, 1.1, 1.2});
  std::vector<double> v, m, m_shifted;
  for (const auto& r : clean) {
    v.push_back(r.v_imp_mps);
    m.push_back(r.M_LR_over_M_tot);
    m_shifted.push_back(r.M_LR_over_M_tot - 0.04);
  }
  const double truth = qstar_vline_fit(v, m_shifted, d).value_J_kg - qstar_vline_fit(v, m, d).value_J_kg;
  ASSERT_EQ(c.groups.size(), 2u);
  const auto& no_spin_group = c.groups[1]; // no spin sorts last
  ASSERT_TRUE(std::isinf(no_spin_group.key.P_spin_h));
  const auto& ci = no_spin_group.qstar_vline.d_ci95;
  EXPECT_TRUE(inside(ci, truth)) << ci.lo << " " << ci.hi << " truth " << truth;
  EXPECT_LT(ci.hi, 0.0); // resolved: the interval excludes no change
  const double single_width = single.vline[1].hi - single.vline[1].lo;
  // The pile offsets dominate a side's interval (sd 0.03 against 0.01 per run); the pairs keep only the
  // run noise (sd ~0.011 per pair), so the paired interval is ~3x narrower (measured 5.8x with these seeds):
  // a factor 2 is a loose bound that an unpaired bootstrap (or unmatched replicas) fails.
  EXPECT_LT(ci.hi - ci.lo, 0.5 * single_width);
  // A uniform shift lowers both spins' Q* alike: K barely moves (the study's and the Coulomb law did this).
  EXPECT_TRUE(inside(c.K_vline.d_ci95, c.K_vline.d));
}

TEST(Compare, UnpairedRunsAreNamedNotDropped) {
  auto a = side_a();
  auto b = a;
  const auto dropped = b.back();
  b.pop_back();           // B lacks one run of A
  auto extra = a.front(); // and A has a run at a speed B never ran
  extra.v_imp_mps *= 1.5;
  extra.case_id = "extra-a";
  a.push_back(extra);
  const auto c = compare_compute(a, b, {200, 1});
  ASSERT_EQ(c.unpaired.size(), 2u);
  bool saw_dropped = false, saw_extra = false;
  for (const auto& u : c.unpaired) {
    EXPECT_EQ(u.side, 'a'); // both are A's runs without a partner
    saw_dropped |= u.row.v_imp_mps == dropped.v_imp_mps && u.row.replica == dropped.replica;
    saw_extra |= u.row.case_id == "extra-a";
  }
  EXPECT_TRUE(saw_dropped && saw_extra);
  ASSERT_FALSE(c.warnings.empty());
  EXPECT_NE(c.warnings.front().find("without a partner"), std::string::npos);
  int fifteen = 0;
  for (const auto& p : c.points) fifteen += p.n_pairs == 15;
  EXPECT_EQ(fifteen, 1);
  const auto j = compare_to_json(c, {}, {}, nlohmann::json::object());
  EXPECT_EQ(j["unpaired"].size(), 2u);
  EXPECT_TRUE(j["groups"][0]["dqstar_vline"].contains("ci95"));
  EXPECT_TRUE(j["dK_vline"]["ci95"].is_array());
}

TEST(Compare, WithoutReplicasTheSpeedsAreDrawnInPairs) {
  const auto& d = study_bodies();
  std::mt19937_64 rng(4);
  const auto a = law_group(d, 0, 90, no_spin, 3.5, {0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3}, 0.01, &rng);
  const auto b = shifted(a, -0.05, 0.01);
  const auto c = compare_compute(a, b, {500, 3});
  EXPECT_EQ(c.unit, "paired runs within each group (no replicas), the same draws on both sides");
  ASSERT_EQ(c.groups.size(), 1u);
  EXPECT_TRUE(std::isfinite(c.groups[0].qstar_vline.d_ci95.lo));
  EXPECT_LT(c.groups[0].qstar_vline.d, 0.0);
  EXPECT_TRUE(std::isnan(c.points[0].sd)); // one pair per point: no spread
}

TEST(Compare, NothingPairsIsAnError) {
  auto a = side_a();
  auto b = a;
  for (auto& r : b) r.replica += 100; // other targets
  EXPECT_THROW(compare_compute(a, b), std::invalid_argument);
}

TEST(Compare, PairsAcrossSimdTargetsAreSaidNotToBeOneTarget) {
  auto a = side_a(), b = shifted(side_a(), -0.02, 0.005);
  for (auto& r : a) r.simd_target = "AVX2";
  for (auto& r : b) r.simd_target = "AVX3";
  const auto c = compare_compute(a, b, {100, 1});
  const bool said = std::any_of(c.warnings.begin(), c.warnings.end(), [](const std::string& w) {
    return w.find("160 of 160 pairs ran on two SIMD targets (e.g. AVX2 against AVX3)") != std::string::npos;
  });
  EXPECT_TRUE(said) << ::testing::PrintToString(c.warnings);
  for (auto& r : b) r.simd_target = "AVX2";
  EXPECT_TRUE(compare_compute(a, b, {100, 1}).warnings.empty());
}
