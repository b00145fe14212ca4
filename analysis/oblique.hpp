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
};

// Grid search over alpha in [alpha_min, 1], A in (0, 1] (grid step 1/grid_n, plus the alpha_min column), then
// refinement by repeatedly re-gridding a shrinking box around the best point (each pass 21x21 over +-2 steps,
// step shrinking 5x, 8 passes: final resolution ~1e-7), clipped to the bounds.
ObliqueBest oblique_minimise(const std::vector<ObliquePoint>& points, const BodiesDerived& bodies,
                             double alpha_min = 0.0, int grid_n = 100);

struct Chi2Map {
  std::vector<double> axis; // alpha and A grid values: k / n, k = 1..n
  std::vector<double> chi2; // chi2[i_alpha * n + i_A]
};
Chi2Map oblique_chi2_map(const std::vector<ObliquePoint>& points, const BodiesDerived& bodies,
                         int grid_n = 100);

struct ObliqueFit {
  double abs_b = 0, delta_deg = 90, alpha_geom = not_a_number;
  std::size_t n_points = 0;
  ObliqueBest free, constrained; // constrained: alpha >= alpha_geom
  std::vector<ObliquePoint> points;
  Chi2Map map;
  std::vector<std::string> warnings;
};

// One fit per (|b| > 0, delta): the +b and -b groups of every spin together, each point referred to the
// head-on (b = 0, same delta, same P) group's law-estimator Q*; when that group is missing and delta = 90, to
// the spin law Q*_norot (1 - K_law s). Points without any reference are left out with a warning.
std::vector<ObliqueFit> oblique_fit_all(const std::vector<Group>& groups, const std::vector<GroupFit>& fits,
                                        double K_law, const BodiesDerived& bodies);

} // namespace rubble::analysis
