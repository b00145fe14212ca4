// `rubble run --rerun CASE_ID` / `--rerun-failed`: put finished or failed cases back in the queue.
#pragma once

#include "sweep/campaign.hpp"
#include "sweep/runner.hpp"

#include <ostream>

namespace rubble::sweep {

// Resets the chosen cases of the campaign to pending (their result and provenance rows go, their attempts
// stay as history) and removes their result.json, so the next run solves them again instead of recovering
// them. Throws if a case id is not in the campaign, or while another `rubble run` holds the database.
// Returns the number of cases reset.
int campaign_rerun_prepare(const Campaign& c, const RunOptions& opt, std::ostream& out);

// Every --rerun id is a case of the campaign; ConfigError (exit 2) naming the id and how to list them.
void rerun_ids_check(const Campaign& c, const RunOptions& opt);

} // namespace rubble::sweep
