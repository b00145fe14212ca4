// Replicas as the unit of scatter (docs/analysis.md, "Replicas and intervals"): per-point means and
// spreads, and bootstrap 95% intervals on Q*_RD per group, K and c*.
#pragma once

#include "analysis/groups.hpp"
#include "analysis/qstar.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace rubble::analysis {

// One grid point of a group: the runs at one speed (its replicas).
struct PointStats {
  double v_imp_mps = 0;
  int n = 0;
  double mean = not_a_number;
  double sd = not_a_number; // sample standard deviation; NaN for one run
};
// Points of a group by speed (equal to 1e-9 relative).
std::vector<PointStats> group_points(const Group& group);

struct Interval {
  double lo = not_a_number, hi = not_a_number;
};

struct BootstrapOptions {
  int resamples = 2000;
  std::uint64_t seed = 20140158; // fixed: the same outcomes give the same intervals
};

struct Bootstrap {
  int resamples = 0;
  std::uint64_t seed = 0;
  std::string unit;                 // what was resampled, in words
  std::vector<Interval> vline, law; // per group, the groups' order
  Interval K_vline, K_law, cstar_vline, cstar_law;
};

// Percentile intervals (2.5%, 97.5%) over resamples of the outcomes. At a point with n >= 2 runs its
// replicas are drawn with replacement, as mean + sqrt(n/(n-1)) (x - mean) so that the resampled mean's
// variance is the unbiased s^2/n (plain resampling of 4 replicas gives 3/4 of it). A group in which every
// point has one run is resampled by runs (pairs bootstrap); points with one run in a group that has
// replicas elsewhere are held fixed. An interval is null when fewer than 90% of the resamples give a value.
Bootstrap bootstrap_compute(const std::vector<Group>& groups, const BodiesDerived& bodies,
                            const BootstrapOptions& options = {});

// The p-quantile (0..1) of values, linear interpolation between order statistics; NaN when empty.
double quantile(std::vector<double> values, double p);

} // namespace rubble::analysis
