// Oblique impacts mapped onto the equivalent head-on collision (METHOD 8): interacting projectile fraction
// alpha and target fraction A, found by chi^2 minimisation.
#pragma once

#include "analysis/qstar.hpp"

#include <string>
#include <vector>

namespace rubble::analysis {

// Leinhardt & Stewart (2012): l = (1 - |b|)(R_t + R_p); alpha_geom = l^2 (3 R_p - l) / (4 R_p^3), 1 if l >= 2
// R_p.
double alpha_geom(double abs_b, double R_t_m, double R_p_m);

// One oblique outcome with the head-on threshold of the same spin that it is compared against.
struct ObliquePoint {
  double b = 0, P_spin_h = 0, v_imp_mps = 0, M_LR_over_M_tot = 0;
  double qstar_ref_J_kg = 0;
};

// The rescaled coordinates of one point: x = Q^A_R / Q*_ref, y = M_LR / M^A_tot.
struct Rescaled {
  double x = 0, y = 0;
};
Rescaled oblique_rescale(const ObliquePoint& p, const BodiesDerived& bodies, double alpha, double A);

// chi^2(alpha, A) = sum_i [ y_i - (1 - 0.5 x_i) ]^2 with unit weights (see docs/analysis.md), with
// x_i = Q^A_R,i / Q*_ref(P_i), y_i = M_LR,i / M^A_tot, Q^A_R = 0.5 mu_A v^2 / M_tot, M^A_tot = alpha M_p + A
// M_t, mu_A = (alpha M_p)(A M_t) / (alpha M_p + A M_t). Q*_ref is fixed (the head-on fit), which is what
// keeps alpha from being degenerate with A.
double oblique_chi2(const std::vector<ObliquePoint>& points, const BodiesDerived& bodies, double alpha,
                    double A);

struct ObliqueBest {
  double alpha = not_a_number, A = not_a_number, chi2 = not_a_number;
  // 95% intervals: bootstrap over replicas (the head-on reference refitted in every resample, see
  // oblique_bootstrap in analysis/bootstrap.hpp) and the chi^2 profile (oblique_profile). Not filled by
  // oblique_minimise.
  Interval alpha_ci95, A_ci95;
  Interval alpha_profile95, A_profile95;
  double rms_residual = not_a_number; // sqrt(chi2 / (n - 2))
};

// Grid search over alpha in [alpha_min, 1], A in (0, 1] (grid step 1/grid_n, plus the alpha_min column), then
// refinement by repeatedly re-gridding a shrinking box around the best point (each pass 21x21 over +-2 steps,
// step shrinking 5x, 8 passes: final resolution ~1e-7), clipped to the bounds.
ObliqueBest oblique_minimise(const std::vector<ObliquePoint>& points, const BodiesDerived& bodies,
                             double alpha_min = 0.0, int grid_n = 100);
// The same minimum, cheaper (for the bootstrap's resamples): a 20 x 20 grid, then 7 passes of a 9 x 9 grid
// over +-2 steps, the step shrinking 4x per pass (final resolution ~3e-6).
ObliqueBest oblique_minimise_fast(const std::vector<ObliquePoint>& points, const BodiesDerived& bodies,
                                  double alpha_min = 0.0);

struct Chi2Map {
  std::vector<double> axis; // alpha and A grid values: k / n, k = 1..n
  std::vector<double> chi2; // chi2[i_alpha * n + i_A]
};
Chi2Map oblique_chi2_map(const std::vector<ObliquePoint>& points, const BodiesDerived& bodies,
                         int grid_n = 100);

// The degeneracy of (alpha, A), two ways. Over the bootstrap's free minima: their correlation, spreads and
// principal axes (the valley's direction, slope dA/dalpha of the major axis, and its sd along and across).
struct ObliqueSpread {
  int n = 0; // resamples with a minimum
  double corr_alpha_A = not_a_number, sd_alpha = not_a_number, sd_A = not_a_number;
  double major_slope_dA_dalpha = not_a_number, sd_major = not_a_number, sd_minor = not_a_number;
};
// On the chi^2 map: the region chi^2 <= chi^2_min + delta_chi2, delta_chi2 = 5.99 s^2 (the 2-parameter 95%
// level with the residual variance s^2 = chi^2_min / (n - 2) as the scale: the weights are unit), its extent,
// and its principal axes over the nodes inside (direction, length = extent along the major axis, width
// across). touches_box: the region reaches alpha or A = 0.01 or 1 (the map's edge), so it may go on.
struct Chi2Valley {
  double delta_chi2 = not_a_number, s2 = not_a_number;
  std::size_t n_nodes = 0;
  Interval alpha, A;
  double slope_dA_dalpha = not_a_number, length = not_a_number, width = not_a_number;
  bool touches_box = false;
};

// The second recipe (the study's way): every oblique group's own Q*_RD (both estimators, the group's own fit
// in the plain Q_R), over the head-on Q* of the same delta and spin. Intervals from the replica bootstrap.
struct ObliqueGroupQstar {
  GroupKey key;
  std::size_t n_runs = 0;
  double qstar_law = not_a_number, qstar_vline = not_a_number;         // the oblique group's own
  double qstar_ref_law = not_a_number, qstar_ref_vline = not_a_number; // the head-on group's
  double ratio_law = not_a_number, ratio_vline = not_a_number;         // own / head-on
  Interval qstar_law_ci95, qstar_vline_ci95, ratio_law_ci95, ratio_vline_ci95;
};

struct ObliqueFit {
  double abs_b = 0, delta_deg = 90, alpha_geom = not_a_number;
  std::size_t n_points = 0;
  ObliqueBest free, constrained; // constrained: alpha >= alpha_geom
  std::vector<ObliquePoint> points;
  Chi2Map map;
  ObliqueSpread spread; // of the bootstrap's free minima
  Chi2Valley valley;    // of the map about the free minimum
  // Recipe 2: per-group Q*. ratio_law_mean: the geometric mean of the groups' law ratios (one number per
  // |b|); rms_residual: sqrt(sum of the groups' own law-fit RSS / (n - groups)), to set beside the free
  // fit's rms_residual (recipe 1, n - 2 dof).
  std::vector<ObliqueGroupQstar> per_group;
  double ratio_law_mean = not_a_number;
  Interval ratio_law_mean_ci95;
  double per_group_rms_residual = not_a_number;
  std::vector<std::string> warnings;
};

// One fit per (|b| > 0, delta): the +b and -b groups of every spin together, each point referred to the
// head-on (b = 0, same delta, same P) group's law-estimator Q*; when that group is missing and delta = 90, to
// the spin law Q*_norot (1 - K_law s). Points without any reference are left out with a warning. light: the
// bootstrap's version (oblique_minimise_fast, no map, no profile, no valley).
std::vector<ObliqueFit> oblique_fit_all(const std::vector<Group>& groups, const std::vector<GroupFit>& fits,
                                        double K_law, const BodiesDerived& bodies, bool light = false);

// Profile-chi^2 95% intervals of a minimum: alpha (A) where min over A (alpha) of chi^2 <= chi^2_min + 3.84
// s^2, s^2 = free chi^2_min / (n - 2); evaluated on a 200 x 200 grid over the box [alpha_min, 1] x (0, 1].
// Leaves out the head-on reference's uncertainty and the replicas' correlation: a lower bound on the width.
void oblique_profile(const ObliqueFit& fit, const BodiesDerived& bodies, double alpha_min, ObliqueBest& best);

// The map's region below chi^2_min + 5.99 s^2 (see Chi2Valley).
Chi2Valley oblique_valley(const ObliqueFit& fit);

// Correlation and principal axes of (alpha, A) pairs (see ObliqueSpread).
ObliqueSpread oblique_spread(const std::vector<double>& alpha, const std::vector<double>& A);

} // namespace rubble::analysis
