// `rubble run --rerun CASE_ID` / `--rerun-failed`: put finished or failed cases back in the queue.
#pragma once

#include "sweep/campaign.hpp"
#include "sweep/runner.hpp"
#include "sweep/store.hpp"

#include <ostream>
#include <set>
#include <string>
#include <vector>

namespace rubble::sweep {

// Resets the chosen cases of the campaign to pending (their result and provenance rows go, their attempts
// stay as history) and removes their result.json, so the next run solves them again instead of recovering
// them. Throws if a case id is not in the campaign, or while another `rubble run` holds the database.
// Returns the number of cases reset.
int campaign_rerun_prepare(const Campaign& c, const RunOptions& opt, std::ostream& out);

// Every --rerun id is a case of the campaign; ConfigError (exit 2) naming the id and how to list them.
void rerun_ids_check(const Campaign& c, const RunOptions& opt);

// The campaign's done cases (its file's and its searches') whose result ran on another SIMD target than
// this process's: their piles differ from the ones this machine builds (pile keys name the target), so
// counting them as done would mix two sets of piles under one case id. Sorted ids.
struct OtherTargetDone {
  std::vector<std::string> ids;
  std::set<std::string> targets;
};
OtherTargetDone other_target_done(const Campaign& c, const Store& store);

// The refusal of such cases: exit 2, saying how to go on.
ConfigError other_target_error(const RunOptions& opt, const std::string& campaign, std::size_t n,
                               const std::set<std::string>& targets);

// The runner, holding the database: ConfigError (exit 2) on such cases saying how to go on (RUBBLE_SIMD set
// to their target, or --rerun-other-target), unless opt.rerun_other_target, which resets them to pending.
void other_target_resolve(const Campaign& c, const RunOptions& opt, Store& store, std::ostream& out);

} // namespace rubble::sweep
