// SQL views kept in the results database for readers (pandas, sqlite3, `rubble query`): docs/database.md.
#pragma once

#include <sqlite3.h>
#include <string>

namespace rubble::sweep {

// The SQL of `campaign_results`: one row per (campaign, done case) with the campaign's name, every column
// of `results`, the case's attempts and cost, and every scene key as a column `scene_<key>` (from the case's
// resolved scene; so the keys a campaign varies are columns). Generated from the solver's scene keys.
std::string campaign_results_view_sql();

// Creates or refreshes the views (only when their SQL changed, so readers' statements stay valid). Needs a
// writable connection; called by Store::open for writing.
void views_ensure(sqlite3* db);

} // namespace rubble::sweep
