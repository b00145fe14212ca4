#include "sweep/views.hpp"

#include "solver/scene/scene_config.hpp"
#include "sweep/sqlite_db.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

namespace rubble::sweep {

std::string campaign_results_view_sql() {
  std::string scene_columns;
  const nlohmann::json keys = scene_to_json(SceneParams{}); // named: items() of a temporary would dangle
  for (const auto& [key, value] : keys.items())
    scene_columns += fmt::format(",\n  json_extract(c.scene_json, '$.\"{0}\"') AS \"scene_{0}\"", key);
  return "CREATE VIEW campaign_results AS SELECT g.name AS campaign, r.*, c.attempts AS attempts, "
         "c.cost_particle_steps AS cost_particle_steps" +
         scene_columns +
         "\nFROM results r JOIN cases c ON c.case_id = r.case_id"
         "\nJOIN campaign_cases cc ON cc.case_id = r.case_id"
         "\nJOIN campaigns g ON g.campaign_id = cc.campaign_id"
         "\nWHERE c.state = 'done'";
}

void views_ensure(sqlite3* db) {
  const std::string sql = campaign_results_view_sql();
  {
    Stmt s(db, "SELECT sql FROM sqlite_master WHERE type = 'view' AND name = 'campaign_results'");
    if (s.step() && !s.is_null(0) && s.text(0) == sql) return;
  }
  Transaction t(db);
  db_exec(db, "DROP VIEW IF EXISTS campaign_results");
  db_exec(db, sql);
  t.commit();
}

} // namespace rubble::sweep
