#include "analysis/summary.hpp"

#include <cmath>
#include <fmt/format.h>
#include <stdexcept>

namespace rubble::analysis {
namespace {

bool bodies_equal(const sweep::Bodies& a, const sweep::Bodies& b) {
  const auto close = [](double x, double y) {
    return std::abs(x - y) <= 1e-9 * std::max(std::abs(x), std::abs(y));
  };
  return close(a.M_t_kg, b.M_t_kg) && close(a.R_t_m, b.R_t_m) && close(a.M_p_kg, b.M_p_kg) &&
         close(a.R_p_m, b.R_p_m);
}

bool bodies_missing(const sweep::Bodies& b) {
  return !(b.M_t_kg > 0 && b.M_p_kg > 0 && b.R_t_m > 0 && b.R_p_m > 0);
}

sweep::Bodies bodies_resolve(const std::vector<sweep::OutcomeRow>& rows, std::vector<std::string>& warnings) {
  const sweep::OutcomeRow* first = nullptr;
  for (const auto& r : rows) {
    if (bodies_missing(r.bodies)) continue;
    if (!first) {
      first = &r;
    } else if (!bodies_equal(first->bodies, r.bodies)) {
      warnings.push_back(fmt::format("case {} has other bodies than case {}: all fits use the latter's",
                                     r.case_id, first->case_id));
      break;
    }
  }
  if (first) return first->bodies;
  warnings.push_back("no row records its bodies: using the study's (METHOD 1)");
  return bodies_default();
}

nlohmann::json interval_json(const Interval& i) {
  if (!std::isfinite(i.lo) || !std::isfinite(i.hi)) return nullptr;
  return nlohmann::json::array({i.lo, i.hi});
}

nlohmann::json qstar_json(const QstarFit& f, const Interval& ci, std::size_t n_runs) {
  nlohmann::json j{{"value", json_number(f.value_J_kg)},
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

nlohmann::json K_json(const KFit& k, const Interval& ci) {
  return {{"value", json_number(k.value)},
          {"stderr", json_number(k.std_error)},
          {"ci95", interval_json(ci)},
          {"stderr_residual", json_number(k.std_error_residual)},
          {"stderr_propagated", json_number(k.std_error_propagated)},
          {"max_deviation", json_number(k.max_deviation)},
          {"n_groups", k.n_groups},
          {"warning", k.warning.empty() ? nlohmann::json(nullptr) : nlohmann::json(k.warning)}};
}

nlohmann::json best_json(const ObliqueBest& b) {
  return {{"alpha", json_number(b.alpha)}, {"A", json_number(b.A)}, {"chi2", json_number(b.chi2)}};
}

// "1.234e+03 +- 5.6e+01", "-" for missing, a trailing "*" for flagged estimates.
std::string value_pm(double v, double e, bool flagged = false) {
  if (!std::isfinite(v)) return "-";
  std::string s = std::isfinite(e) ? fmt::format("{:.4g} ± {:.2g}", v, e) : fmt::format("{:.4g} ± ?", v);
  return flagged ? s + " *" : s;
}

// Group gi's interval; none when the summary was built without a bootstrap.
Interval at(const std::vector<Interval>& v, std::size_t gi) {
  return gi < v.size() ? v[gi] : Interval{};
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

} // namespace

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
  s.bootstrap = bootstrap_compute(s.groups, s.bodies, bootstrap);
  if (!s.spin.K_vline.warning.empty()) s.warnings.push_back("K (line): " + s.spin.K_vline.warning);
  if (!s.spin.K_law.warning.empty()) s.warnings.push_back("K (law): " + s.spin.K_law.warning);
  s.oblique = oblique_fit_all(s.groups, s.fits, s.spin.K_law.value, s.bodies);
  for (const auto& o : s.oblique)
    for (const auto& w : o.warnings) s.warnings.push_back("oblique: " + w);
  return s;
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
                           {"qstar_vline", qstar_json(f.vline, at(s.bootstrap.vline, gi), f.n)},
                           {"qstar_law", qstar_json(f.law, at(s.bootstrap.law, gi), f.n)},
                           // The universal-law fit's residual: the study's "deviation from the law".
                           {"max_residual", json_number(f.law.max_residual)},
                           {"points", pts}});
  }
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : s.spin.points)
    points.push_back({{"b", p.key.b},
                      {"delta_deg", p.key.delta_deg},
                      {"P_spin_h", json_number(p.key.P_spin_h)},
                      {"omega_ratio_sq", p.omega_ratio_sq},
                      {"ratio_vline", json_number(p.ratio_vline)},
                      {"ratio_vline_err", json_number(p.ratio_vline_err)},
                      {"ratio_law", json_number(p.ratio_law)},
                      {"ratio_law_err", json_number(p.ratio_law_err)},
                      {"in_K_fit", p.head_on_equatorial}});
  j["spin"] = {{"K_vline", K_json(s.spin.K_vline, s.bootstrap.K_vline)},
               {"K_law", K_json(s.spin.K_law, s.bootstrap.K_law)},
               {"cstar_vline",
                {{"value", json_number(s.spin.cstar_vline.value)},
                 {"stderr", json_number(s.spin.cstar_vline.std_error)},
                 {"ci95", interval_json(s.bootstrap.cstar_vline)}}},
               {"cstar_law",
                {{"value", json_number(s.spin.cstar_law.value)},
                 {"stderr", json_number(s.spin.cstar_law.std_error)},
                 {"ci95", interval_json(s.bootstrap.cstar_law)}}},
               {"weighting", "unweighted least squares through 1 at omega = 0"},
               {"points", points}};
  j["oblique"] = nlohmann::json::array();
  for (const auto& o : s.oblique)
    j["oblique"].push_back({{"abs_b", o.abs_b},
                            {"delta_deg", o.delta_deg},
                            {"alpha_geom", json_number(o.alpha_geom)},
                            {"n_points", o.n_points},
                            {"free", best_json(o.free)},
                            {"constrained", best_json(o.constrained)},
                            {"warnings", o.warnings}});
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
      "`*`: extrapolated (fewer than 2 points, or the points never cross M_LR/M_tot = 0.5); see Warnings.\n\n"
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
                      value_pm(f.vline.value_J_kg, f.vline.std_error_J_kg, f.vline.extrapolated),
                      ci_text(at(s.bootstrap.vline, gi)), or_dash(f.vline.v_star_mps, "{:.3f}"),
                      value_pm(f.law.value_J_kg, f.law.std_error_J_kg, f.law.extrapolated),
                      ci_text(at(s.bootstrap.law, gi)), or_dash(f.law.max_residual, "{:.3f}"));
  }
  md += "\n## Spin (head-on equatorial groups)\n\n"
        "Q*_rot/Q*_norot = 1 - K (omega/omega_crit)^2, unweighted least squares through 1; stderr = the "
        "larger of "
        "the residual and the propagated standard error.\n\n"
        "| estimator | K | groups | max deviation | c* |\n|---|---|---|---|---|\n";
  md += fmt::format(
      "| line (study) | {}{} | {} | {} | {}{} |\n", value_pm(s.spin.K_vline.value, s.spin.K_vline.std_error),
      ci_text(s.bootstrap.K_vline), s.spin.K_vline.n_groups, or_dash(s.spin.K_vline.max_deviation, "{:.3f}"),
      value_pm(s.spin.cstar_vline.value, s.spin.cstar_vline.std_error), ci_text(s.bootstrap.cstar_vline));
  md += fmt::format(
      "| universal law | {}{} | {} | {} | {}{} |\n", value_pm(s.spin.K_law.value, s.spin.K_law.std_error),
      ci_text(s.bootstrap.K_law), s.spin.K_law.n_groups, or_dash(s.spin.K_law.max_deviation, "{:.3f}"),
      value_pm(s.spin.cstar_law.value, s.spin.cstar_law.std_error), ci_text(s.bootstrap.cstar_law));
  if (!s.spin.points.empty()) {
    md +=
        "\n| b | delta (deg) | P_spin (h) | (omega/omega_crit)^2 | ratio (line) | ratio (law) | in K fit |\n"
        "|---|---|---|---|---|---|---|\n";
    for (const auto& p : s.spin.points)
      md += fmt::format("| {:g} | {:g} | {} | {:.4f} | {} | {} | {} |\n", p.key.b, p.key.delta_deg,
                        P_label(p.key.P_spin_h), p.omega_ratio_sq, value_pm(p.ratio_vline, p.ratio_vline_err),
                        value_pm(p.ratio_law, p.ratio_law_err), p.head_on_equatorial ? "yes" : "no");
  }
  md +=
      "\n## Oblique impacts\n\nchi^2 = sum_i (M_LR,i/M^A_tot - (1 - 0.5 Q^A_R,i/Q*_ref(P_i)))^2, unit "
      "weights.\n\n"
      "| abs b | delta (deg) | points | alpha_geom | free alpha | free A | free chi^2 | constrained alpha | "
      "constrained A | constrained chi^2 |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& o : s.oblique)
    md += fmt::format("| {:g} | {:g} | {} | {} | {} | {} | {} | {} | {} | {} |\n", o.abs_b, o.delta_deg,
                      o.n_points, or_dash(o.alpha_geom, "{:.4f}"), or_dash(o.free.alpha, "{:.4f}"),
                      or_dash(o.free.A, "{:.4f}"), or_dash(o.free.chi2, "{:.3g}"),
                      or_dash(o.constrained.alpha, "{:.4f}"), or_dash(o.constrained.A, "{:.4f}"),
                      or_dash(o.constrained.chi2, "{:.3g}"));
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
  for (const auto& f : s.fits)
    t += fmt::format("{:>6g} {:>6g} {:>6} {:>3}  {:>22}  {:>22}  {:>8}\n", f.key.b, f.key.delta_deg,
                     P_label(f.key.P_spin_h), f.n,
                     value_pm(f.vline.value_J_kg, f.vline.std_error_J_kg, f.vline.extrapolated),
                     value_pm(f.law.value_J_kg, f.law.std_error_J_kg, f.law.extrapolated),
                     or_dash(f.law.max_residual, "{:.3f}"));
  for (std::size_t gi = 0; gi < s.fits.size(); ++gi)
    if (!ci_text(at(s.bootstrap.law, gi)).empty() || !ci_text(at(s.bootstrap.vline, gi)).empty())
      t += fmt::format("  {}: 95% interval Q*_line{}  Q*_law{}  ({} runs)\n", group_key_label(s.fits[gi].key),
                       ci_text(at(s.bootstrap.vline, gi)), ci_text(at(s.bootstrap.law, gi)), s.fits[gi].n);
  t += fmt::format("K (line) = {}{}   c* (line) = {}{}\n",
                   value_pm(s.spin.K_vline.value, s.spin.K_vline.std_error), ci_text(s.bootstrap.K_vline),
                   value_pm(s.spin.cstar_vline.value, s.spin.cstar_vline.std_error),
                   ci_text(s.bootstrap.cstar_vline));
  t += fmt::format("K (law)  = {}{}   c* (law)  = {}{}\n",
                   value_pm(s.spin.K_law.value, s.spin.K_law.std_error), ci_text(s.bootstrap.K_law),
                   value_pm(s.spin.cstar_law.value, s.spin.cstar_law.std_error),
                   ci_text(s.bootstrap.cstar_law));
  t += fmt::format("[lo, hi]: bootstrap 95% interval ({}, {} resamples)\n", s.bootstrap.unit,
                   s.bootstrap.resamples);
  for (const auto& o : s.oblique)
    t += fmt::format(
        "|b|={:g} delta={:g}: alpha_geom {}  free (alpha, A) = ({}, {}) chi2 {}  constrained ({}, {}) "
        "chi2 {}\n",
        o.abs_b, o.delta_deg, or_dash(o.alpha_geom, "{:.3f}"), or_dash(o.free.alpha, "{:.3f}"),
        or_dash(o.free.A, "{:.3f}"), or_dash(o.free.chi2, "{:.3g}"), or_dash(o.constrained.alpha, "{:.3f}"),
        or_dash(o.constrained.A, "{:.3f}"), or_dash(o.constrained.chi2, "{:.3g}"));
  if (!s.warnings.empty())
    t += fmt::format("{} warning(s) (* = extrapolated), see summary.md\n", s.warnings.size());
  return t;
}

} // namespace rubble::analysis
