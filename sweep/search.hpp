// Adaptive search for Q*_RD (docs/sweep.md, `search:` blocks): the next impact speeds of a group are a pure
// function of its finished results, so a killed and resumed run, `--dry-run` and the MPI backend all see
// the same proposals.
#pragma once

#include "sweep/campaign.hpp"
#include "sweep/store.hpp"

#include <limits>
#include <string>
#include <vector>

namespace rubble::sweep {

// One case of a searched group as the database has it.
struct SearchObservation {
  double v_imp_mps = 0;
  int replica = 0;
  bool finished = false;                                  // done, or failed for good
  double M_LR = std::numeric_limits<double>::quiet_NaN(); // NaN: failed or not finished
};

struct SearchPoint {
  double v_imp_mps = 0;
  int n_cases = 0, n_values = 0;
  double mean = std::numeric_limits<double>::quiet_NaN();
};

struct SearchState {
  std::string phase; // start | waiting | bracketing | refining | converged | budget | at_floor |
                     // refused_below | failed
  std::vector<SearchPoint> points; // by speed
  int runs = 0;                    // cases of the group so far (replicas and failures included)
  double bracket_lo_mps = std::numeric_limits<double>::quiet_NaN(); // last speed above target
  double bracket_hi_mps = std::numeric_limits<double>::quiet_NaN(); // first speed at or below it
  double v_star_mps = std::numeric_limits<double>::quiet_NaN();
  double qstar_J_kg = std::numeric_limits<double>::quiet_NaN();
  double rel_halfwidth = std::numeric_limits<double>::infinity(); // of Q*, 95%
  std::vector<double> next_speeds; // empty: waiting, converged or out of budget
};

// The search's step. q_per_v2 converts speed to Q_R: Q_R = q_per_v2 v^2 (0.5 mu / M_tot).
// - Nothing yet: lo, the middle and hi of the range.
// - Any case unfinished: wait (phase waiting, estimates from what is finished).
// - No speed at or below the target: extend up by 25% beyond the fastest; none above: down from the slowest.
// - Otherwise the bracket [last speed above, first at or below] and a weighted (replica count) regression
//   of the replica means on v^2 (linear in Q_R, the universal law's form with a free intercept) over the 4
//   speeds nearest the bracket; v* where it crosses the target, its 95% half-width (t quantile) from the
//   larger of the replicas' pooled variance and the fit's residual variance, and, with replicas, at least
//   that of the replicas' own crossings (one slope shared by all replicas, an offset per replica: a pile is
//   a shift at every speed), their spread over sqrt(R) plus the shared slope's error (t with R - 1 dof: a
//   replica is one target at every speed, so its runs are correlated and R, not the run count, is the sample
//   size). Converged once the Q* half-width is <= rel_tol Q*; else one new speed at v* (1 +- h), h = half
//   the relative v* half-width in [4%, 10%], on the side with fewer speeds, within the speeds run so far;
//   rounded to 1 mm/s, never on an existing speed.
// - Stops (phase budget) when another speed's replicas would pass max_runs.
SearchState search_step(const SearchSpec& spec, int replicas, const std::vector<SearchObservation>& obs,
                        double q_per_v2);

// 0.5 mu / M_tot of a scene's bodies (equal particles: M_p / M_t = N_p / N_t).
double search_q_per_v2(const SceneParams& p);

// The cases of the group at these speeds, every replica.
std::vector<Case> search_cases(const SearchGroup& g, const std::vector<double>& speeds);

// The campaign's cases in the database that belong to each search group (same order as c.searches): a case
// belongs when its scene is the group's base at its own speed and replica.
// How far above the nominal floor (SearchSpec::v_floor_mps) the walk below the range stops.
constexpr double kFloorMargin = 1.03;

struct SearchCaseRow {
  std::string case_id, state;
  Case kase; // rebuilt from the stored scene
  double M_LR = std::numeric_limits<double>::quiet_NaN();
  std::string simd_target; // of its result (empty: none, or not recorded)
};
std::vector<std::vector<SearchCaseRow>> search_cases_stored(const Campaign& c, const Store& store);

// `rubble status` / `--dry-run`: one line per searched group (bracket, Q* estimate, half-width, next).
std::string search_status_lines(const Campaign& c, const Store& store);

} // namespace rubble::sweep
