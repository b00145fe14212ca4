#include "analysis/oblique.hpp"

#include "analysis/bodies.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>

namespace rubble::analysis {

double alpha_geom(double abs_b, double R_t, double R_p) {
  const double l = (1.0 - abs_b) * (R_t + R_p);
  if (l >= 2.0 * R_p) return 1.0;
  if (l <= 0.0) return 0.0;
  return l * l * (3.0 * R_p - l) / (4.0 * R_p * R_p * R_p);
}

Rescaled oblique_rescale(const ObliquePoint& p, const BodiesDerived& d, double alpha, double A) {
  const double m_p = alpha * d.bodies.M_p_kg, m_t = A * d.bodies.M_t_kg;
  const double M_A_tot = m_p + m_t;
  const double mu_A = m_p * m_t / M_A_tot;
  const double Q_A_R = 0.5 * mu_A * p.v_imp_mps * p.v_imp_mps / d.M_tot_kg;
  return {Q_A_R / p.qstar_ref_J_kg, p.M_LR_over_M_tot * d.M_tot_kg / M_A_tot};
}

double oblique_chi2(const std::vector<ObliquePoint>& points, const BodiesDerived& d, double alpha, double A) {
  double chi2 = 0;
  for (const auto& p : points) {
    const auto [x, y] = oblique_rescale(p, d, alpha, A);
    const double r = y - (1.0 - 0.5 * x);
    chi2 += r * r;
  }
  return chi2;
}

ObliqueBest oblique_minimise(const std::vector<ObliquePoint>& points, const BodiesDerived& d,
                             double alpha_min, int grid_n) {
  ObliqueBest best;
  if (points.empty()) return best;
  const auto consider = [&](double a, double A) {
    const double c = oblique_chi2(points, d, a, A);
    if (!(c >= best.chi2)) best = {a, A, c}; // also replaces the initial NaN
  };
  // Coarse grid: the map's nodes that satisfy the bound, plus the bound itself.
  const double step = 1.0 / grid_n;
  for (int i = 1; i <= grid_n; ++i) {
    const double a = i * step;
    if (a < alpha_min) continue;
    for (int j = 1; j <= grid_n; ++j) consider(a, j * step);
  }
  if (alpha_min > 0)
    for (int j = 1; j <= grid_n; ++j) consider(alpha_min, j * step);
  // Zoom: a 21x21 grid over +-2 steps around the best, clipped to the box; 5x smaller steps each pass.
  const double lo_alpha = std::max(alpha_min, 1e-9), lo_A = 1e-9;
  double h = step;
  for (int pass = 0; pass < 8; ++pass) {
    const ObliqueBest centre = best;
    for (int i = -10; i <= 10; ++i)
      for (int j = -10; j <= 10; ++j) {
        const double a = std::clamp(centre.alpha + 0.2 * h * i, lo_alpha, 1.0);
        const double A = std::clamp(centre.A + 0.2 * h * j, lo_A, 1.0);
        consider(a, A);
      }
    h *= 0.2;
  }
  return best;
}

Chi2Map oblique_chi2_map(const std::vector<ObliquePoint>& points, const BodiesDerived& d, int grid_n) {
  Chi2Map map;
  for (int k = 1; k <= grid_n; ++k) map.axis.push_back(static_cast<double>(k) / grid_n);
  map.chi2.reserve(static_cast<std::size_t>(grid_n) * grid_n);
  for (double a : map.axis)
    for (double A : map.axis) map.chi2.push_back(oblique_chi2(points, d, a, A));
  return map;
}

std::vector<ObliqueFit> oblique_fit_all(const std::vector<Group>& groups, const std::vector<GroupFit>& fits,
                                        double K_law, const BodiesDerived& d) {
  // Keyed by (|b|, delta) rounded like group keys.
  std::map<std::pair<long long, long long>, ObliqueFit> by_geometry;
  const auto find_fit = [&](const GroupKey& key) -> const GroupFit* {
    for (const auto& f : fits)
      if (group_key_equal(f.key, key)) return &f;
    return nullptr;
  };
  for (const auto& g : groups) {
    if (std::abs(g.key.b) <= 1e-6) continue;
    const double abs_b = std::abs(g.key.b);
    auto& fit = by_geometry[{std::llround(abs_b * 1e6), std::llround(g.key.delta_deg * 1e6)}];
    fit.abs_b = abs_b;
    fit.delta_deg = g.key.delta_deg;
    double qref = not_a_number;
    if (const auto* ref = find_fit({0.0, g.key.delta_deg, g.key.P_spin_h});
        ref && std::isfinite(ref->law.value_J_kg)) {
      qref = ref->law.value_J_kg;
    } else if (const auto* ref0 = find_fit({0.0, g.key.delta_deg, std::numeric_limits<double>::infinity()});
               std::abs(g.key.delta_deg - 90.0) < 1e-6 && ref0 && std::isfinite(ref0->law.value_J_kg) &&
               std::isfinite(K_law)) {
      const double w = physics::omega_from_period_h(g.key.P_spin_h) / d.omega_crit_rad_s;
      qref = ref0->law.value_J_kg * (1.0 - K_law * w * w);
      fit.warnings.push_back(fmt::format("{}: no head-on group of this spin, reference Q* from the spin law "
                                         "Q*_norot (1 - K_law (omega/omega_crit)^2)",
                                         group_key_label(g.key)));
    }
    if (!(qref > 0)) {
      fit.warnings.push_back(fmt::format("{}: no head-on reference Q* for this spin: left out of the fit",
                                         group_key_label(g.key)));
      continue;
    }
    for (std::size_t i = 0; i < g.v_imp_mps.size(); ++i)
      fit.points.push_back({g.key.b, g.key.P_spin_h, g.v_imp_mps[i], g.M_LR_over_M_tot[i], qref});
  }
  std::vector<ObliqueFit> out;
  for (auto& [_, fit] : by_geometry) {
    fit.alpha_geom = alpha_geom(fit.abs_b, d.bodies.R_t_m, d.bodies.R_p_m);
    fit.n_points = fit.points.size();
    if (fit.points.size() < 2) {
      fit.warnings.push_back(
          fmt::format("|b|={:g}: {} point(s) with a reference; (alpha, A) needs at least 2", fit.abs_b,
                      fit.points.size()));
    } else {
      fit.free = oblique_minimise(fit.points, d, 0.0);
      fit.constrained = oblique_minimise(fit.points, d, fit.alpha_geom);
      fit.map = oblique_chi2_map(fit.points, d);
    }
    out.push_back(std::move(fit));
  }
  return out;
}

} // namespace rubble::analysis
