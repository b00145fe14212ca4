#include "analysis/ladder.hpp"

#include "solver/core/stats.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <set>

namespace rubble::analysis {
namespace {

bool number_parse(const std::string& s, double& x) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Key by key; numerically where both values are numbers.
bool setting_less(const std::map<std::string, std::string>& a, const std::map<std::string, std::string>& b) {
  auto ia = a.begin(), ib = b.begin();
  for (; ia != a.end() && ib != b.end(); ++ia, ++ib) {
    if (ia->first != ib->first) return ia->first < ib->first;
    double x = 0, y = 0;
    if (number_parse(ia->second, x) && number_parse(ib->second, y)) {
      if (x != y) return x < y;
    } else if (ia->second != ib->second) {
      return ia->second < ib->second;
    }
  }
  return ia == a.end() && ib != b.end();
}

std::string unquoted(const std::string& s) {
  return s.size() >= 2 && s.front() == '"' && s.back() == '"' ? s.substr(1, s.size() - 2) : s;
}

bool has_interval(const Interval& i) {
  return std::isfinite(i.lo) && std::isfinite(i.hi) && i.hi > i.lo;
}

std::string num(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{}", x);
}

std::string P_text(double P) {
  return std::isnan(P) ? "" : std::isinf(P) ? "inf" : fmt::format("{:g}", P);
}

std::string series_title(const LadderSeries& s) {
  const bool law = s.quantity.ends_with("_law");
  const std::string est = law ? "universal law" : "line (study)";
  if (s.quantity.starts_with("K_")) return "K, " + est;
  return fmt::format("Q*_RD P={}, {}", P_text(s.P_spin_h), est);
}

std::string ci_text(const Interval& i) {
  if (!std::isfinite(i.lo) || !std::isfinite(i.hi)) return "-";
  return fmt::format("[{:.4g}, {:.4g}]", i.lo, i.hi);
}

std::string or_dash(double x, const char* format = "{:.4g}") {
  return std::isfinite(x) ? fmt::format(fmt::runtime(format), x) : "-";
}

} // namespace

std::vector<Setting>
settings_split(const std::vector<sweep::OutcomeRow>& rows,
               const std::map<std::string, std::map<std::string, std::string>>& keys_by_case) {
  std::vector<Setting> out;
  for (const auto& r : rows) {
    const auto it = keys_by_case.find(r.case_id);
    const std::map<std::string, std::string> keys = it == keys_by_case.end() ? decltype(keys){} : it->second;
    auto s = std::find_if(out.begin(), out.end(), [&](const Setting& x) { return x.keys == keys; });
    if (s == out.end()) {
      out.push_back({keys, {}});
      s = out.end() - 1;
    }
    s->rows.push_back(r);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Setting& a, const Setting& b) { return setting_less(a.keys, b.keys); });
  return out;
}

std::string setting_label(const Setting& s) {
  if (s.keys.empty()) return "(no scene keys)";
  std::string out;
  for (const auto& [k, v] : s.keys) out += (out.empty() ? "" : " ") + k + "=" + unquoted(v);
  return out;
}

std::string setting_slug(const Setting& s) {
  if (s.keys.empty()) return "no-scene";
  std::string out;
  for (const auto& [k, v] : s.keys) out += (out.empty() ? "" : "_") + k + "-" + unquoted(v);
  for (char& c : out)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '.' && c != '+' && c != '-') c = '_';
  return out;
}

bool settings_form_ladder(const std::vector<Setting>& settings) {
  std::set<std::string> keys; // settings_split keeps only the keys that vary
  for (const auto& s : settings)
    for (const auto& [k, _] : s.keys) keys.insert(k);
  if (!keys.count("N_t")) return false;
  for (const auto& k : keys)
    if (k != "N_t" && k != "N_p") return false;
  if (!keys.count("N_p")) return true;
  double fraction = not_a_number;
  for (const auto& s : settings) {
    const auto nt = s.keys.find("N_t"), np = s.keys.find("N_p");
    if (nt == s.keys.end() || np == s.keys.end()) return false;
    const double N_t = std::stod(nt->second), N_p_raw = std::stod(np->second);
    const double N_p = N_p_raw == -1 ? std::floor(N_t / 10) : N_p_raw;
    const double f = N_p / N_t;
    if (std::isnan(fraction)) fraction = f;
    if (std::abs(f - fraction) > 1e-9 * fraction) return false;
  }
  return true;
}

Extrapolation extrapolate_inverse_cbrt(const std::vector<double>& N, const std::vector<double>& value,
                                       const std::vector<Interval>& ci95) {
  Extrapolation e;
  std::vector<double> x, y, w;
  for (std::size_t i = 0; i < N.size() && i < value.size() && i < ci95.size(); ++i) {
    if (!(N[i] > 0) || !std::isfinite(value[i]) || !has_interval(ci95[i])) continue;
    const double sigma = (ci95[i].hi - ci95[i].lo) / (2 * 1.96);
    x.push_back(std::pow(N[i], -1.0 / 3.0));
    y.push_back(value[i]);
    w.push_back(1 / (sigma * sigma));
  }
  e.n_rungs = x.size();
  if (x.size() < 2) {
    e.warning = fmt::format("{} rung(s) with a value and an interval: no extrapolation (needs 2)", x.size());
    return e;
  }
  const stats::LineFit line = stats::line_fit(x, y, w);
  if (!line.has_slope()) {
    e.warning = "every rung has the same N_t: no extrapolation";
    return e;
  }
  e.slope = line.slope;
  e.limit = line.intercept;
  e.chi2 = line.rss;
  e.dof = static_cast<int>(x.size()) - 2;
  // Known weights: s2 = 1.
  double se = std::sqrt(line.intercept_variance(1.0));
  double z = 1.96;
  if (e.dof >= 1 && e.chi2 / e.dof > 1) {
    se *= std::sqrt(e.chi2 / e.dof);
    z = stats::t_quantile(0.975, e.dof);
  }
  e.stderr_limit = se;
  e.limit_ci = {e.limit - z * se, e.limit + z * se};
  if (e.dof == 0)
    e.warning = "2 rungs: the line passes through both, nothing checks the N^(-1/3) form (chi^2 has 0 dof)";
  return e;
}

Ladder ladder_compute(const std::vector<std::pair<double, const Summary*>>& rungs_in) {
  Ladder L;
  auto rungs = rungs_in;
  std::sort(rungs.begin(), rungs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [N, _] : rungs) L.N_t.push_back(N);
  // Head-on equatorial spins present at any rung (no spin last, as the groups are sorted).
  std::vector<double> periods;
  for (const auto& [_, s] : rungs)
    for (const auto& g : s->groups)
      if (group_is_head_on_equatorial(g.key) && std::none_of(periods.begin(), periods.end(), [&](double P) {
            return group_key_equal({0, 90, P}, {0, 90, g.key.P_spin_h});
          }))
        periods.push_back(g.key.P_spin_h);
  std::sort(periods.begin(), periods.end());

  const auto finish = [&](LadderSeries& series) {
    std::vector<double> N, v;
    std::vector<Interval> ci;
    for (std::size_t i = 0; i < series.rungs.size(); ++i) {
      auto& r = series.rungs[i];
      N.push_back(r.N_t);
      v.push_back(r.value);
      ci.push_back(r.ci95);
      if (i > 0 && std::isfinite(series.rungs[i - 1].value) && series.rungs[i - 1].value != 0)
        r.rel_change = (r.value - series.rungs[i - 1].value) / series.rungs[i - 1].value;
    }
    series.fit = extrapolate_inverse_cbrt(N, v, ci);
    const double c = series.fit.limit;
    for (auto& r : series.rungs) r.holds_limit = std::isfinite(c) && r.ci95.lo <= c && c <= r.ci95.hi;
    // Walk down from the largest rung while the rungs hold the limit (a rung without this quantity, e.g. no
    // spinning group at that N_t, says nothing either way).
    for (std::size_t i = series.rungs.size(); i-- > 0;) {
      if (!std::isfinite(series.rungs[i].value)) continue;
      if (!series.rungs[i].holds_limit) break;
      series.converged_from_N_t = series.rungs[i].N_t;
    }
    if (!series.fit.warning.empty()) L.warnings.push_back(series_title(series) + ": " + series.fit.warning);
    L.series.push_back(std::move(series));
  };

  for (const char* est : {"law", "vline"}) {
    const bool law = std::string(est) == "law";
    for (double P : periods) {
      LadderSeries series;
      series.quantity = std::string("qstar_") + est;
      series.P_spin_h = P;
      for (const auto& [N, s] : rungs) {
        LadderRung r;
        r.N_t = N;
        for (std::size_t gi = 0; gi < s->groups.size() && gi < s->fits.size(); ++gi) {
          if (!group_is_head_on_equatorial(s->groups[gi].key) ||
              !group_key_equal(s->groups[gi].key, {0, 90, P}))
            continue;
          const auto& f = law ? s->fits[gi].law : s->fits[gi].vline;
          const auto& cis = law ? s->bootstrap.law : s->bootstrap.vline;
          r.value = f.value_J_kg;
          r.ci95 = gi < cis.size() ? cis[gi] : Interval{};
          r.n_runs = s->fits[gi].n;
        }
        series.rungs.push_back(r);
      }
      finish(series);
    }
  }
  for (const char* est : {"law", "vline"}) {
    const bool law = std::string(est) == "law";
    LadderSeries series;
    series.quantity = std::string("K_") + est;
    for (const auto& [N, s] : rungs) {
      LadderRung r;
      r.N_t = N;
      r.value = law ? s->spin.K_law.value : s->spin.K_vline.value;
      r.ci95 = law ? s->bootstrap.K_law : s->bootstrap.K_vline;
      r.sd_one_target = law ? s->one_target.law.sd : s->one_target.vline.sd;
      for (std::size_t gi = 0; gi < s->groups.size() && gi < s->fits.size(); ++gi)
        if (group_is_head_on_equatorial(s->groups[gi].key)) r.n_runs += s->fits[gi].n;
      series.rungs.push_back(r);
    }
    if (std::none_of(series.rungs.begin(), series.rungs.end(),
                     [](const LadderRung& r) { return std::isfinite(r.value); }))
      continue; // no spin pair at any rung
    finish(series);
  }
  return L;
}

nlohmann::json ladder_to_json(const Ladder& L) {
  nlohmann::json j;
  j["axis"] = "N_t";
  j["x"] = "N_t^(-1/3)";
  j["model"] =
      "value(N_t) = limit + slope N_t^(-1/3), weighted least squares, weights 1/sigma^2 with sigma = "
      "the rung's ci95 half-width / 1.96; limit ci95 = +- 1.96 stderr, or with chi2/dof > 1 +- "
      "t(dof) stderr sqrt(chi2/dof)";
  j["rungs_N_t"] = L.N_t;
  j["qstar"] = nlohmann::json::array();
  j["K"] = nlohmann::json::array();
  for (const auto& s : L.series) {
    nlohmann::json pts = nlohmann::json::array();
    const bool K = s.quantity.starts_with("K_");
    for (const auto& r : s.rungs) {
      nlohmann::json pt{
          {"N_t", r.N_t},       {"value", json_number(r.value)},           {"ci95", interval_json(r.ci95)},
          {"n_runs", r.n_runs}, {"rel_change", json_number(r.rel_change)}, {"holds_limit", r.holds_limit}};
      if (K) pt["sd_one_target"] = json_number(r.sd_one_target);
      pts.push_back(std::move(pt));
    }
    const auto& f = s.fit;
    nlohmann::json e{{"value", json_number(f.limit)},
                     {"stderr", json_number(f.stderr_limit)},
                     {"ci95", interval_json(f.limit_ci)},
                     {"slope", json_number(f.slope)},
                     {"chi2", json_number(f.chi2)},
                     {"dof", f.dof},
                     {"n_rungs", f.n_rungs},
                     {"warning", f.warning.empty() ? nlohmann::json(nullptr) : nlohmann::json(f.warning)}};
    nlohmann::json item{{"estimator", s.quantity.substr(s.quantity.find('_') + 1)},
                        {"points", pts},
                        {"extrapolation", e},
                        {"converged_from_N_t", json_number(s.converged_from_N_t)}};
    if (!K) item["P_spin_h"] = json_number(s.P_spin_h);
    j[K ? "K" : "qstar"].push_back(item);
  }
  j["warnings"] = L.warnings;
  return j;
}

std::string ladder_to_markdown(const Ladder& L) {
  std::string md =
      "## Resolution ladder\n\n"
      "Q*_RD in J/kg; [lo, hi]: the rung's bootstrap 95% interval; N_t = inf: the weighted fit "
      "value = limit + slope N_t^(-1/3) (docs/analysis.md). `holds`: the limit is inside the rung's "
      "interval.\n\n"
      "| quantity | N_t | runs | value | 95% interval | change from previous rung | holds limit | sd of one "
      "target (K) |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : L.series) {
    const auto title = series_title(s);
    for (const auto& r : s.rungs)
      md += fmt::format("| {} | {:g} | {} | {} | {} | {} | {} | {} |\n", title, r.N_t, r.n_runs,
                        or_dash(r.value), ci_text(r.ci95),
                        std::isfinite(r.rel_change) ? fmt::format("{:+.1f}%", 100 * r.rel_change) : "-",
                        r.holds_limit ? "yes" : "no", or_dash(r.sd_one_target, "{:.3f}"));
    const auto& f = s.fit;
    md += fmt::format(
        "| {} | inf ({} rungs, chi2 {} / {} dof, slope {}) | | {} | {} | converged from N_t {} | | |\n",
        title, f.n_rungs, or_dash(f.chi2, "{:.2f}"), f.dof, or_dash(f.slope), or_dash(f.limit),
        ci_text(f.limit_ci), or_dash(s.converged_from_N_t, "{:g}"));
  }
  if (!L.warnings.empty()) {
    md += "\n";
    for (const auto& w : L.warnings) md += "- " + w + "\n";
  }
  return md;
}

std::string ladder_to_csv(const Ladder& L) {
  std::string csv = "quantity,P_spin_h,N_t,x,value,ci_lo,ci_hi,kind,limit,limit_lo,limit_hi,slope\n";
  for (const auto& s : L.series) {
    const auto& f = s.fit;
    const auto tail =
        fmt::format("{},{},{},{}", num(f.limit), num(f.limit_ci.lo), num(f.limit_ci.hi), num(f.slope));
    for (const auto& r : s.rungs)
      csv +=
          fmt::format("{},{},{},{},{},{},{},rung,{}\n", s.quantity, num(s.P_spin_h), num(r.N_t),
                      num(std::pow(r.N_t, -1.0 / 3.0)), num(r.value), num(r.ci95.lo), num(r.ci95.hi), tail);
    csv += fmt::format("{},{},inf,0,{},{},{},limit,{}\n", s.quantity, num(s.P_spin_h), num(f.limit),
                       num(f.limit_ci.lo), num(f.limit_ci.hi), tail);
  }
  return csv;
}

} // namespace rubble::analysis
