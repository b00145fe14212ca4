// Campaigns whose cases differ in scene keys other than the grid axes (N_t, eps_n, ...): one analysis per
// physics setting, never pooled; and when the settings differ in N_t alone, the resolution ladder: Q*_RD(N)
// and K(N) with their intervals and an extrapolation in particle size, value(N) = limit + slope N^(-1/3)
// (r ~ N^(-1/3) at fixed R_t). docs/analysis.md, "Settings and the resolution ladder".
#pragma once

#include "analysis/summary.hpp"

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rubble::analysis {

// One physics setting: the values (JSON text, as stored in the case's scene) of the keys that vary across
// the campaign, and its outcomes.
struct Setting {
  std::map<std::string, std::string> keys;
  std::vector<sweep::OutcomeRow> rows;
};

// Splits rows by the values their cases have for the varying keys (keys_by_case: case_id -> key -> value
// text; a case missing there gets no keys). Settings are ordered key by key, numerically where both values
// are numbers (N_t 250 before 1000).
std::vector<Setting>
settings_split(const std::vector<sweep::OutcomeRow>& rows,
               const std::map<std::string, std::map<std::string, std::string>>& keys_by_case);
// The settings (as settings_split makes them: each holds the varying keys only) are rungs of a resolution
// ladder: N_t varies and nothing else does, except N_p held at the same fraction of N_t in every setting (the
// mass ratio kept; N_p -1 is N_t / 10, integer division, as the scene derives it). A setting without an N_t
// value is not a rung.
bool settings_form_ladder(const std::vector<Setting>& settings);

// "N_t=250 eps_n=0.5" (messages) and "N_t-250_eps_n-0.5" (a directory name: only [A-Za-z0-9_.+-]).
std::string setting_label(const Setting& setting);
std::string setting_slug(const Setting& setting);

// Weighted least squares of value = limit + slope x, x = N^(-1/3), weight 1/sigma^2 with sigma = the 95%
// interval's half-width / 1.96 (the rungs' intervals are independent: every rung has its own targets).
// Interval on the limit: +- 1.96 stderr from the weights; with dof = n - 2 >= 1 and chi^2/dof > 1 (the rungs
// scatter more than their intervals say, or the model is wrong) the stderr is scaled by sqrt(chi^2/dof) and
// the quantile is Student's t(dof) (a Birge-ratio correction, never a narrowing). Rungs without a value or
// an interval are left out; fewer than 2 left: no limit (warning).
struct Extrapolation {
  double limit = not_a_number, stderr_limit = not_a_number, slope = not_a_number;
  Interval limit_ci;
  double chi2 = not_a_number;
  int dof = 0;
  std::size_t n_rungs = 0;
  std::string warning;
};
Extrapolation extrapolate_inverse_cbrt(const std::vector<double>& N, const std::vector<double>& value,
                                       const std::vector<Interval>& ci95);

struct LadderRung {
  double N_t = 0;
  double value = not_a_number;
  Interval ci95;
  std::size_t n_runs = 0;
  double rel_change = not_a_number;    // (value - previous rung's) / previous rung's
  bool holds_limit = false;            // the extrapolated limit lies inside this rung's ci95
  double sd_one_target = not_a_number; // K series: sd of one replica's K (Summary::one_target)
};

// One quantity against N_t: Q*_RD of one head-on equatorial spin (quantity "qstar_law" / "qstar_vline") or K
// ("K_law" / "K_vline", P_spin_h NaN).
struct LadderSeries {
  std::string quantity;
  double P_spin_h = not_a_number; // inf: no spin
  std::vector<LadderRung> rungs;  // by N_t
  Extrapolation fit;
  // The smallest N_t from which every rung's ci95 holds the extrapolated limit: "converged within the
  // intervals" (as weak as the intervals are wide: read with the half-widths). NaN when the largest rung's
  // does not, or there is no limit. Rungs without a value (the quantity is missing there) are skipped.
  double converged_from_N_t = not_a_number;
};

struct Ladder {
  std::vector<double> N_t;
  std::vector<LadderSeries> series;
  std::vector<std::string> warnings;
};

// The ladder over rungs (N_t, that setting's summary), any order. Series: Q*_RD per head-on equatorial
// spin present at any rung and per estimator, then K per estimator.
Ladder ladder_compute(const std::vector<std::pair<double, const Summary*>>& rungs);

nlohmann::json ladder_to_json(const Ladder& ladder);
std::string ladder_to_markdown(const Ladder& ladder);
// One row per rung and series, plus one "limit" row per series at N_t = inf (the figure's data file).
std::string ladder_to_csv(const Ladder& ladder);

} // namespace rubble::analysis
