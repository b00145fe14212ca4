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
    if (!(c >= best.chi2)) best.alpha = a, best.A = A, best.chi2 = c; // also replaces the initial NaN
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

ObliqueBest oblique_minimise_fast(const std::vector<ObliquePoint>& points, const BodiesDerived& d,
                                  double alpha_min) {
  ObliqueBest best;
  if (points.empty()) return best;
  const auto consider = [&](double a, double A) {
    const double c = oblique_chi2(points, d, a, A);
    if (!(c >= best.chi2)) best.alpha = a, best.A = A, best.chi2 = c;
  };
  const int n = 20;
  const double step = 1.0 / n;
  for (int i = 1; i <= n; ++i) {
    const double a = i * step;
    if (a < alpha_min) continue;
    for (int j = 1; j <= n; ++j) consider(a, j * step);
  }
  if (alpha_min > 0)
    for (int j = 1; j <= n; ++j) consider(alpha_min, j * step);
  const double lo_alpha = std::max(alpha_min, 1e-9), lo_A = 1e-9;
  double h = step;
  for (int pass = 0; pass < 7; ++pass) {
    const ObliqueBest centre = best;
    for (int i = -4; i <= 4; ++i)
      for (int j = -4; j <= 4; ++j)
        consider(std::clamp(centre.alpha + 0.5 * h * i, lo_alpha, 1.0),
                 std::clamp(centre.A + 0.5 * h * j, lo_A, 1.0));
    h *= 0.25;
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

namespace {

const GroupFit* fit_find(const std::vector<GroupFit>& fits, const GroupKey& key) {
  for (const auto& f : fits)
    if (group_key_equal(f.key, key)) return &f;
  return nullptr;
}

double ratio_of(double a, double b) {
  return std::isfinite(a) && std::isfinite(b) && b > 0 ? a / b : not_a_number;
}

// Recipe 2: every oblique group's own Q* over the head-on one of the same delta and spin.
void per_group_fill(ObliqueFit& fit, const std::vector<Group>& groups, const std::vector<GroupFit>& fits,
                    const BodiesDerived& d) {
  double rss = 0, log_sum = 0;
  std::size_t n = 0, n_groups = 0, n_log = 0;
  for (const auto& g : groups) {
    if (std::abs(std::abs(g.key.b) - fit.abs_b) > 1e-6 || std::abs(g.key.delta_deg - fit.delta_deg) > 1e-6)
      continue;
    ObliqueGroupQstar q;
    q.key = g.key;
    q.n_runs = g.v_imp_mps.size();
    if (const auto* own = fit_find(fits, g.key)) {
      q.qstar_law = own->law.value_J_kg;
      q.qstar_vline = own->vline.value_J_kg;
    }
    if (const auto* ref = fit_find(fits, {0.0, g.key.delta_deg, g.key.P_spin_h})) {
      q.qstar_ref_law = ref->law.value_J_kg;
      q.qstar_ref_vline = ref->vline.value_J_kg;
    }
    q.ratio_law = ratio_of(q.qstar_law, q.qstar_ref_law);
    q.ratio_vline = ratio_of(q.qstar_vline, q.qstar_ref_vline);
    if (q.ratio_law > 0) log_sum += std::log(q.ratio_law), ++n_log;
    if (std::isfinite(q.qstar_law) && q.n_runs > 0) {
      for (std::size_t i = 0; i < g.v_imp_mps.size(); ++i) {
        const double r = g.M_LR_over_M_tot[i] - universal_law(bodies_Q_R(d, g.v_imp_mps[i]), q.qstar_law);
        rss += r * r;
      }
      n += q.n_runs;
      ++n_groups;
    }
    fit.per_group.push_back(q);
  }
  if (n_log > 0) fit.ratio_law_mean = std::exp(log_sum / static_cast<double>(n_log));
  if (n > n_groups) fit.per_group_rms_residual = std::sqrt(rss / static_cast<double>(n - n_groups));
}

} // namespace

std::vector<ObliqueFit> oblique_fit_all(const std::vector<Group>& groups, const std::vector<GroupFit>& fits,
                                        double K_law, const BodiesDerived& d, bool light) {
  // Keyed by (|b|, delta) rounded like group keys.
  std::map<std::pair<long long, long long>, ObliqueFit> by_geometry;
  const auto find_fit = [&](const GroupKey& key) { return fit_find(fits, key); };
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
    } else if (light) {
      fit.free = oblique_minimise_fast(fit.points, d, 0.0);
      fit.constrained = oblique_minimise_fast(fit.points, d, fit.alpha_geom);
    } else {
      fit.free = oblique_minimise(fit.points, d, 0.0);
      fit.constrained = oblique_minimise(fit.points, d, fit.alpha_geom);
      fit.map = oblique_chi2_map(fit.points, d);
      if (fit.points.size() > 2) {
        const double dof = static_cast<double>(fit.points.size() - 2);
        fit.free.rms_residual = std::sqrt(fit.free.chi2 / dof);
        fit.constrained.rms_residual = std::sqrt(fit.constrained.chi2 / dof);
        oblique_profile(fit, d, 0.0, fit.free);
        oblique_profile(fit, d, fit.alpha_geom, fit.constrained);
        fit.valley = oblique_valley(fit);
      }
    }
    per_group_fill(fit, groups, fits, d);
    out.push_back(std::move(fit));
  }
  return out;
}

void oblique_profile(const ObliqueFit& fit, const BodiesDerived& d, double alpha_min, ObliqueBest& best) {
  const std::size_t n = fit.points.size();
  if (n <= 2 || !std::isfinite(best.chi2) || !std::isfinite(fit.free.chi2)) return;
  const double s2 = fit.free.chi2 / static_cast<double>(n - 2);
  const double level = best.chi2 + 3.84 * s2;
  const int m = 200;
  const double a0 = std::max(alpha_min, 1.0 / m), step_a = (1.0 - a0) / (m - 1), step_A = 1.0 / m;
  std::vector<double> prof_alpha(m, std::numeric_limits<double>::infinity()), prof_A = prof_alpha;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const double c = oblique_chi2(fit.points, d, a0 + i * step_a, (j + 1) * step_A);
      prof_alpha[i] = std::min(prof_alpha[i], c);
      prof_A[j] = std::min(prof_A[j], c);
    }
  // The nodes below the level, widened by one grid step (the level is crossed between nodes), clipped to the
  // box; a region too narrow for the grid gives the minimum +- one step.
  Interval ia{best.alpha, best.alpha}, iA{best.A, best.A};
  for (int i = 0; i < m; ++i)
    if (prof_alpha[i] <= level) {
      ia.lo = std::min(ia.lo, a0 + i * step_a);
      ia.hi = std::max(ia.hi, a0 + i * step_a);
    }
  for (int j = 0; j < m; ++j)
    if (prof_A[j] <= level) {
      iA.lo = std::min(iA.lo, (j + 1) * step_A);
      iA.hi = std::max(iA.hi, (j + 1) * step_A);
    }
  best.alpha_profile95 = {std::max(a0, ia.lo - step_a), std::min(1.0, ia.hi + step_a)};
  best.A_profile95 = {std::max(step_A, iA.lo - step_A), std::min(1.0, iA.hi + step_A)};
}

ObliqueSpread oblique_spread(const std::vector<double>& alpha, const std::vector<double>& A) {
  ObliqueSpread s;
  double ma = 0, mA = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < alpha.size() && i < A.size(); ++i)
    if (std::isfinite(alpha[i]) && std::isfinite(A[i])) ma += alpha[i], mA += A[i], ++n;
  s.n = static_cast<int>(n);
  if (n < 3) return s;
  ma /= static_cast<double>(n);
  mA /= static_cast<double>(n);
  double saa = 0, sAA = 0, saA = 0;
  for (std::size_t i = 0; i < alpha.size() && i < A.size(); ++i)
    if (std::isfinite(alpha[i]) && std::isfinite(A[i])) {
      saa += (alpha[i] - ma) * (alpha[i] - ma);
      sAA += (A[i] - mA) * (A[i] - mA);
      saA += (alpha[i] - ma) * (A[i] - mA);
    }
  const double k = 1.0 / static_cast<double>(n - 1);
  saa *= k, sAA *= k, saA *= k;
  s.sd_alpha = std::sqrt(saa);
  s.sd_A = std::sqrt(sAA);
  if (saa > 0 && sAA > 0) s.corr_alpha_A = saA / std::sqrt(saa * sAA);
  // Principal axes of the 2 x 2 covariance.
  const double mid = 0.5 * (saa + sAA), rad = std::sqrt(0.25 * (saa - sAA) * (saa - sAA) + saA * saA);
  s.sd_major = std::sqrt(std::max(0.0, mid + rad));
  s.sd_minor = std::sqrt(std::max(0.0, mid - rad));
  const double theta = 0.5 * std::atan2(2.0 * saA, saa - sAA);
  s.major_slope_dA_dalpha = std::abs(std::cos(theta)) > 1e-12 ? std::tan(theta) : not_a_number;
  return s;
}

Chi2Valley oblique_valley(const ObliqueFit& fit) {
  Chi2Valley v;
  const std::size_t n = fit.map.axis.size();
  if (n == 0 || fit.points.size() <= 2 || !std::isfinite(fit.free.chi2)) return v;
  v.s2 = fit.free.chi2 / static_cast<double>(fit.points.size() - 2);
  v.delta_chi2 = 5.99 * v.s2;
  const double level = fit.free.chi2 + v.delta_chi2;
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j)
      if (fit.map.chi2[i * n + j] <= level) {
        xs.push_back(fit.map.axis[i]);
        ys.push_back(fit.map.axis[j]);
        if (i == 0 || j == 0 || i + 1 == n || j + 1 == n) v.touches_box = true;
      }
  v.n_nodes = xs.size();
  if (xs.empty()) return v;
  v.alpha = {*std::min_element(xs.begin(), xs.end()), *std::max_element(xs.begin(), xs.end())};
  v.A = {*std::min_element(ys.begin(), ys.end()), *std::max_element(ys.begin(), ys.end())};
  const ObliqueSpread axes = oblique_spread(xs, ys);
  v.slope_dA_dalpha = axes.major_slope_dA_dalpha;
  // Extent along and across the major axis (+ one grid step: a node stands for its cell).
  const double theta = std::isfinite(axes.major_slope_dA_dalpha) ? std::atan(axes.major_slope_dA_dalpha)
                                                                 : 0.5 * 3.14159265358979323846;
  const double c = std::cos(theta), s = std::sin(theta);
  double lo_u = 1e300, hi_u = -1e300, lo_w = 1e300, hi_w = -1e300;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double u = c * xs[k] + s * ys[k], w = -s * xs[k] + c * ys[k];
    lo_u = std::min(lo_u, u), hi_u = std::max(hi_u, u), lo_w = std::min(lo_w, w), hi_w = std::max(hi_w, w);
  }
  const double cell = fit.map.axis.size() > 1 ? fit.map.axis[1] - fit.map.axis[0] : 0.0;
  v.length = hi_u - lo_u + cell;
  v.width = hi_w - lo_w + cell;
  return v;
}

} // namespace rubble::analysis
