// The adaptive Q* search's step (sweep/search.hpp) on synthetic outcomes: no solver, no database.
#include "sweep/search.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <random>

using namespace rubble;
using namespace rubble::sweep;

namespace {

// The universal law in speed: M_LR/M_tot = 1 - 0.5 (v / v_half)^2 crosses 0.5 at v_half... scaled so that
// it crosses the target 0.5 at v_star: f = 1 - 0.5 (v / v_star)^2.
double law(double v, double v_star) {
  return 1.0 - 0.5 * (v / v_star) * (v / v_star);
}

struct Run {
  SearchState last;
  std::vector<SearchObservation> obs;
  int rounds = 0;
};

// Drives the search to its end, answering every proposal at once: f(v) + Gaussian noise of sigma per run,
// plus, when pile_sigma > 0, a shift per replica drawn once (a pile stronger or weaker at every speed).
// Every refining proposal is checked to keep its distance from the v* it was made at.
Run search_drive(const SearchSpec& spec, int replicas, double v_star, double sigma, std::uint64_t seed,
                 double pile_sigma = 0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> shift(replicas, 0.0);
  if (pile_sigma > 0)
    for (double& s : shift) s = pile_sigma * noise(rng);
  Run r;
  for (; r.rounds < 100; ++r.rounds) {
    r.last = search_step(spec, replicas, r.obs, 1.0);
    if (r.last.next_speeds.empty()) break;
    if (r.last.phase == "refining")
      for (double v : r.last.next_speeds) {
        // 4% from v*, less the 1 mm/s rounding and its nudges off existing speeds; or a range end
        const bool at_end = v <= r.last.points.front().v_imp_mps || v >= r.last.points.back().v_imp_mps;
        EXPECT_TRUE(at_end || std::abs(v / r.last.v_star_mps - 1) >= 0.039) << v << " " << r.last.v_star_mps;
      }
    for (double v : r.last.next_speeds)
      for (int k = 0; k < replicas; ++k)
        r.obs.push_back({v, k, true, law(v, v_star) + shift[k] + sigma * noise(rng)});
  }
  return r;
}

// n seeded searches (seeds seed0, seed0 + 1, ...): how many converged and how many stated 95% half-widths
// cover the true Q* = v_star^2; each must end within its budget with a finite estimate.
struct Coverage {
  int converged = 0, covered = 0;
};
Coverage searches_cover(const SearchSpec& spec, int replicas, double v_star, double sigma, double pile_sigma,
                        std::uint64_t seed0, int n) {
  Coverage c;
  for (int i = 0; i < n; ++i) {
    const auto r = search_drive(spec, replicas, v_star, sigma, seed0 + i, pile_sigma);
    EXPECT_LE(r.last.runs, spec.max_runs);
    EXPECT_TRUE(std::isfinite(r.last.qstar_J_kg)) << i;
    c.converged += r.last.phase == "converged";
    c.covered += std::abs(r.last.qstar_J_kg - v_star * v_star) <= r.last.rel_halfwidth * r.last.qstar_J_kg;
  }
  return c;
}

} // namespace

TEST(Search, StartsWithTheRangeEndsAndMiddle) {
  const SearchSpec spec{0.5, 4, 16, 0.03, 24};
  const auto s = search_step(spec, 2, {}, 1.0);
  EXPECT_EQ(s.phase, "start");
  EXPECT_EQ(s.next_speeds, (std::vector<double>{4, 10, 16}));
}

TEST(Search, WaitsForUnfinishedCasesAndNeverRepeatsASpeed) {
  const SearchSpec spec{0.5, 4, 16, 0.03, 24};
  std::vector<SearchObservation> obs{{4, 0, true, 0.9}, {10, 0, true, 0.4}, {16, 0, false, NAN}};
  EXPECT_EQ(search_step(spec, 1, obs, 1.0).phase, "waiting");
  EXPECT_TRUE(search_step(spec, 1, obs, 1.0).next_speeds.empty());
  obs[2] = {16, 0, true, 0.1};
  const auto s = search_step(spec, 1, obs, 1.0);
  ASSERT_EQ(s.next_speeds.size(), 1u);
  EXPECT_GT(s.next_speeds[0], 4);
  EXPECT_LT(s.next_speeds[0], 10); // inside the bracket [4, 10]
  EXPECT_DOUBLE_EQ(s.bracket_lo_mps, 4);
  EXPECT_DOUBLE_EQ(s.bracket_hi_mps, 10);
  // The same finished results give the same proposal (resume, --dry-run and MPI rely on it).
  EXPECT_EQ(search_step(spec, 1, obs, 1.0).next_speeds, s.next_speeds);
}

TEST(Search, ExtendsTheRangeWhenTheTargetIsNotBracketed) {
  const SearchSpec spec{0.5, 4, 8, 0.03, 24};
  const std::vector<SearchObservation> high{{4, 0, true, 0.95}, {6, 0, true, 0.9}, {8, 0, true, 0.8}};
  const auto up = search_step(spec, 1, high, 1.0);
  EXPECT_EQ(up.phase, "bracketing");
  EXPECT_EQ(up.next_speeds, (std::vector<double>{10}));
  const std::vector<SearchObservation> low{{4, 0, true, 0.3}, {6, 0, true, 0.2}, {8, 0, true, 0.1}};
  EXPECT_EQ(search_step(spec, 1, low, 1.0).next_speeds, (std::vector<double>{3.2}));
  // A slower speed that was refused (its run ends before first contact) is not nudged and retried: the walk
  // stops on that side (it burnt its budget on 3.202, 3.204, ...).
  std::vector<SearchObservation> refused = low;
  refused.push_back({3.2, 0, true, std::nan("")}); // failed for good
  const auto stop = search_step(spec, 1, refused, 1.0);
  EXPECT_EQ(stop.phase, "refused_below");
  EXPECT_TRUE(stop.next_speeds.empty());
}

TEST(Search, TheWalkBelowTheRangeStopsAtTheSlowestSpeedThatCollides) {
  // issue 26, W1: with the scene's floor known (scene_slowest_speed), the walk goes down to it, not below,
  // and ends there with phase at_floor instead of running a case that would be refused.
  SearchSpec spec{0.5, 4, 8, 0.03, 24};
  spec.v_floor_mps = 3.5;
  const std::vector<SearchObservation> low{{4, 0, true, 0.3}, {6, 0, true, 0.2}, {8, 0, true, 0.1}};
  // 3% above the nominal floor (kFloorMargin: built piles' radii differ), not 3.2
  EXPECT_EQ(search_step(spec, 1, low, 1.0).next_speeds, (std::vector<double>{3.605}));
  auto at = low;
  at.push_back({3.605, 0, true, 0.4});
  const auto stop = search_step(spec, 1, at, 1.0);
  EXPECT_EQ(stop.phase, "at_floor");
  EXPECT_TRUE(stop.next_speeds.empty());
}

TEST(Search, ARangeBelowTheSlowestSpeedThatCollidesIsRefusedAtParse) {
  // 0.5 m/s is below the mutual escape speed (0.92 m/s for these bodies), and with t_end_tdyn 0.3 nothing
  // under ~4.7 m/s touches in time: the campaign is refused, naming the floor and why.
  const std::string text = "name: s\ndefaults: {N_t: 50, N_p: 5, t_end_tdyn: 0.3}\ngrid:\n  - b: 0\n"
                           "    search: {v_imp_mps: [0.5, 16], max_runs: 10}\n";
  try {
    campaign_parse(text, "s.yaml");
    FAIL() << "accepted";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("s.yaml:4: key 'search.v_imp_mps': the range's lower end 0.5 m/s is below 4.8"),
              std::string::npos)
        << m;
    EXPECT_NE(m.find("Set t_end_tdyn >="), std::string::npos) << m;
  }
  const auto c = campaign_parse("name: s\ndefaults: {N_t: 50, N_p: 5, t_end_tdyn: 0.3}\ngrid:\n  - b: 0\n"
                                "    search: {v_imp_mps: [5, 16], max_runs: 10}\n",
                                "s.yaml");
  ASSERT_EQ(c.searches.size(), 1u);
  // At the nominal floor itself: refused too (the walk's 3% margin applies to the range, round 6 N4-W2).
  EXPECT_THROW(campaign_parse("name: s\ndefaults: {N_t: 50, N_p: 5, t_end_tdyn: 0.3}\ngrid:\n  - b: 0\n"
                              "    search: {v_imp_mps: [4.7, 16], max_runs: 10}\n",
                              "s.yaml"),
               ConfigError);
  // The block is checked at its range's lower end, not the default 9 m/s it never runs (N3-W2: from 10 R_t
  // 9 m/s would not touch in time; 20 m/s does).
  EXPECT_NO_THROW(
      campaign_parse("name: s\ndefaults: {N_t: 50, N_p: 5, t_end_tdyn: 0.3, start_distance_Rt: 10}\n"
                     "grid:\n  - b: 0\n    search: {v_imp_mps: [20, 30], max_runs: 6}\n",
                     "s.yaml"));
  EXPECT_GT(c.searches[0].spec.v_floor_mps, 4.6);
  EXPECT_LT(c.searches[0].spec.v_floor_mps, 5.0);
}

TEST(Search, ExactLawConvergesOnTheThresholdAtOnce) {
  // Linear in v^2 is the law's form: once bracketed with 3 noise-free speeds the crossing is exact.
  const SearchSpec spec{0.5, 4, 16, 0.03, 24};
  const auto r = search_drive(spec, 1, 8.3, 0.0, 1);
  EXPECT_EQ(r.last.phase, "converged");
  EXPECT_NEAR(r.last.v_star_mps, 8.3, 1e-9);
  EXPECT_NEAR(r.last.qstar_J_kg, 8.3 * 8.3, 1e-7); // q_per_v2 = 1 here
}

TEST(Search, NoisySearchesStopWithinBudgetAndTheirIntervalsCoverTheTruth) {
  // Noise 0.03 per run (the pile-to-pile scatter at N_t = 500, docs/accuracy.md), 4 replicas, budget 40.
  // Over 200 seeded searches: the stated 95% half-width must cover the true Q* in >= 85% (t intervals from
  // a handful of degrees of freedom, and a stopping rule that looks at them, cover a little less than
  // nominal; below 85% would be a broken interval) and each search ends within its budget.
  const int n = 200;
  const Coverage c = searches_cover({0.5, 4, 16, 0.05, 40}, 4, 8.3, 0.03, 0.0, 1000, n);
  EXPECT_GE(c.covered, 0.85 * n) << c.covered;
  EXPECT_GE(c.converged, 0.5 * n) << c.converged; // 5% in 40 runs at this noise: most searches get there
}

TEST(Search, StopsAtTheBudget) {
  const SearchSpec spec{0.5, 4, 16, 1e-6, 6}; // an unreachable tolerance
  const auto r = search_drive(spec, 1, 8.3, 0.03, 5);
  EXPECT_EQ(r.last.phase, "budget");
  EXPECT_EQ(r.last.runs, 6);
}

TEST(Search, CorrelatedReplicasCountAsReplicasNotRuns) {
  // Each replica (pile) is offset by the same amount at every speed, as measured (docs/measurements.md):
  // 4 speeds x 4 replicas are 4 independent samples, not 16. The replica rule must widen the half-width
  // well beyond what the same runs give when read as independent (replicas = 1): the pooled estimate divides
  // by 16 runs with 12 dof, the replicas' crossings by 4 with t(3) = 3.18, about 2.9 times wider here.
  const SearchSpec spec{0.5, 4, 16, 0.03, 100};
  const double offsets[] = {-0.05, -0.02, 0.02, 0.05};
  std::vector<SearchObservation> obs;
  for (double v : {7.6, 8.0, 8.4, 8.8})
    for (int k = 0; k < 4; ++k) obs.push_back({v, k, true, law(v, 8.3) + offsets[k]});
  const auto paired = search_step(spec, 4, obs, 1.0);
  const auto independent = search_step(spec, 1, obs, 1.0);
  ASSERT_TRUE(std::isfinite(independent.rel_halfwidth));
  EXPECT_GT(paired.rel_halfwidth, 2.0 * independent.rel_halfwidth);
  EXPECT_NEAR(paired.v_star_mps, independent.v_star_mps, 1e-12); // the estimate itself is the same
}

TEST(Search, PileShiftsAreMeasuredWithOneSharedSlope) {
  // The measured noise structure at N_t = 400 (docs/measurements.md, section 2): piles shifted by sd ~0.04
  // at every speed, runs scattered by ~0.015 around their pile. 16 replicas, budget 160. The pile floor of
  // the half-width is t(15) sd_z / sqrt(16), ~4% here, below the 6% asked: most searches must converge
  // (197 of 200 do), the stated 95% intervals must still cover the true Q* in >= 85% of them (187 do;
  // below 85% would be a broken interval), and every refining speed keeps 4% from v* (search_drive).
  const int n = 200;
  const Coverage c = searches_cover({0.5, 6, 12, 0.06, 160}, 16, 9.2, 0.015, 0.04, 5000, n);
  EXPECT_GE(c.covered, 0.85 * n) << c.covered;
  EXPECT_GE(c.converged, 0.8 * n) << c.converged;
}

TEST(Search, AReplicaWhoseRunsAllFailedDropsOut) {
  // Replica 3 failed at every speed (finished, no value): the crossings come from the other three, so the
  // half-width is finite and is that of the same runs without replica 3 at all (R = 3 either way).
  const SearchSpec spec{0.5, 4, 16, 0.03, 100};
  const double offsets[] = {-0.03, 0.0, 0.03};
  std::vector<SearchObservation> with_failed, without;
  for (double v : {7.6, 8.0, 8.4, 8.8}) {
    for (int k = 0; k < 3; ++k) {
      const SearchObservation o{v, k, true, law(v, 8.3) + offsets[k] + 0.004 * (v - 8.2)};
      with_failed.push_back(o);
      without.push_back(o);
    }
    with_failed.push_back({v, 3, true, NAN});
  }
  const auto s = search_step(spec, 4, with_failed, 1.0);
  ASSERT_TRUE(std::isfinite(s.rel_halfwidth));
  EXPECT_DOUBLE_EQ(s.rel_halfwidth, search_step(spec, 3, without, 1.0).rel_halfwidth);
}
