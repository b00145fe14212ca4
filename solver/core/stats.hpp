// The small statistics the search, the analysis and the resolution ladder share: a weighted straight-line fit
// with what its uncertainties need, and Student's t quantile (Boost.Math). Header only: the analysis core
// uses it without linking the solver.
#pragma once

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace rubble::stats {

// y = intercept + slope x by weighted least squares (weights w, all 1 when w is empty). The sums are about
// the weighted means, so that the mean and the slope are uncorrelated: var(slope) = s2 / Sxx and var(a + b
// x_mean) = s2 / W for noise variance s2 per unit weight (1 for weights 1/sigma^2).
struct LineFit {
  std::size_t n = 0;
  double W = 0;                  // sum of the weights
  double x_mean = 0, y_mean = 0; // weighted means
  double Sxx = 0, Sxy = 0;       // weighted sums of squares and products about the means
  double slope = std::numeric_limits<double>::quiet_NaN();
  double intercept = std::numeric_limits<double>::quiet_NaN();
  double rss = 0;          // weighted residual sum of squares (chi^2 with weights 1/sigma^2)
  double max_residual = 0; // largest |y - fit| (unweighted)

  bool has_slope() const { return Sxx > 0; }
  double at(double x) const { return intercept + slope * x; }
  // Where the line reaches y.
  double crossing(double y) const { return x_mean + (y - y_mean) / slope; }
  // Variance of the crossing x_c for noise variance s2 per unit weight (delta method).
  double crossing_variance(double x_c, double s2) const {
    const double d = x_c - x_mean;
    return s2 / (slope * slope) * (1.0 / W + d * d / Sxx);
  }
  // Variance of the intercept (the line at x = 0) for noise variance s2 per unit weight.
  double intercept_variance(double s2) const { return s2 * (1.0 / W + x_mean * x_mean / Sxx); }
};

inline LineFit line_fit(const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& w = {}) {
  LineFit f;
  f.n = std::min(x.size(), y.size());
  const auto weight = [&](std::size_t i) { return w.empty() ? 1.0 : w[i]; };
  double sx = 0, sy = 0;
  for (std::size_t i = 0; i < f.n; ++i) {
    f.W += weight(i);
    sx += weight(i) * x[i];
    sy += weight(i) * y[i];
  }
  if (!(f.W > 0)) return f;
  f.x_mean = sx / f.W;
  f.y_mean = sy / f.W;
  for (std::size_t i = 0; i < f.n; ++i) {
    f.Sxx += weight(i) * (x[i] - f.x_mean) * (x[i] - f.x_mean);
    f.Sxy += weight(i) * (x[i] - f.x_mean) * (y[i] - f.y_mean);
  }
  if (!f.has_slope()) return f;
  f.slope = f.Sxy / f.Sxx;
  f.intercept = f.y_mean - f.slope * f.x_mean;
  for (std::size_t i = 0; i < f.n; ++i) {
    const double r = y[i] - f.at(x[i]);
    f.rss += weight(i) * r * r;
    f.max_residual = std::max(f.max_residual, std::abs(r));
  }
  return f;
}

// Student's t quantile: P(T <= t) = p with dof degrees of freedom; +inf for dof < 1 (no information).
inline double t_quantile(double p, int dof) {
  if (dof < 1) return std::numeric_limits<double>::infinity();
  return boost::math::quantile(boost::math::students_t_distribution<double>(dof), p);
}

} // namespace rubble::stats
