#include "analysis/summary.hpp"

#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace rubble::analysis {

nlohmann::json interval_json(const Interval& i) {
  if (!std::isfinite(i.lo) || !std::isfinite(i.hi)) return nullptr;
  return nlohmann::json::array({i.lo, i.hi});
}

nlohmann::json value_ci_json(double value, const Interval& ci) {
  return {{"value", json_number(value)}, {"ci95", interval_json(ci)}};
}

namespace {

// The two oblique recipes' labels (summary.json, summary.md; docs/analysis.md "Oblique").
constexpr const char* kRecipeMethod =
    "METHOD 8: one (alpha, A) per |b| (+b and -b, all spins) by chi^2 against the head-on group's law Q* of "
    "the same spin, fixed";
constexpr const char* kRecipePerGroup =
    "per-group Q* (the study's way): each oblique group's own Q*_RD (plain Q_R), over the head-on Q*_RD of "
    "the same delta and spin";

// Not resolved: fewer than 90% of the resamples give a value, or the interval reaches Q* <= 0 (K: is wider
// than K's range 0-1). The warnings say which.
bool qstar_resolved(const Interval& ci, double finite) {
  return !(finite < kResolvedFraction) && !(ci.lo <= 0);
}
bool K_resolved(const Interval& ci, double finite) {
  return !(finite < kResolvedFraction) && !(ci.hi - ci.lo > 1.0);
}
// `resolved`: at least kResolvedFraction of the bootstrap resamples gave a value (else no interval); the
// analysis's warnings say why when it is false.
nlohmann::json qstar_json(const QstarFit& f, const Interval& ci, std::size_t n_runs, double finite = 1) {
  nlohmann::json j{{"value", json_number(f.value_J_kg)},
                   {"resolved", qstar_resolved(ci, finite)},
                   {"stderr", json_number(f.std_error_J_kg)},
                   {"ci95", interval_json(ci)},
                   {"n_runs", n_runs},
                   {"max_residual", json_number(f.max_residual)},
                   {"extrapolated", f.extrapolated},
                   {"warning", f.warning.empty() ? nlohmann::json(nullptr) : nlohmann::json(f.warning)}};
  if (std::isfinite(f.intercept)) {
    j["intercept"] = json_number(f.intercept);
    j["slope_per_mps"] = json_number(f.slope_per_mps);
    j["v_star_mps"] = json_number(f.v_star_mps);
  }
  return j;
}

nlohmann::json K_json(const KFit& k, const Interval& ci, double finite = 1) {
  return {{"value", json_number(k.value)},
          {"resolved", K_resolved(ci, finite)},
          {"stderr", json_number(k.std_error)},
          {"ci95", interval_json(ci)},
          {"stderr_residual", json_number(k.std_error_residual)},
          {"stderr_propagated", json_number(k.std_error_propagated)},
          {"max_deviation", json_number(k.max_deviation)},
          {"extrapolated", k.from_extrapolated},
          {"n_groups", k.n_groups},
          {"warning", k.warning.empty() ? nlohmann::json(nullptr) : nlohmann::json(k.warning)}};
}

nlohmann::json best_json(const ObliqueBest& b) {
  return {
      {"alpha", json_number(b.alpha)},
      {"A", json_number(b.A)},
      {"chi2", json_number(b.chi2)},
      {"ci95", {{"alpha", interval_json(b.alpha_ci95)}, {"A", interval_json(b.A_ci95)}}},
      {"profile_ci95", {{"alpha", interval_json(b.alpha_profile95)}, {"A", interval_json(b.A_profile95)}}},
      {"rms_residual", json_number(b.rms_residual)}};
}

nlohmann::json degeneracy_json(const ObliqueFit& o) {
  const auto& sp = o.spread;
  const auto& v = o.valley;
  return {{"bootstrap_free",
           {{"n", sp.n},
            {"corr_alpha_A", json_number(sp.corr_alpha_A)},
            {"sd_alpha", json_number(sp.sd_alpha)},
            {"sd_A", json_number(sp.sd_A)},
            {"major_slope_dA_dalpha", json_number(sp.major_slope_dA_dalpha)},
            {"sd_major", json_number(sp.sd_major)},
            {"sd_minor", json_number(sp.sd_minor)}}},
          {"chi2_valley",
           {{"delta_chi2", json_number(v.delta_chi2)},
            {"s2", json_number(v.s2)},
            {"n_nodes", v.n_nodes},
            {"alpha_range", interval_json(v.alpha)},
            {"A_range", interval_json(v.A)},
            {"slope_dA_dalpha", json_number(v.slope_dA_dalpha)},
            {"length", json_number(v.length)},
            {"width", json_number(v.width)},
            {"touches_box", v.touches_box}}}};
}

nlohmann::json per_group_json(const ObliqueFit& o) {
  nlohmann::json groups = nlohmann::json::array();
  for (const auto& q : o.per_group)
    groups.push_back({{"b", q.key.b},
                      {"P_spin_h", json_number(q.key.P_spin_h)},
                      {"n_runs", q.n_runs},
                      {"qstar_law", value_ci_json(q.qstar_law, q.qstar_law_ci95)},
                      {"qstar_vline", value_ci_json(q.qstar_vline, q.qstar_vline_ci95)},
                      {"qstar_ref_law", json_number(q.qstar_ref_law)},
                      {"qstar_ref_vline", json_number(q.qstar_ref_vline)},
                      {"ratio_law", value_ci_json(q.ratio_law, q.ratio_law_ci95)},
                      {"ratio_vline", value_ci_json(q.ratio_vline, q.ratio_vline_ci95)}});
  return {{"recipe", kRecipePerGroup},
          {"groups", groups},
          {"ratio_law_mean", value_ci_json(o.ratio_law_mean, o.ratio_law_mean_ci95)},
          {"rms_residual", json_number(o.per_group_rms_residual)}};
}

// "1.234e+03 +- 5.6e+01", "-" for missing, a trailing "*" for flagged estimates.
std::string value_pm(double v, double e, bool flagged = false) {
  if (!std::isfinite(v)) return "-";
  std::string s = std::isfinite(e) ? fmt::format("{:.4g} ± {:.2g}", v, e) : fmt::format("{:.4g} ± ?", v);
  return flagged ? s + " *" : s;
}

// The `*` of an estimate: extrapolated, or not resolved by the bootstrap (too few resamples give a value).

double finite_at(const std::vector<double>& v, std::size_t gi) {
  return gi < v.size() ? v[gi] : 1.0;
}

// Group gi's interval; none when the summary was built without a bootstrap.
Interval at(const std::vector<Interval>& v, std::size_t gi) {
  return gi < v.size() ? v[gi] : Interval{};
}

bool flagged_vline(const Summary& s, std::size_t gi) {
  return s.fits[gi].vline.extrapolated ||
         !qstar_resolved(at(s.bootstrap.vline, gi), finite_at(s.bootstrap.vline_finite, gi));
}
bool flagged_law(const Summary& s, std::size_t gi) {
  return s.fits[gi].law.extrapolated ||
         !qstar_resolved(at(s.bootstrap.law, gi), finite_at(s.bootstrap.law_finite, gi));
}
bool flagged_K(const Summary& s, bool vline) {
  return vline ? s.spin.K_vline.from_extrapolated ||
                     !K_resolved(s.bootstrap.K_vline, s.bootstrap.K_vline_finite)
               : s.spin.K_law.from_extrapolated || !K_resolved(s.bootstrap.K_law, s.bootstrap.K_law_finite);
}

// " [lo, hi]" (95% interval) or "" when there is none.
std::string ci_text(const Interval& i) {
  if (!std::isfinite(i.lo) || !std::isfinite(i.hi)) return "";
  return fmt::format(" [{:.4g}, {:.4g}]", i.lo, i.hi);
}

std::string P_label(double P) {
  return std::isinf(P) ? "inf" : fmt::format("{:g}", P);
}

std::string or_dash(double x, const char* format = "{:.4g}") {
  return std::isfinite(x) ? fmt::format(fmt::runtime(format), x) : "-";
}

// Whether x lies in [lo, hi]; null without an interval.
nlohmann::json holds_json(double x, const Interval& i) {
  if (!std::isfinite(i.lo) || !std::isfinite(i.hi)) return nullptr;
  return i.lo <= x && x <= i.hi;
}

nlohmann::json measured_json(double value, const Interval& ci, double published) {
  return {{"value", json_number(value)},
          {"ci95", interval_json(ci)},
          {"published_in_ci95", holds_json(published, ci)}};
}

} // namespace

bool published_applies(const std::string& campaign) {
  return campaign.rfind(kPublished.campaign_prefix, 0) == 0;
}

nlohmann::json published_json(const Summary& s) {
  if (!published_applies(s.campaign)) return nullptr;
  const auto& p = kPublished;
  nlohmann::json groups = nlohmann::json::array();
  for (std::size_t gi = 0; gi < s.fits.size(); ++gi) {
    const auto& f = s.fits[gi];
    groups.push_back({{"b", f.key.b},
                      {"delta_deg", f.key.delta_deg},
                      {"P_spin_h", json_number(f.key.P_spin_h)},
                      {"n_runs", f.n},
                      {"qstar_law", value_ci_json(f.law.value_J_kg, at(s.bootstrap.law, gi))},
                      {"qstar_vline", value_ci_json(f.vline.value_J_kg, at(s.bootstrap.vline, gi))}});
  }
  nlohmann::json oblique = nlohmann::json::array();
  for (const auto& [abs_b, alpha, A] : p.oblique) {
    nlohmann::json o{{"abs_b", abs_b}, {"alpha", alpha}, {"A", A}, {"measured_constrained", nullptr}};
    for (const auto& f : s.oblique)
      if (std::abs(f.abs_b - abs_b) < 1e-6 && std::abs(f.delta_deg - 90.0) < 1e-6)
        o["measured_constrained"] = {
            {"alpha", measured_json(f.constrained.alpha, f.constrained.alpha_ci95, alpha)},
            {"A", measured_json(f.constrained.A, f.constrained.A_ci95, A)}};
    oblique.push_back(o);
  }
  return {{"study", p.study},
          {"why", fmt::format("campaign name starts with '{}'", p.campaign_prefix)},
          {"K",
           {{"published", p.K},
            {"law", measured_json(s.spin.K_law.value, s.bootstrap.K_law, p.K)},
            {"vline", measured_json(s.spin.K_vline.value, s.bootstrap.K_vline, p.K)}}},
          {"cstar",
           {{"published", p.cstar},
            {"law", measured_json(s.spin.cstar_law.value, s.bootstrap.cstar_law, p.cstar)},
            {"vline", measured_json(s.spin.cstar_vline.value, s.bootstrap.cstar_vline, p.cstar)}}},
          {"oblique", oblique},
          {"qstar_per_group", groups},
          {"note",
           "METHOD.md gives the study's K, c* and (alpha, A), not its per-group Q*_RD: this campaign's "
           "Q*_RD per group is listed with its interval, without a published value beside it"}};
}

std::string simd_targets_mixed(const std::vector<sweep::OutcomeRow>& rows) {
  std::map<std::string, int> n;
  for (const auto& r : rows)
    if (!r.simd_target.empty()) ++n[r.simd_target];
  if (n.size() < 2) return "";
  std::vector<std::string> parts;
  for (const auto& [t, k] : n) parts.push_back(fmt::format("{}: {}", t, k));
  return fmt::format("the runs ran on {} SIMD targets ({} runs): their piles differ (docs/sweep.md, \"SIMD "
                     "targets\"), so replicas of one index are not the same target everywhere",
                     n.size(), fmt::join(parts, ", "));
}

Summary summary_compute(const std::vector<sweep::OutcomeRow>& rows, const std::string& campaign,
                        const BootstrapOptions& bootstrap) {
  if (rows.empty())
    throw std::invalid_argument("no outcomes to analyse" +
                                (campaign.empty() ? std::string() : " in campaign '" + campaign + "'"));
  Summary s;
  s.campaign = campaign;
  // A done case without an outcome value cannot be fitted: said, then left out.
  std::vector<sweep::OutcomeRow> usable;
  for (const auto& r : rows) {
    if (std::isfinite(r.M_LR_over_M_tot) && std::isfinite(r.v_imp_mps) && r.v_imp_mps > 0)
      usable.push_back(r);
    else
      s.warnings.push_back(
          fmt::format("case {} (b={:g} delta={:g} v={:g}) has no usable M_LR/M_tot or v_imp: left "
                      "out",
                      r.case_id, r.b, r.delta_deg, r.v_imp_mps));
  }
  if (usable.empty()) throw std::invalid_argument("no outcome with a value to analyse");
  s.bodies = bodies_derive(bodies_resolve(usable, s.warnings));
  s.groups = groups_from_outcomes(usable);
  for (const auto& g : s.groups) {
    s.fits.push_back(group_fit(g, s.bodies));
    const auto& f = s.fits.back();
    if (!f.vline.warning.empty()) s.warnings.push_back(group_key_label(g.key) + ", line: " + f.vline.warning);
    if (!f.law.warning.empty()) s.warnings.push_back(group_key_label(g.key) + ", law: " + f.law.warning);
  }
  for (const auto& g : s.groups) s.points.push_back(group_points(g));
  s.spin = spin_fit(s.fits, s.bodies);
  s.oblique = oblique_fit_all(s.groups, s.fits, s.spin.K_law.value, s.bodies);
  s.bootstrap = bootstrap_compute(s.groups, s.bodies, bootstrap, &s.oblique);
  s.one_target = one_target_K(s.groups, s.bodies);
  for (const auto& w : s.spin.warnings) s.warnings.push_back("spin: " + w);
  if (!s.spin.K_vline.warning.empty()) s.warnings.push_back("K (line): " + s.spin.K_vline.warning);
  if (!s.spin.K_law.warning.empty()) s.warnings.push_back("K (law): " + s.spin.K_law.warning);
  // An interval that reaches a specific energy <= 0, or a K interval wider than K's physical range (0 for no
  // spin effect, 1 for no strength left at break-up), says the value is not resolved: said, not left to read.
  for (std::size_t gi = 0; gi < s.groups.size() && gi < s.bootstrap.vline.size(); ++gi)
    for (const auto& [name, ci] :
         {std::pair{"line", s.bootstrap.vline[gi]}, std::pair{"law", s.bootstrap.law[gi]}})
      if (ci.lo <= 0)
        s.warnings.push_back(fmt::format("{}, {}: the 95% interval [{:.4g}, {:.4g}] J/kg reaches Q* <= 0: Q* "
                                         "not resolved",
                                         group_key_label(s.groups[gi].key), name, ci.lo, ci.hi));
  for (const auto& [name, ci] : {std::pair{"line", s.bootstrap.K_vline}, std::pair{"law", s.bootstrap.K_law}})
    if (ci.hi - ci.lo > 1.0)
      s.warnings.push_back(
          fmt::format("K ({}): the 95% interval [{:.4g}, {:.4g}] is wider than K's range 0-1: K "
                      "not resolved",
                      name, ci.lo, ci.hi));
  // A value most resamples cannot give (their M_LR(v) never crosses 0.5) has no interval: said, and flagged.
  for (std::size_t gi = 0; gi < s.groups.size() && gi < s.bootstrap.vline_finite.size(); ++gi)
    for (const auto& [name, fraction, value] :
         {std::tuple{"line", s.bootstrap.vline_finite[gi], s.fits[gi].vline.value_J_kg},
          std::tuple{"law", s.bootstrap.law_finite[gi], s.fits[gi].law.value_J_kg}})
      if (fraction < kResolvedFraction && std::isfinite(value))
        s.warnings.push_back(fmt::format("{}, {}: {:.0f}% of the bootstrap resamples give no Q*_RD: Q* not "
                                         "resolved, no interval",
                                         group_key_label(s.groups[gi].key), name, 100 * (1 - fraction)));
  for (const auto& [name, fraction, value] :
       {std::tuple{"line", s.bootstrap.K_vline_finite, s.spin.K_vline.value},
        std::tuple{"law", s.bootstrap.K_law_finite, s.spin.K_law.value}})
    if (fraction < kResolvedFraction && std::isfinite(value))
      s.warnings.push_back(
          fmt::format("K ({}): {:.0f}% of the bootstrap resamples give no K: K not resolved, "
                      "no interval",
                      name, 100 * (1 - fraction)));
  for (const auto& o : s.oblique)
    for (const auto& w : o.warnings) s.warnings.push_back("oblique: " + w);
  if (const auto w = simd_targets_mixed(usable); !w.empty()) s.warnings.push_back(w);
  return s;
}

namespace {

nlohmann::json spread_json(const Spread& s) {
  return {{"mean", json_number(s.mean)}, {"sd", json_number(s.sd)}, {"n", s.n}};
}

// Null without replicas.
nlohmann::json one_target_json(const OneTargetK& o) {
  if (o.targets.empty()) return nullptr;
  nlohmann::json targets = nlohmann::json::array();
  for (const auto& t : o.targets)
    targets.push_back(
        {{"replica", t.replica}, {"K_vline", json_number(t.K_vline)}, {"K_law", json_number(t.K_law)}});
  return {{"K_vline", spread_json(o.vline)},
          {"K_law", spread_json(o.law)},
          {"targets", targets},
          {"note", "K fitted to each replica's runs alone: sd is the scatter of a study with one target "
                   "and this design (the study's own design had one pile)"}};
}

} // namespace

std::vector<sweep::FitRow> summary_fit_rows(const Summary& s, const std::string& setting) {
  std::vector<sweep::FitRow> rows;
  const auto add = [&](sweep::FitRow r, double value, double stderr_, const Interval& ci, long long n) {
    r.setting = setting;
    r.value = value;
    r.stderr_ = stderr_;
    r.ci_lo = ci.lo;
    r.ci_hi = ci.hi;
    r.n_runs = n;
    rows.push_back(std::move(r));
  };
  for (std::size_t gi = 0; gi < s.fits.size(); ++gi) {
    const GroupFit& f = s.fits[gi];
    sweep::FitRow r;
    r.b = f.key.b;
    r.delta_deg = f.key.delta_deg;
    r.P_spin_h = f.key.P_spin_h;
    const auto n = static_cast<long long>(f.n);
    r.estimator = "qstar_vline";
    add(r, f.vline.value_J_kg, f.vline.std_error_J_kg, at(s.bootstrap.vline, gi), n);
    r.estimator = "qstar_law";
    add(r, f.law.value_J_kg, f.law.std_error_J_kg, at(s.bootstrap.law, gi), n);
  }
  long long runs = 0;
  for (const auto& g : s.groups) runs += static_cast<long long>(g.rows.size());
  const auto campaign_wide = [&](const char* name, double value, double stderr_, const Interval& ci) {
    sweep::FitRow r;
    r.estimator = name;
    add(r, value, stderr_, ci, runs);
  };
  campaign_wide("K_vline", s.spin.K_vline.value, s.spin.K_vline.std_error, s.bootstrap.K_vline);
  campaign_wide("K_law", s.spin.K_law.value, s.spin.K_law.std_error, s.bootstrap.K_law);
  campaign_wide("cstar_vline", s.spin.cstar_vline.value, s.spin.cstar_vline.std_error,
                s.bootstrap.cstar_vline);
  campaign_wide("cstar_law", s.spin.cstar_law.value, s.spin.cstar_law.std_error, s.bootstrap.cstar_law);
  for (const auto& o : s.oblique) {
    sweep::FitRow r;
    r.b = o.abs_b;
    r.delta_deg = o.delta_deg;
    r.estimator = "alpha";
    add(r, o.constrained.alpha, not_a_number, o.constrained.alpha_ci95, static_cast<long long>(o.n_points));
    r.estimator = "A";
    add(r, o.constrained.A, not_a_number, o.constrained.A_ci95, static_cast<long long>(o.n_points));
  }
  return rows;
}

nlohmann::json summary_to_json(const Summary& s) {
  const auto& d = s.bodies;
  nlohmann::json j;
  j["campaign"] = s.campaign;
  j["bodies"] = {{"M_t_kg", d.bodies.M_t_kg}, {"R_t_m", d.bodies.R_t_m},
                 {"M_p_kg", d.bodies.M_p_kg}, {"R_p_m", d.bodies.R_p_m},
                 {"M_tot_kg", d.M_tot_kg},    {"mu_kg", d.mu_kg},
                 {"R_C1_m", d.R_C1_m},        {"omega_crit_rad_s", d.omega_crit_rad_s}};
  j["groups"] = nlohmann::json::array();
  for (std::size_t gi = 0; gi < s.fits.size(); ++gi) {
    const auto& f = s.fits[gi];
    nlohmann::json pts = nlohmann::json::array();
    if (gi < s.points.size())
      for (const auto& p : s.points[gi])
        pts.push_back({{"v_imp_mps", p.v_imp_mps}, {"n", p.n}, {"mean", p.mean}, {"sd", json_number(p.sd)}});
    j["groups"].push_back({{"b", f.key.b},
                           {"delta_deg", f.key.delta_deg},
                           {"P_spin_h", json_number(f.key.P_spin_h)},
                           {"n", f.n},
                           {"qstar_vline", qstar_json(f.vline, at(s.bootstrap.vline, gi), f.n,
                                                      finite_at(s.bootstrap.vline_finite, gi))},
                           {"qstar_law", qstar_json(f.law, at(s.bootstrap.law, gi), f.n,
                                                    finite_at(s.bootstrap.law_finite, gi))},
                           // The universal-law fit's residual: the study's "deviation from the law".
                           {"max_residual", json_number(f.law.max_residual)},
                           {"points", pts}});
  }
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t k = 0; k < s.spin.points.size(); ++k) {
    const SpinPoint& p = s.spin.points[k];
    points.push_back({{"b", p.key.b},
                      {"delta_deg", p.key.delta_deg},
                      {"P_spin_h", json_number(p.key.P_spin_h)},
                      {"omega_ratio_sq", p.omega_ratio_sq},
                      {"ratio_vline", json_number(p.ratio_vline)},
                      {"ratio_vline_err", json_number(p.ratio_vline_err)},
                      {"ratio_vline_ci95", interval_json(at(s.bootstrap.spin_ratio_vline, k))},
                      {"ratio_law", json_number(p.ratio_law)},
                      {"ratio_law_err", json_number(p.ratio_law_err)},
                      {"ratio_law_ci95", interval_json(at(s.bootstrap.spin_ratio_law, k))},
                      {"in_K_fit", p.in_K_fit}});
  }
  j["spin"] = {{"K_vline", K_json(s.spin.K_vline, s.bootstrap.K_vline, s.bootstrap.K_vline_finite)},
               {"K_law", K_json(s.spin.K_law, s.bootstrap.K_law, s.bootstrap.K_law_finite)},
               {"cstar_vline",
                {{"value", json_number(s.spin.cstar_vline.value)},
                 {"stderr", json_number(s.spin.cstar_vline.std_error)},
                 {"ci95", interval_json(s.bootstrap.cstar_vline)}}},
               {"cstar_law",
                {{"value", json_number(s.spin.cstar_law.value)},
                 {"stderr", json_number(s.spin.cstar_law.std_error)},
                 {"ci95", interval_json(s.bootstrap.cstar_law)}}},
               {"weighting", "unweighted least squares through 1 at omega = 0"},
               {"points", points},
               {"one_target", one_target_json(s.one_target)}};
  j["oblique"] = nlohmann::json::array();
  for (const auto& o : s.oblique)
    j["oblique"].push_back({{"abs_b", o.abs_b},
                            {"delta_deg", o.delta_deg},
                            {"alpha_geom", json_number(o.alpha_geom)},
                            {"n_points", o.n_points},
                            {"recipe", kRecipeMethod},
                            {"free", best_json(o.free)},
                            {"constrained", best_json(o.constrained)},
                            {"degeneracy", degeneracy_json(o)},
                            {"per_group_qstar", per_group_json(o)},
                            {"warnings", o.warnings}});
  if (const auto pub = published_json(s); !pub.is_null()) j["published"] = pub;
  j["bootstrap"] = {{"resamples", s.bootstrap.resamples},
                    {"seed", s.bootstrap.seed},
                    {"unit", s.bootstrap.unit},
                    {"interval", "percentile, 2.5% and 97.5%"}};
  j["chi2_definition"] =
      "sum over the oblique points of (M_LR/M^A_tot - (1 - 0.5 Q^A_R/Q*_ref))^2, unit weights, "
      "Q*_ref = law-estimator Q* of the head-on (b = 0) group of the same delta and spin";
  j["warnings"] = s.warnings;
  j["figures"] = nlohmann::json::array();
  for (const auto& f : s.figures)
    j["figures"].push_back({{"kind", f.kind},
                            {"png", f.png},
                            {"csv", f.csv},
                            {"written", f.written},
                            {"note", f.note.empty() ? nlohmann::json(nullptr) : nlohmann::json(f.note)}});
  return j;
}

std::string summary_to_markdown(const Summary& s) {
  const auto& d = s.bodies;
  std::string md =
      fmt::format("# Analysis{}\n\n", s.campaign.empty() ? "" : " of campaign `" + s.campaign + "`");
  md += "## Bodies\n\n| M_t (kg) | R_t (m) | M_p (kg) | R_p (m) | M_tot (kg) | R_C1 (m) | omega_crit (rad/s) "
        "|\n"
        "|---|---|---|---|---|---|---|\n";
  md +=
      fmt::format("| {:.4g} | {:.4g} | {:.4g} | {:.4g} | {:.4g} | {:.4g} | {:.4g} |\n\n", d.bodies.M_t_kg,
                  d.bodies.R_t_m, d.bodies.M_p_kg, d.bodies.R_p_m, d.M_tot_kg, d.R_C1_m, d.omega_crit_rad_s);
  md +=
      "## Q*_RD per group (J/kg)\n\n"
      "`*`: extrapolated (fewer than 2 points, or the line crosses M_LR/M_tot = 0.5 outside the speeds run), "
      "or not resolved (fewer than 90% of the bootstrap resamples give a value); see Warnings.\n\n"
      "Value ± regression stderr, then the bootstrap 95% interval [lo, hi] (" +
      s.bootstrap.unit + " resampled, " + std::to_string(s.bootstrap.resamples) +
      " resamples).\n\n"
      "| b | delta (deg) | P_spin (h) | n | Q* line (study) | v* (m/s) | Q* universal law | max residual "
      "(law) |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (std::size_t gi = 0; gi < s.fits.size(); ++gi) {
    const auto& f = s.fits[gi];
    md += fmt::format("| {:g} | {:g} | {} | {} | {}{} | {} | {}{} | {} |\n", f.key.b, f.key.delta_deg,
                      P_label(f.key.P_spin_h), f.n,
                      value_pm(f.vline.value_J_kg, f.vline.std_error_J_kg, flagged_vline(s, gi)),
                      ci_text(at(s.bootstrap.vline, gi)), or_dash(f.vline.v_star_mps, "{:.3f}"),
                      value_pm(f.law.value_J_kg, f.law.std_error_J_kg, flagged_law(s, gi)),
                      ci_text(at(s.bootstrap.law, gi)), or_dash(f.law.max_residual, "{:.3f}"));
  }
  md += "\n## Spin (head-on equatorial groups)\n\n"
        "Q*_rot/Q*_norot = 1 - K (omega/omega_crit)^2, unweighted least squares through 1; stderr = the "
        "larger of "
        "the residual and the propagated standard error.\n\n"
        "| estimator | K | groups | max deviation | c* |\n|---|---|---|---|---|\n";
  md += fmt::format(
      "| line (study) | {}{} | {} | {} | {}{} |\n",
      value_pm(s.spin.K_vline.value, s.spin.K_vline.std_error, flagged_K(s, true)),
      ci_text(s.bootstrap.K_vline), s.spin.K_vline.n_groups, or_dash(s.spin.K_vline.max_deviation, "{:.3f}"),
      value_pm(s.spin.cstar_vline.value, s.spin.cstar_vline.std_error), ci_text(s.bootstrap.cstar_vline));
  md += fmt::format(
      "| universal law | {}{} | {} | {} | {}{} |\n",
      value_pm(s.spin.K_law.value, s.spin.K_law.std_error, flagged_K(s, false)), ci_text(s.bootstrap.K_law),
      s.spin.K_law.n_groups, or_dash(s.spin.K_law.max_deviation, "{:.3f}"),
      value_pm(s.spin.cstar_law.value, s.spin.cstar_law.std_error), ci_text(s.bootstrap.cstar_law));
  if (!s.spin.points.empty()) {
    md +=
        "\n| b | delta (deg) | P_spin (h) | (omega/omega_crit)^2 | ratio (line) | ratio (law) | in K fit |\n"
        "|---|---|---|---|---|---|---|\n";
    for (std::size_t k = 0; k < s.spin.points.size(); ++k) {
      const SpinPoint& p = s.spin.points[k];
      md += fmt::format("| {:g} | {:g} | {} | {:.4f} | {}{} | {}{} | {} |\n", p.key.b, p.key.delta_deg,
                        P_label(p.key.P_spin_h), p.omega_ratio_sq, value_pm(p.ratio_vline, p.ratio_vline_err),
                        ci_text(at(s.bootstrap.spin_ratio_vline, k)), value_pm(p.ratio_law, p.ratio_law_err),
                        ci_text(at(s.bootstrap.spin_ratio_law, k)), p.in_K_fit ? "yes" : "no");
    }
  }
  if (!s.one_target.targets.empty())
    md += fmt::format(
        "\nOne target's K (each of {} replicas fitted alone; the scatter of a one-target study of "
        "this design): line {} +- {} sd, law {} +- {} sd.\n",
        s.one_target.targets.size(), or_dash(s.one_target.vline.mean, "{:.3f}"),
        or_dash(s.one_target.vline.sd, "{:.3f}"), or_dash(s.one_target.law.mean, "{:.3f}"),
        or_dash(s.one_target.law.sd, "{:.3f}"));
  md += "\n## Oblique impacts\n\n**Recipe 1 (" + std::string(kRecipeMethod) +
        ").** chi^2 = sum_i (M_LR,i/M^A_tot - (1 - 0.5 Q^A_R,i/Q*_ref(P_i)))^2, unit weights. [lo, hi]: "
        "bootstrap 95% interval (replicas resampled jointly for the head-on reference and the oblique "
        "points); profile: chi^2_min + 3.84 s^2, s^2 = chi^2_min(free)/(n - 2).\n\n"
        "| abs b | delta (deg) | points | alpha_geom | fit | alpha [95%] | alpha profile | A [95%] | A "
        "profile | "
        "chi^2 | rms residual |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& o : s.oblique)
    for (const auto& [label, b] : {std::pair<const char*, const ObliqueBest*>{"free", &o.free},
                                   std::pair<const char*, const ObliqueBest*>{"constrained", &o.constrained}})
      md += fmt::format("| {:g} | {:g} | {} | {} | {} | {}{} | {} | {}{} | {} | {} | {} |\n", o.abs_b,
                        o.delta_deg, o.n_points, or_dash(o.alpha_geom, "{:.4f}"), label,
                        or_dash(b->alpha, "{:.4f}"), ci_text(b->alpha_ci95), ci_text(b->alpha_profile95),
                        or_dash(b->A, "{:.4f}"), ci_text(b->A_ci95), ci_text(b->A_profile95),
                        or_dash(b->chi2, "{:.3g}"), or_dash(b->rms_residual, "{:.3f}"));
  if (!s.oblique.empty())
    md += "\n*Degeneracy* (free fit): over the bootstrap's minima, corr(alpha, A), the sds and the major "
          "axis (slope dA/dalpha, sd along / across); on the chi^2 map, the region below chi^2_min + 5.99 "
          "s^2: its alpha and A extent, direction, length and width (`edge`: it reaches the map's edge).\n\n"
          "| abs b | corr | sd alpha | sd A | major slope | sd major / minor | valley alpha | valley A | "
          "valley slope | length / width |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& o : s.oblique)
    md += fmt::format("| {:g} | {} | {} | {} | {} | {} / {} | {} | {} | {} | {} / {}{} |\n", o.abs_b,
                      or_dash(o.spread.corr_alpha_A, "{:.3f}"), or_dash(o.spread.sd_alpha, "{:.3f}"),
                      or_dash(o.spread.sd_A, "{:.3f}"), or_dash(o.spread.major_slope_dA_dalpha, "{:.3f}"),
                      or_dash(o.spread.sd_major, "{:.3f}"), or_dash(o.spread.sd_minor, "{:.3f}"),
                      ci_text(o.valley.alpha), ci_text(o.valley.A),
                      or_dash(o.valley.slope_dA_dalpha, "{:.3f}"), or_dash(o.valley.length, "{:.3f}"),
                      or_dash(o.valley.width, "{:.3f}"), o.valley.touches_box ? " (edge)" : "");
  if (!s.oblique.empty())
    md +=
        "\n**Recipe 2 (" + std::string(kRecipePerGroup) +
        ").** Intervals: the same replica bootstrap. rms residual: the groups' own law fits, n - groups "
        "dof (recipe 1's free fit: n - 2).\n\n"
        "| b | delta (deg) | P_spin (h) | runs | Q* law (own) [95%] | Q* line (own) [95%] | Q* law head-on | "
        "ratio law [95%] | ratio line [95%] |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& o : s.oblique) {
    for (const auto& q : o.per_group)
      md += fmt::format("| {:g} | {:g} | {} | {} | {}{} | {}{} | {} | {}{} | {}{} |\n", q.key.b,
                        q.key.delta_deg, P_label(q.key.P_spin_h), q.n_runs, or_dash(q.qstar_law),
                        ci_text(q.qstar_law_ci95), or_dash(q.qstar_vline), ci_text(q.qstar_vline_ci95),
                        or_dash(q.qstar_ref_law), or_dash(q.ratio_law, "{:.3f}"), ci_text(q.ratio_law_ci95),
                        or_dash(q.ratio_vline, "{:.3f}"), ci_text(q.ratio_vline_ci95));
    md += fmt::format("| abs b {:g} | | | | geometric mean ratio (law) {}{} | | | rms residual {} (recipe 1 "
                      "free: {}) | |\n",
                      o.abs_b, or_dash(o.ratio_law_mean, "{:.3f}"), ci_text(o.ratio_law_mean_ci95),
                      or_dash(o.per_group_rms_residual, "{:.3f}"), or_dash(o.free.rms_residual, "{:.3f}"));
  }
  if (const auto pub = published_json(s); !pub.is_null()) {
    const auto row = [](const char* what, double published, const nlohmann::json& m) {
      const auto& ci = m["ci95"];
      return fmt::format(
          "| {} | {:g} | {} | {} | {} |\n", what, published,
          m["value"].is_number() ? fmt::format("{:.4g}", m["value"].get<double>()) : "-",
          ci.is_array() ? fmt::format("[{:.4g}, {:.4g}]", ci[0].get<double>(), ci[1].get<double>()) : "-",
          m["published_in_ci95"].is_boolean() ? (m["published_in_ci95"].get<bool>() ? "yes" : "no") : "-");
    };
    md +=
        "\n## The published study (" + pub["study"].get<std::string>() + ")\n\n" +
        pub["why"].get<std::string>() +
        ". This campaign's numbers with their bootstrap 95% intervals beside the published ones.\n\n"
        "| quantity | published | this campaign | 95% interval | published inside |\n|---|---|---|---|---|\n";
    md += row("K (line, the study's estimator)", kPublished.K, pub["K"]["vline"]);
    md += row("K (universal law)", kPublished.K, pub["K"]["law"]);
    md += row("c* (line)", kPublished.cstar, pub["cstar"]["vline"]);
    md += row("c* (law)", kPublished.cstar, pub["cstar"]["law"]);
    for (const auto& o : pub["oblique"])
      if (!o["measured_constrained"].is_null()) {
        md += row(fmt::format("alpha, |b| = {:g} (constrained)", o["abs_b"].get<double>()).c_str(),
                  o["alpha"].get<double>(), o["measured_constrained"]["alpha"]);
        md += row(fmt::format("A, |b| = {:g} (constrained)", o["abs_b"].get<double>()).c_str(),
                  o["A"].get<double>(), o["measured_constrained"]["A"]);
      }
    md += "\nQ*_RD per group: the table above (" + pub["note"].get<std::string>() + ").\n";
  }
  if (!s.figures.empty()) {
    md += "\n## Figures\n\n";
    for (const auto& f : s.figures)
      md += f.written ? fmt::format("- {}: `{}` (data `{}`)\n", f.kind, f.png, f.csv)
                      : fmt::format("- {}: not drawn: {}\n", f.kind, f.note);
  }
  md += "\n## Warnings\n\n";
  if (s.warnings.empty()) md += "None.\n";
  for (const auto& w : s.warnings) md += "- " + w + "\n";
  return md;
}

std::string summary_to_terminal(const Summary& s) {
  std::string t = fmt::format("{:>6} {:>6} {:>6} {:>3}  {:>22}  {:>22}  {:>8}\n", "b", "delta", "P_h", "n",
                              "Q*_line (J/kg)", "Q*_law (J/kg)", "max_res");
  for (std::size_t gi = 0; gi < s.fits.size(); ++gi) {
    const auto& f = s.fits[gi];
    t += fmt::format("{:>6g} {:>6g} {:>6} {:>3}  {:>22}  {:>22}  {:>8}\n", f.key.b, f.key.delta_deg,
                     P_label(f.key.P_spin_h), f.n,
                     value_pm(f.vline.value_J_kg, f.vline.std_error_J_kg, flagged_vline(s, gi)),
                     value_pm(f.law.value_J_kg, f.law.std_error_J_kg, flagged_law(s, gi)),
                     or_dash(f.law.max_residual, "{:.3f}"));
  }
  for (std::size_t gi = 0; gi < s.fits.size(); ++gi)
    if (!ci_text(at(s.bootstrap.law, gi)).empty() || !ci_text(at(s.bootstrap.vline, gi)).empty())
      t += fmt::format("  {}: 95% interval Q*_line{}  Q*_law{}  ({} runs)\n", group_key_label(s.fits[gi].key),
                       ci_text(at(s.bootstrap.vline, gi)), ci_text(at(s.bootstrap.law, gi)), s.fits[gi].n);
  t += fmt::format("K (line) = {}{}   c* (line) = {}{}\n",
                   value_pm(s.spin.K_vline.value, s.spin.K_vline.std_error, flagged_K(s, true)),
                   ci_text(s.bootstrap.K_vline),
                   value_pm(s.spin.cstar_vline.value, s.spin.cstar_vline.std_error),
                   ci_text(s.bootstrap.cstar_vline));
  t += fmt::format("K (law)  = {}{}   c* (law)  = {}{}\n",
                   value_pm(s.spin.K_law.value, s.spin.K_law.std_error, flagged_K(s, false)),
                   ci_text(s.bootstrap.K_law), value_pm(s.spin.cstar_law.value, s.spin.cstar_law.std_error),
                   ci_text(s.bootstrap.cstar_law));
  if (!s.one_target.targets.empty() && std::isfinite(s.one_target.vline.sd))
    t +=
        fmt::format("one target's K (each replica alone): line {:.3f} sd {:.3f}, law {} sd {} ({} targets)\n",
                    s.one_target.vline.mean, s.one_target.vline.sd, or_dash(s.one_target.law.mean, "{:.3f}"),
                    or_dash(s.one_target.law.sd, "{:.3f}"), s.one_target.targets.size());
  t += fmt::format("[lo, hi]: bootstrap 95% interval ({}, {} resamples)\n", s.bootstrap.unit,
                   s.bootstrap.resamples);
  for (const auto& o : s.oblique)
    t += fmt::format(
        "|b|={:g} delta={:g}: alpha_geom {}  free (alpha, A) = ({}, {}) chi2 {}  constrained ({}, {}) "
        "chi2 {}\n",
        o.abs_b, o.delta_deg, or_dash(o.alpha_geom, "{:.3f}"), or_dash(o.free.alpha, "{:.3f}"),
        or_dash(o.free.A, "{:.3f}"), or_dash(o.free.chi2, "{:.3g}"), or_dash(o.constrained.alpha, "{:.3f}"),
        or_dash(o.constrained.A, "{:.3f}"), or_dash(o.constrained.chi2, "{:.3g}"));
  for (const auto& o : s.oblique) {
    t += fmt::format("  |b|={:g}: 95% free alpha{} A{} (corr {}), constrained alpha{} A{}; per-group Q* "
                     "ratio (law, geometric mean) {}{}\n",
                     o.abs_b, ci_text(o.free.alpha_ci95), ci_text(o.free.A_ci95),
                     or_dash(o.spread.corr_alpha_A, "{:.2f}"), ci_text(o.constrained.alpha_ci95),
                     ci_text(o.constrained.A_ci95), or_dash(o.ratio_law_mean, "{:.3f}"),
                     ci_text(o.ratio_law_mean_ci95));
  }
  if (published_applies(s.campaign))
    t += fmt::format("published ({}): K = {:g}, c* = {:g} (summary.md compares)\n", kPublished.study,
                     kPublished.K, kPublished.cstar);
  if (!s.warnings.empty())
    t += fmt::format("{} warning(s) (* = extrapolated or not resolved), see summary.md\n", s.warnings.size());
  return t;
}

} // namespace rubble::analysis
