// Replicas as the unit of scatter (docs/analysis.md, "Replicas and intervals"): per-point means and
// spreads, and bootstrap 95% intervals on Q*_RD per group, K and c*.
#pragma once

#include "analysis/groups.hpp"
#include "analysis/oblique.hpp"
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
  // Q*_rot / Q*_norot per point of the spin fit (spin_fit of the groups' fits, its order): the ratio of the
  // same resample's two Q*, so their correlation (the same targets) is kept.
  std::vector<Interval> spin_ratio_vline, spin_ratio_law;
  // The fraction of resamples that gave a value (an interval needs 90%): per group, and for K. Below 0.9 the
  // value is not resolved by the data (summary_compute warns and flags it).
  std::vector<double> vline_finite, law_finite;
  double K_vline_finite = 1, K_law_finite = 1;
};

// The fraction of resamples an interval needs (interval_of).
constexpr double kResolvedFraction = 0.9;

// The fraction of finite values (1 for none: nothing was resampled).
double finite_fraction(const std::vector<double>& values);

// 95% intervals by resampling the units of scatter (Q*_RD per group, K, c*, and each spin point's ratio).
// With replicas (>= 2 replica indices among the rows) the unit is the replica: replica k is the same target
// (pile and orientation) at every speed and spin, so its runs are correlated (a strong pile is strong
// everywhere) and are drawn together: each resample draws R replica indices with replacement and takes every
// run of each (a cluster bootstrap, the spin and no-spin groups drawn jointly so K keeps the pairing). A run
// enters as mean + sqrt(m/(m-1)) (x - mean), m the replicas at its point, so that a resampled mean has the
// unbiased variance. Without replicas each group's runs are resampled (pairs bootstrap). The percentile
// interval (2.5%, 97.5%) is then widened about the estimate by t_(dof, 0.975)/1.96, dof = R - 1 (or runs -
// 2): from 4 replicas a percentile interval alone covers ~85%, not 95%. Null when fewer than 90% of the
// resamples give a value, or dof < 1.
//
// oblique (optional): the full-data oblique fits (oblique_fit_all of the same groups). Every resample then
// refits them too (oblique_fit_all, light), the head-on reference Q* refitted from the same resampled
// replicas, so its uncertainty and its correlation with the oblique points (the same targets) carry into
// (alpha, A); filled in: free and constrained alpha_ci95 / A_ci95 (widened like the rest, then clipped to the
// fit's box), spread (the free minima's correlation and principal axes), and recipe 2's per-group Q* and
// ratio intervals and ratio_law_mean_ci95.
Bootstrap bootstrap_compute(const std::vector<Group>& groups, const BodiesDerived& bodies,
                            const BootstrapOptions& options = {}, std::vector<ObliqueFit>* oblique = nullptr);

// One cluster resample of a group, as bootstrap_compute draws it: for each point (speed), the runs of each
// drawn replica index (in the draw's order, repeats included), each moved as mean + sqrt(m/(m-1)) (x - mean).
Group group_resample_replicas(const Group& group, const std::vector<int>& drawn_replicas);

// The percentile interval (2.5%, 97.5%) of the finite values; none when fewer than 90% of `resamples` are.
Interval interval_of(const std::vector<double>& values, int resamples);
// The interval widened about the estimate by `factor` (expansion(dof)); none when either end or the factor is
// not finite; unchanged when the estimate is not.
Interval expand(const Interval& interval, double estimate, double factor);

// t(dof, 0.975) / 1.96: the factor that widens a 95% interval from dof degrees of freedom (NaN for dof < 1).
double expansion(int dof);

// The p-quantile (0..1) of values, linear interpolation between order statistics; NaN when empty.
double quantile(std::vector<double> values, double p);

} // namespace rubble::analysis
