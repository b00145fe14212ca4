#include "analysis/spin.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>

namespace rubble::analysis {
namespace {

struct RatioInput {
  double s, q_rot, q_rot_err;
};

// K for one estimator from the spinning groups' Q* and the non-spinning reference q0 +- q0_err.
KFit K_fit_propagated(const std::vector<RatioInput>& in, double q0, double q0_err) {
  std::vector<double> s, r;
  for (const auto& p : in) {
    s.push_back(p.s);
    r.push_back(p.q_rot / q0);
  }
  KFit fit = spin_K_fit(s, r);
  if (!std::isfinite(fit.value)) return fit;
  double S2 = 0, Ssr = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    S2 += s[i] * s[i];
    Ssr += s[i] * r[i];
  }
  // K = (sum s - sum s Q_i / Q0) / S2: dK/dQ_i = -s_i / (S2 Q0), dK/dQ0 = sum(s_i r_i) / (S2 Q0).
  double var = (Ssr / (S2 * q0)) * (Ssr / (S2 * q0)) * q0_err * q0_err;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double d = s[i] / (S2 * q0);
    var += d * d * in[i].q_rot_err * in[i].q_rot_err;
  }
  fit.std_error_propagated = std::sqrt(var); // NaN if any input uncertainty is unknown
  const bool have_res = std::isfinite(fit.std_error_residual),
             have_prop = std::isfinite(fit.std_error_propagated);
  if (have_res && have_prop)
    fit.std_error = std::max(fit.std_error_residual, fit.std_error_propagated);
  else if (have_res || have_prop)
    fit.std_error = have_res ? fit.std_error_residual : fit.std_error_propagated;
  return fit;
}

Estimate cstar_from_K(const KFit& K, const BodiesDerived& d) {
  Estimate c;
  if (!(K.value > 0)) return c;
  c.value = 5.0 / 3.0 * (d.R_C1_m / d.bodies.R_t_m) * (d.bodies.M_t_kg / d.M_tot_kg) / K.value;
  c.std_error = c.value * K.std_error / K.value;
  return c;
}

double ratio_err(double r, double q, double q_err, double q0, double q0_err) {
  return std::abs(r) * std::hypot(q_err / q, q0_err / q0);
}

} // namespace

KFit spin_K_fit(const std::vector<double>& s, const std::vector<double>& r) {
  KFit fit;
  fit.n_groups = s.size();
  if (s.empty()) {
    fit.warning = "no spinning head-on equatorial group with a non-spinning reference: no K";
    return fit;
  }
  double S2 = 0, Sys = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    S2 += s[i] * s[i];
    Sys += (1.0 - r[i]) * s[i];
  }
  fit.value = Sys / S2;
  double rss = 0, max_dev = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double e = r[i] - (1.0 - fit.value * s[i]);
    rss += e * e;
    max_dev = std::max(max_dev, std::abs(e));
  }
  fit.max_deviation = max_dev;
  if (s.size() >= 2) {
    fit.std_error_residual = std::sqrt(rss / static_cast<double>(s.size() - 1) / S2);
    fit.std_error = fit.std_error_residual;
  } else {
    fit.warning = "1 spinning group: K has no residual uncertainty";
  }
  return fit;
}

SpinFit spin_fit(const std::vector<GroupFit>& groups, const BodiesDerived& bodies) {
  SpinFit out;
  const GroupFit* reference_eq = nullptr;
  std::vector<RatioInput> in_vline, in_law;
  std::vector<std::string> extrapolated_vline,
      extrapolated_law; // the groups K rests on that were extrapolated
  for (const auto& g : groups) {
    if (std::abs(g.key.b) > 1e-6 || std::isinf(g.key.P_spin_h)) continue;
    const auto ref = std::find_if(groups.begin(), groups.end(), [&](const GroupFit& h) {
      return group_key_equal(h.key, GroupKey{g.key.b, g.key.delta_deg, h.key.P_spin_h}) &&
             std::isinf(h.key.P_spin_h);
    });
    if (ref == groups.end()) continue;
    SpinPoint p;
    p.key = g.key;
    p.head_on_equatorial = group_is_head_on_equatorial(g.key);
    const double w = physics::omega_from_period_h(g.key.P_spin_h) / bodies.omega_crit_rad_s;
    p.omega_ratio_sq = w * w;
    // A target spinning at or beyond break-up cannot hold together (an imported or hand-made row): its
    // ratio is listed but does not enter K.
    p.in_K_fit = p.head_on_equatorial && p.omega_ratio_sq < 1;
    if (p.head_on_equatorial && !p.in_K_fit)
      out.warnings.push_back(fmt::format("{}: (omega/omega_crit)^2 = {:.3g} >= 1, a spin at or beyond "
                                         "break-up (P_crit = {:.3g} h): left out of K",
                                         group_key_label(g.key), p.omega_ratio_sq,
                                         2 * M_PI / bodies.omega_crit_rad_s / 3600));
    const auto& q0v = ref->vline;
    const auto& q0l = ref->law;
    if (std::isfinite(g.vline.value_J_kg) && std::isfinite(q0v.value_J_kg)) {
      p.ratio_vline = g.vline.value_J_kg / q0v.value_J_kg;
      p.ratio_vline_err = ratio_err(p.ratio_vline, g.vline.value_J_kg, g.vline.std_error_J_kg, q0v.value_J_kg,
                                    q0v.std_error_J_kg);
      if (p.in_K_fit) {
        in_vline.push_back({p.omega_ratio_sq, g.vline.value_J_kg, g.vline.std_error_J_kg});
        if (g.vline.extrapolated)
          extrapolated_vline.push_back(group_key_label(g.key) + ": " + g.vline.warning);
      }
    }
    if (std::isfinite(g.law.value_J_kg) && std::isfinite(q0l.value_J_kg)) {
      p.ratio_law = g.law.value_J_kg / q0l.value_J_kg;
      p.ratio_law_err =
          ratio_err(p.ratio_law, g.law.value_J_kg, g.law.std_error_J_kg, q0l.value_J_kg, q0l.std_error_J_kg);
      if (p.in_K_fit) {
        in_law.push_back({p.omega_ratio_sq, g.law.value_J_kg, g.law.std_error_J_kg});
        if (g.law.extrapolated) extrapolated_law.push_back(group_key_label(g.key) + ": " + g.law.warning);
      }
    }
    if (p.head_on_equatorial) reference_eq = &*ref;
    out.points.push_back(p);
  }
  if (reference_eq) {
    out.K_vline =
        K_fit_propagated(in_vline, reference_eq->vline.value_J_kg, reference_eq->vline.std_error_J_kg);
    out.K_law = K_fit_propagated(in_law, reference_eq->law.value_J_kg, reference_eq->law.std_error_J_kg);
    // A K from extrapolated Q*_RD is said to be so, with each group's own reason, not printed plain.
    const auto flag = [&](KFit& k, std::vector<std::string> which, const QstarFit& reference) {
      if (reference.extrapolated)
        which.push_back(group_key_label(reference_eq->key) + ": " + reference.warning);
      if (which.empty() || !std::isfinite(k.value)) return;
      k.from_extrapolated = true;
      k.warning += (k.warning.empty() ? "" : "; ") +
                   fmt::format("from extrapolated Q*_RD ({})", fmt::join(which, "; "));
    };
    flag(out.K_vline, extrapolated_vline, reference_eq->vline);
    flag(out.K_law, extrapolated_law, reference_eq->law);
  } else {
    out.K_vline = out.K_law = spin_K_fit({}, {});
  }
  out.cstar_vline = cstar_from_K(out.K_vline, bodies);
  out.cstar_law = cstar_from_K(out.K_law, bodies);
  return out;
}

} // namespace rubble::analysis
