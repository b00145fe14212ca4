// The whole analysis of one set of outcomes, and its reports: summary.json, summary.md, the terminal table.
#pragma once

#include "analysis/bootstrap.hpp"
#include "analysis/groups.hpp"
#include "analysis/oblique.hpp"
#include "analysis/one_target.hpp"
#include "analysis/qstar.hpp"
#include "analysis/spin.hpp"
#include "solver/io/json_number.hpp"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rubble::analysis {

struct FigureRecord {
  std::string kind, png, csv; // paths relative to the output directory
  bool written = false;
  std::string note; // why it was skipped or failed
};

struct Summary {
  std::string campaign;
  BodiesDerived bodies;
  std::vector<Group> groups;
  std::vector<GroupFit> fits;                  // one per group, same order
  std::vector<std::vector<PointStats>> points; // per group: replica means and spreads by speed
  SpinFit spin;
  Bootstrap bootstrap;   // 95% intervals (resampling replicas)
  OneTargetK one_target; // K from each replica alone: a one-target study's scatter
  std::vector<ObliqueFit> oblique;
  std::vector<std::string> warnings; // every flagged estimate and inconsistency, with its group
  std::vector<FigureRecord> figures; // filled by figures_write
};

// Bodies come from the rows (they must agree; a warning names the first disagreement); rows without bodies
// (all zero) get the study's defaults with a warning. Throws std::invalid_argument when there are no rows.
Summary summary_compute(const std::vector<sweep::OutcomeRow>& rows, const std::string& campaign = "",
                        const BootstrapOptions& bootstrap = {});

// The published study that a campaign reproduces (METHOD 8): chosen by the campaign's name. A campaign
// named ballouz2014* gets a `published` block in summary.json and a section in summary.md: this campaign's
// K, c* (both estimators), constrained (alpha, A) and Q*_RD per group, with their 95% intervals and whether
// the published value lies inside.
struct PublishedOblique {
  double abs_b, alpha, A;
};
struct PublishedStudy {
  const char* campaign_prefix;
  const char* study;
  double K, cstar;
  PublishedOblique oblique[2];
};
inline constexpr PublishedStudy kPublished{"ballouz2014",
                                           "Ballouz et al. 2014, as given in METHOD.md section 8",
                                           0.3814,
                                           4.83,
                                           {{0.5, 0.85, 0.94}, {0.7, 0.745, 0.845}}};
bool published_applies(const std::string& campaign);
// The block, or null when the campaign is not a reproduction.
nlohmann::json published_json(const Summary& summary);

// [lo, hi], or null when the interval is missing.
nlohmann::json interval_json(const Interval& interval);
// {"value": ..., "ci95": [lo, hi] | null}.
nlohmann::json value_ci_json(double value, const Interval& ci);

// The summary's fitted values as rows of the database's fits table: per group Q*_RD by both estimators,
// K and c* by both, the constrained (alpha, A) per oblique geometry; value, stderr, 95% interval, runs.
std::vector<sweep::FitRow> summary_fit_rows(const Summary& summary, const std::string& setting_json = "{}");

nlohmann::json summary_to_json(const Summary& summary);
std::string summary_to_markdown(const Summary& summary);
std::string summary_to_terminal(const Summary& summary);

} // namespace rubble::analysis
