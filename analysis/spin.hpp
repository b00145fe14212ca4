// Spin dependence of the threshold (METHOD 8): Q*_rot / Q*_norot = 1 - K (omega / omega_crit)^2, and c*.
#pragma once

#include "analysis/qstar.hpp"

#include <string>
#include <vector>

namespace rubble::analysis {

// One spinning group with a non-spinning group of the same geometry to compare against.
struct SpinPoint {
  GroupKey key;
  double omega_ratio_sq = 0; // (omega / omega_crit)^2
  double ratio_vline = not_a_number, ratio_vline_err = not_a_number;
  double ratio_law = not_a_number, ratio_law_err = not_a_number;
  bool head_on_equatorial = false; // only these enter the fit of K,
  bool in_K_fit = false;           // and of them those spinning below break-up ((omega/omega_crit)^2 < 1)
};

struct KFit {
  double value = not_a_number;
  double std_error = not_a_number;            // the larger of the two below (conservative)
  double std_error_residual = not_a_number;   // from the scatter about the curve, m - 1 degrees of freedom
  double std_error_propagated = not_a_number; // from the groups' Q* uncertainties, delta method
  double max_deviation = not_a_number;        // largest |ratio - (1 - K s)|
  std::size_t n_groups = 0;                   // spinning groups used
  bool from_extrapolated = false;             // a Q*_RD it rests on was extrapolated (flagged `*`)
  std::string warning;
};

struct Estimate {
  double value = not_a_number, std_error = not_a_number;
};

struct SpinFit {
  std::vector<SpinPoint> points;
  KFit K_vline, K_law;
  Estimate cstar_vline, cstar_law;
  std::vector<std::string> warnings; // points left out of K, and why
};

// K by unweighted least squares through 1 at omega = 0: K = sum((1 - r) s) / sum(s^2), s =
// (omega/omega_crit)^2, r = Q*_rot / Q*_norot of the head-on equatorial (b = 0, delta = 90) groups, once per
// estimator. c* = (5/3) (R_C1 / R_t) (M_t / M_tot) / K, stderr(c*) = c* stderr(K) / K.
SpinFit spin_fit(const std::vector<GroupFit>& groups, const BodiesDerived& bodies);

// K fitted to given (s, r) pairs, unweighted, with the residual standard error only.
KFit spin_K_fit(const std::vector<double>& s, const std::vector<double>& r);

} // namespace rubble::analysis
