// One target's K (analysis/one_target.hpp): each replica fitted alone recovers its own K, the spread is the
// sample sd of those, and a campaign without replicas has none.
#include "analysis/one_target.hpp"
#include "analysis/summary.hpp"
#include "synthetic.hpp"

#include <gtest/gtest.h>

using namespace rubble;
using namespace rubble::analysis;
using namespace rubble::analysis::test;

namespace {

// Noise-free head-on campaign in which replica k has its own spin coefficient Ks[k] (same Q* without spin).
std::vector<sweep::OutcomeRow> campaign_with_target_K(const BodiesDerived& d, double q0,
                                                      const std::vector<double>& Ks) {
  std::vector<sweep::OutcomeRow> rows;
  for (std::size_t k = 0; k < Ks.size(); ++k)
    for (double P : {no_spin, 3.0}) {
      auto g = law_group(d, 0, 90, P, q0 * (1.0 - Ks[k] * omega_ratio_sq(d, P)), {0.9, 1.1});
      for (auto& r : g) r.replica = static_cast<int>(k);
      rows.insert(rows.end(), g.begin(), g.end());
    }
  return rows;
}

} // namespace

TEST(OneTarget, EachReplicaAloneRecoversItsOwnK) {
  const auto d = bodies_derive(bodies_default());
  const std::vector<double> Ks{0.2, 0.3, 0.4, 0.5};
  const auto o = one_target_K(summary_compute(campaign_with_target_K(d, 3.0, Ks), "x", {50, 1}).groups, d);
  ASSERT_EQ(o.targets.size(), Ks.size());
  for (std::size_t k = 0; k < Ks.size(); ++k) {
    EXPECT_EQ(o.targets[k].replica, static_cast<int>(k));
    // Noise-free points on the law: the law fit is exact (rounding only).
    EXPECT_NEAR(o.targets[k].K_law, Ks[k], 1e-9);
    // The line through two points of the law's parabola in v (0.9 and 1.1 v*) crosses 0.5 within ~1% of v*,
    // which moves K by a few 0.01: a loose check that it is that replica's K and not the pooled one.
    EXPECT_NEAR(o.targets[k].K_vline, Ks[k], 0.03);
  }
  EXPECT_NEAR(o.law.mean, 0.35, 1e-9);
  EXPECT_NEAR(o.law.sd, 0.129099445, 1e-6); // sample sd of 0.2, 0.3, 0.4, 0.5
  EXPECT_EQ(o.law.n, 4);
}

TEST(OneTarget, SummaryCarriesItAndNoReplicasGiveNone) {
  const auto d = bodies_derive(bodies_default());
  const auto s = summary_compute(campaign_with_target_K(d, 3.0, {0.3, 0.4, 0.5}), "x", {50, 1});
  const auto j = summary_to_json(s);
  EXPECT_EQ(j["spin"]["one_target"]["K_law"]["n"], 3);
  EXPECT_NEAR(j["spin"]["one_target"]["K_law"]["sd"].get<double>(), 0.1, 1e-9);
  EXPECT_EQ(j["spin"]["one_target"]["targets"].size(), 3u);
  EXPECT_NE(summary_to_markdown(s).find("One target's K"), std::string::npos);

  const auto single = summary_compute(campaign_with_target_K(d, 3.0, {0.4}), "x", {50, 1});
  EXPECT_TRUE(single.one_target.targets.empty());
  EXPECT_TRUE(summary_to_json(single)["spin"]["one_target"].is_null());
}

TEST(OneTarget, SpreadIsTheSampleSdOfFiniteValues) {
  const auto s = spread_of({1.0, not_a_number, 3.0});
  EXPECT_EQ(s.n, 2);
  EXPECT_DOUBLE_EQ(s.mean, 2.0);
  EXPECT_NEAR(s.sd, std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(std::isnan(spread_of({5.0}).sd));
}
