// Q*_RD (more precisely Q'*_RD, reduced-mass) of one group by the two estimators of METHOD 8.
#pragma once

#include "analysis/bodies.hpp"

#include <limits>
#include <string>
#include <vector>

namespace rubble::analysis {

inline constexpr double not_a_number = std::numeric_limits<double>::quiet_NaN();

// A 95% interval [lo, hi]; both NaN when there is none.
struct Interval {
  double lo = not_a_number, hi = not_a_number;
};

struct QstarFit {
  double value_J_kg = not_a_number;     // NaN when the estimator has no answer (see warning)
  double std_error_J_kg = not_a_number; // NaN when there are no residual degrees of freedom
  double max_residual = not_a_number;   // largest |M_LR/M_tot - fitted| over the group's points
  bool extrapolated = false;            // fewer than 2 points, or the points never cross 0.5
  std::string warning;                  // empty when the estimate is unremarkable
  // The study's estimator only: the fitted line M_LR/M_tot = intercept + slope v_imp and its 0.5 crossing.
  double intercept = not_a_number, slope_per_mps = not_a_number, v_star_mps = not_a_number;
};

// (a) The study's estimator: ordinary least squares of M_LR/M_tot on v_imp, v* where the line crosses 0.5,
// Q* = 0.5 mu v*^2 / M_tot. Standard error by the delta method from the regression's covariance
// (residual variance with n - 2 degrees of freedom): v* = mean(v) + (0.5 - mean(f)) / slope, and mean(f) and
// slope are uncorrelated, so var(v*) = s^2 / slope^2 (1/n + (v* - mean(v))^2 / Sxx).
QstarFit qstar_vline_fit(const std::vector<double>& v_imp_mps, const std::vector<double>& M_LR_over_M_tot,
                         const BodiesDerived& bodies);

// (b) Least squares of the universal law M_LR/M_tot = 1 - 0.5 Q_R / Q*: linear in x = 1/Q*, so closed form
// x = sum(y z) / sum(z^2) with y = 1 - M_LR/M_tot, z = 0.5 Q_R; var(x) = s^2 / sum(z^2) with s^2 the residual
// variance (n - 1 degrees of freedom); stderr(Q*) = stderr(x) / x^2.
QstarFit qstar_law_fit(const std::vector<double>& v_imp_mps, const std::vector<double>& M_LR_over_M_tot,
                       const BodiesDerived& bodies);

// The universal law's prediction M_LR/M_tot at Q_R for threshold Q*.
inline double universal_law(double Q_R, double qstar) {
  return 1.0 - 0.5 * Q_R / qstar;
}

} // namespace rubble::analysis

#include "analysis/groups.hpp"

namespace rubble::analysis {

// Both estimators on one group.
struct GroupFit {
  GroupKey key;
  std::size_t n = 0;
  QstarFit vline, law;
};
GroupFit group_fit(const Group& group, const BodiesDerived& bodies);

} // namespace rubble::analysis
