// Paired comparison of two sets of outcomes (`rubble compare`, docs/analysis.md "Comparing two campaigns"):
// runs paired on (b, delta, P_spin, v_imp, replica), per-point differences with their paired spread, and
// the differences in Q*_RD per group, K and c* with a paired bootstrap (the same replicas drawn on both
// sides).
#pragma once

#include "analysis/bootstrap.hpp"
#include "analysis/spin.hpp"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rubble::analysis {

// One grid point with runs on both sides. Differences are B - A.
struct PairedPoint {
  GroupKey key;
  double v_imp_mps = 0;
  int n_pairs = 0;
  double mean_a = not_a_number, mean_b = not_a_number; // over the paired runs
  double sd_a = not_a_number, sd_b = not_a_number;     // each side's replica spread (NaN for one pair)
  double d_mean = not_a_number;                        // mean of the paired differences
  double sd = not_a_number;                            // their sample standard deviation (NaN for one pair)
  double se = not_a_number;                            // sd / sqrt(n_pairs)
};

// A value on each side and the difference B - A with its paired-bootstrap 95% interval.
struct PairedValue {
  double a = not_a_number, b = not_a_number, d = not_a_number;
  Interval d_ci95;
};

struct PairedGroup {
  GroupKey key;
  std::size_t n_pairs = 0;
  PairedValue qstar_vline, qstar_law; // J/kg
};

// A run of one side without a partner on the other, named so that nothing is dropped silently.
struct UnpairedRun {
  char side = 'a';
  sweep::OutcomeRow row;
};

struct Comparison {
  BodiesDerived bodies; // side A's (a warning names a disagreement with B)
  std::vector<PairedPoint> points;
  std::vector<PairedGroup> groups;
  PairedValue K_vline, K_law, cstar_vline, cstar_law;
  std::vector<UnpairedRun> unpaired;
  int resamples = 0;
  std::uint64_t seed = 0;
  std::string unit; // what the bootstrap resampled, in words
  std::vector<std::string> warnings;
};

// Pairs the rows (b, delta and P to 1e-6, v to 1e-9 relative, the same replica index; a second run of one
// side at the same pair key is unpaired) and fits both sides on the paired runs only, so the two fits see the
// same targets. Bootstrap: with >= 2 replica indices, each resample draws the replicas with replacement and
// takes their runs on both sides (group_resample_replicas); otherwise each group's paired speeds are drawn,
// the same on both sides. Intervals are widened like bootstrap_compute's (t(dof)/1.96). Throws
// std::invalid_argument when no run pairs.
Comparison compare_compute(const std::vector<sweep::OutcomeRow>& a, const std::vector<sweep::OutcomeRow>& b,
                           const BootstrapOptions& options = {});

// How each side was chosen, for the reports.
struct CompareSide {
  std::string db, campaign;
  nlohmann::json selection = nlohmann::json::object(); // KEY -> value asked for (--a / --b)
  std::size_t n_runs = 0;
};

// "law-parts-16 slip_reset_b=0": the campaign and the selection.
std::string compare_side_label(const CompareSide& side);

// compare.json: `a`, `b`, `differs` (scene keys whose value differs: KEY -> [A, B]), `bootstrap`, `points[]`
// (`dM_LR_over_M_tot`, `sd`, `se`, `n_pairs`, the means), `groups[]` (`dqstar_vline` / `dqstar_law` with
// `value` and `ci95`, and each side's value), `dK_vline`, `dK_law`, `dcstar_vline`, `dcstar_law` (the same
// form), `unpaired[]`, `warnings`.
nlohmann::json compare_to_json(const Comparison& c, const CompareSide& a, const CompareSide& b,
                               const nlohmann::json& differs);
std::string compare_to_markdown(const Comparison& c, const CompareSide& a, const CompareSide& b,
                                const nlohmann::json& differs);
// The figure's data: one row per paired point with both means, their spreads and the difference.
std::string compare_to_csv(const Comparison& c);

} // namespace rubble::analysis
