// The `rubble analyze` and `rubble import` commands as functions (the CLI only parses options), so that
// tests run them without the program. Exit codes: docs/analysis.md.
#pragma once

#include "sweep/store.hpp"

#include <cmath>
#include <ostream>
#include <string>
#include <vector>

namespace rubble::analysis {

inline constexpr int exit_error = 1, exit_bad_input = 2, exit_figures_missing = 3;

struct AnalyzeOptions {
  std::string db = "results.sqlite", campaign, out;
  bool accuracy = false; // the accuracy study instead of the Q*_RD analysis
};

// Reads the campaign's outcomes, writes OUT/summary.json, OUT/summary.md and the figures, prints the table.
// Returns 0, or exit_error (no outcomes), or exit_figures_missing (some PNG not drawn; data written).
// Throws on database or I/O errors.
int analyze_command_run(const AnalyzeOptions& options, std::ostream& out, std::ostream& err);

// `rubble analyze --accuracy`: every finished case of the campaign against the reference case of its scene
// (the campaign's defaults, read from the campaign file stored in the database); writes OUT/accuracy.csv,
// OUT/accuracy.md and OUT/accuracy.png, prints the preset and knob tables. Returns 0, exit_bad_input (no
// campaign named, or none stored), exit_error (no finished case) or exit_figures_missing.
int accuracy_command_run(const AnalyzeOptions& options, std::ostream& out, std::ostream& err);

struct CompareOptions {
  std::string db = "results.sqlite", db_b;     // db_b: where B lives when not in db
  std::vector<std::string> campaigns;          // A, then B (one campaign: two of its settings)
  std::vector<std::string> select_a, select_b; // KEY=VALUE, each side's scene keys (VALUE as JSON)
  std::string out;
  int resamples = 2000;
};

// `rubble compare`: pairs the two sides' runs (analysis/compare.hpp), writes OUT/compare.json, compare.md,
// compare.csv and compare.png, prints the tables. Each side must be one setting (scene keys other than the
// grid axes, seed and replica constant within it; --a / --b narrow a campaign that holds several). Returns 0,
// exit_bad_input (usage: campaigns, selections, a side that mixes settings), exit_error (a side without
// runs, nothing pairs) or exit_figures_missing.
int compare_command_run(const CompareOptions& options, std::ostream& out, std::ostream& err);

struct ImportOptions {
  std::string csv, db, campaign;
  double M_t = NAN, R_t = NAN, M_p = NAN, R_p = NAN; // NaN: the study's (METHOD 1)
  bool skip_malformed = false;
};

// Unset body options take the study's values, M_p = 0.1 M_t, R_p at the target's density.
sweep::Bodies import_bodies(const ImportOptions& options);

// Loads the table into the database; case ids "import:CAMPAIGN:FILE:LINE". Any malformed row: every one is
// reported as FILE:LINE: reason, nothing is imported (unless skip_malformed) and exit_bad_input is returned.
int import_command_run(const ImportOptions& options, std::ostream& out, std::ostream& err);

} // namespace rubble::analysis
