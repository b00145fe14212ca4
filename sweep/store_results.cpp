// The readers' side of the store: imported outcomes, the analysis reads (outcomes, finished cases, varying
// scene keys), the reports of `rubble status` and `rubble results`, and SQL queries with bound parameters.
#include "solver/scene/scene_config.hpp"
#include "sweep/campaign.hpp"
#include "sweep/store_sql.hpp"

#include <fmt/format.h>
#include <memory>
#include <set>
#include <xxhash.h>

namespace rubble::sweep {

std::vector<std::string> Store::campaign_names() const {
  std::vector<std::string> out;
  Stmt s(impl_->db, "SELECT name FROM campaigns ORDER BY name");
  while (s.step()) out.push_back(s.text(0));
  return out;
}

namespace {

// One imported row as a done case linked to the campaign (no transaction of its own). `extra` goes into the
// row's result_json (where it came from).
void import_row_insert(sqlite3* db, std::int64_t campaign_id, const OutcomeRow& row, const std::string& id,
                       const nlohmann::json& extra) {
  const auto P = spin_to_sql(row.P_spin_h);
  nlohmann::json result = {{"imported", true},
                           {"scene",
                            {{"b", row.b},
                             {"delta_deg", row.delta_deg},
                             {"P_spin_h", spin_to_scene_json(P)},
                             {"v_imp_mps", row.v_imp_mps}}},
                           {"bodies",
                            {{"M_t_kg", row.bodies.M_t_kg},
                             {"R_t_m", row.bodies.R_t_m},
                             {"M_p_kg", row.bodies.M_p_kg},
                             {"R_p_m", row.bodies.R_p_m}}},
                           {"outcome", {{"M_LR_over_M_tot", row.M_LR_over_M_tot}}}};
  for (const auto& [k, v] : extra.items()) result[k] = v;
  const double now = unix_now();
  Stmt(db, "INSERT INTO cases (case_id, b, delta_deg, P_spin_h, v_imp_mps, scene_json, state, created_unix, "
           "updated_unix) VALUES (?, ?, ?, ?, ?, ?, 'done', ?, ?) ON CONFLICT(case_id) DO UPDATE SET state = "
           "'done', "
           "updated_unix = excluded.updated_unix")
      .bind(1, id)
      .bind(2, row.b)
      .bind(3, row.delta_deg)
      .bind(4, P)
      .bind(5, row.v_imp_mps)
      .bind(6, result["scene"].dump())
      .bind(7, now)
      .bind(8, now)
      .run();
  Stmt(db, "INSERT INTO campaign_cases (campaign_id, case_id) VALUES (?, ?) ON CONFLICT DO UPDATE SET "
           "superseded_unix = NULL")
      .bind(1, campaign_id)
      .bind(2, id)
      .run();
  Stmt(db,
       "INSERT OR REPLACE INTO results (case_id, b, delta_deg, P_spin_h, v_imp_mps, M_LR_over_M_tot, M_t_kg, "
       "R_t_m, M_p_kg, R_p_m, result_json) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
      .bind(1, id)
      .bind(2, row.b)
      .bind(3, row.delta_deg)
      .bind(4, P)
      .bind(5, row.v_imp_mps)
      .bind(6, row.M_LR_over_M_tot)
      .bind(7, row.bodies.M_t_kg)
      .bind(8, row.bodies.R_t_m)
      .bind(9, row.bodies.M_p_kg)
      .bind(10, row.bodies.R_p_m)
      .bind(11, result.dump())
      .run();
  Stmt(db, "DELETE FROM provenance WHERE case_id = ?").bind(1, id).run();
  provenance_insert(db, id, "lon", row.lon_edges_deg, row.lon_mass_kg, row.lon_mass_in_LR_kg);
  provenance_insert(db, id, "lat", row.lat_edges_deg, row.lat_mass_kg, row.lat_mass_in_LR_kg);
}

} // namespace

void Store::outcome_import(const std::string& campaign, const OutcomeRow& row) {
  const auto campaign_id = campaign_ensure(campaign, "");
  const auto P = spin_to_sql(row.P_spin_h);
  std::string id = row.case_id;
  if (id.empty()) {
    nlohmann::json key = {{"import", true},
                          {"b", row.b},
                          {"delta_deg", row.delta_deg},
                          {"P_spin_h", spin_to_scene_json(P)},
                          {"v_imp_mps", row.v_imp_mps},
                          {"M_t_kg", row.bodies.M_t_kg},
                          {"M_p_kg", row.bodies.M_p_kg}};
    id = "import-" + case_id_compute(key);
  }
  Transaction t(impl_->db);
  import_row_insert(impl_->db, campaign_id, row, id, nlohmann::json::object());
  t.commit();
}

void Store::outcomes_import_replace(const std::string& campaign, const std::string& source,
                                    const std::string& file_hash, std::vector<OutcomeRow> rows) {
  const auto campaign_id = campaign_ensure(campaign, "");
  auto* db = impl_->db;
  Transaction t(db);
  // The campaign's earlier imports go: unlinked, and removed where no other campaign holds them.
  Stmt(db, "DELETE FROM campaign_cases WHERE campaign_id = ? AND case_id LIKE 'import%'")
      .bind(1, campaign_id)
      .run();
  const char* orphans = "(SELECT case_id FROM cases WHERE case_id LIKE 'import%' AND case_id NOT IN (SELECT "
                        "case_id FROM campaign_cases))";
  for (const char* table : {"provenance", "results", "cases"})
    Stmt(db, fmt::format("DELETE FROM {} WHERE case_id IN {}", table, orphans)).run();
  for (const auto& row : rows) {
    // Content identity: the file's hash and the row's line and values (not the file's name).
    const std::string line = row.case_id.substr(row.case_id.rfind(':') + 1);
    const std::string key = fmt::format("{}|{}|{:.17g}|{:.17g}|{:.17g}|{:.17g}|{:.17g}|{:.17g}|{:.17g}",
                                        file_hash, line, row.b, row.delta_deg, row.P_spin_h, row.v_imp_mps,
                                        row.M_LR_over_M_tot, row.bodies.M_t_kg, row.bodies.M_p_kg);
    const std::string id =
        fmt::format("import-{:016x}", static_cast<unsigned long long>(XXH3_64bits(key.data(), key.size())));
    import_row_insert(db, campaign_id, row, id,
                      {{"source", source}, {"source_xxh3", file_hash}, {"source_row", row.case_id}});
  }
  t.commit();
}

std::vector<OutcomeRow> Store::outcomes(const std::string& campaign) const {
  // Runs that ended before first contact (expect_contact: false) are no collisions: never fitted.
  auto* db = impl_->db;
  const std::string sql =
      "SELECT r.case_id, r.b, r.delta_deg, r.P_spin_h, r.v_imp_mps, r.M_LR_over_M_tot, r.M_t_kg, r.R_t_m, "
      "r.M_p_kg, "
      "r.R_p_m, c.replica, CASE WHEN json_valid(r.result_json) THEN json_extract(r.result_json, "
      "'$.numerics.simd_target') END, c.scene_json FROM results r JOIN cases c ON c.case_id = r.case_id" +
      std::string(campaign.empty()
                      ? " WHERE c.state = 'done'"
                      : " JOIN campaign_cases cc ON cc.case_id = r.case_id JOIN campaigns g ON "
                        "g.campaign_id = cc.campaign_id WHERE c.state = 'done' AND g.name = ? AND "
                        "cc.superseded_unix IS NULL") +
      " AND " + sql_collided("r") + " ORDER BY " + sql_by_grid("r");
  Stmt s(db, sql);
  if (!campaign.empty()) s.bind(1, campaign);
  std::vector<OutcomeRow> out;
  while (s.step()) {
    OutcomeRow r;
    r.case_id = s.text(0);
    r.b = s.real(1);
    r.delta_deg = s.real(2);
    r.P_spin_h = spin_from_sql(s, 3);
    r.v_imp_mps = s.real(4);
    r.M_LR_over_M_tot = s.is_null(5) ? std::nan("") : s.real(5);
    r.bodies = {s.real(6), s.real(7), s.real(8), s.real(9)};
    r.replica = s.is_null(10) ? 0 : static_cast<int>(s.integer(10));
    r.simd_target = s.is_null(11) ? "" : s.text(11);
    // The fitted columns are the case's own (its scene hashes to its id, stored_scene_check): a results row
    // edited apart from its scene would be fitted at a speed it never ran.
    if (!s.is_null(12) && !r.case_id.starts_with("import-")) {
      const auto scene = nlohmann::json::parse(s.text(12), nullptr, false);
      const auto differs = [&](const char* key, double column) {
        if (!scene.is_object() || !scene.contains(key) || !scene[key].is_number()) return false;
        const double v = scene[key].get<double>();
        return std::abs(v - column) > 1e-9 * std::max(1.0, std::abs(v));
      };
      for (const auto& [key, column] :
           {std::pair{"b", r.b}, std::pair{"delta_deg", r.delta_deg}, std::pair{"v_imp_mps", r.v_imp_mps}})
        if (differs(key, column))
          throw DbError(fmt::format("{}: case {}: its results row says {} = {:.17g}, its scene {}: edited? "
                                    "restore the database from a copy",
                                    sqlite3_db_filename(db, "main"), r.case_id, key, column,
                                    scene[key].dump()));
    }
    out.push_back(std::move(r));
  }
  Stmt pv(db, "SELECT kind, lo_deg, hi_deg, mass_kg, mass_in_LR_kg FROM provenance WHERE case_id = ? ORDER "
              "BY kind, bin");
  for (auto& r : out) {
    pv.bind(1, r.case_id);
    while (pv.step()) {
      const bool lon = pv.text(0) == "lon";
      auto& edges = lon ? r.lon_edges_deg : r.lat_edges_deg;
      if (edges.empty()) edges.push_back(pv.real(1));
      edges.push_back(pv.real(2));
      (lon ? r.lon_mass_kg : r.lat_mass_kg).push_back(pv.real(3));
      (lon ? r.lon_mass_in_LR_kg : r.lat_mass_in_LR_kg).push_back(pv.real(4));
    }
  }
  return out;
}

std::optional<std::string> Store::campaign_text(const std::string& name) const {
  Stmt s(impl_->db, "SELECT yaml_text FROM campaigns WHERE name = ?");
  s.bind(1, name);
  if (!s.step()) return std::nullopt;
  return s.is_null(0) ? std::string() : s.text(0);
}

std::vector<Store::FinishedCase> Store::finished_cases(const std::string& campaign) const {
  Stmt s(impl_->db,
         "SELECT c.case_id, c.scene_json, r.result_json, (SELECT a.cpu_user_s + a.cpu_sys_s FROM attempts a "
         "WHERE a.case_id = c.case_id AND a.status = 'ok' ORDER BY a.attempt_id DESC LIMIT 1) FROM cases c "
         "JOIN results r ON r.case_id = c.case_id JOIN campaign_cases cc ON cc.case_id = c.case_id JOIN "
         "campaigns g ON g.campaign_id = cc.campaign_id WHERE c.state = 'done' AND g.name = ? AND "
         "cc.superseded_unix IS NULL ORDER BY "
         "c.case_id");
  s.bind(1, campaign);
  std::vector<FinishedCase> out;
  while (s.step())
    out.push_back(
        {s.text(0), s.is_null(1) ? "" : s.text(1), s.text(2), s.is_null(3) ? std::nan("") : s.real(3)});
  return out;
}

namespace {

Store::Table table_read(Stmt& s) {
  Store::Table t;
  for (int c = 0; c < s.columns(); ++c) t.columns.push_back(s.name(c));
  while (s.step()) {
    std::vector<std::optional<std::string>> row;
    std::vector<int> types;
    for (int c = 0; c < s.columns(); ++c) {
      types.push_back(s.type(c));
      row.push_back(s.is_null(c) ? std::nullopt : std::optional(s.text(c)));
    }
    t.rows.push_back(std::move(row));
    t.types.push_back(std::move(types));
  }
  return t;
}

// The cases of a campaign (as ?1) that its current file still holds.
std::string sql_in_campaign(const std::string& column) {
  return column + " IN (SELECT cc.case_id FROM campaign_cases cc JOIN campaigns g ON g.campaign_id = "
                  "cc.campaign_id WHERE g.name = ?1 AND cc.superseded_unix IS NULL)";
}

} // namespace

std::int64_t Store::no_collision_count(const std::string& campaign) const {
  const std::string sql =
      "SELECT COUNT(*) FROM results r JOIN cases c ON c.case_id = r.case_id WHERE c.state = 'done' AND NOT " +
      sql_collided("r") + (campaign.empty() ? std::string() : " AND " + sql_in_campaign("r.case_id"));
  Stmt s(impl_->db, sql);
  if (!campaign.empty()) s.bind(1, campaign);
  return s.step() ? s.integer(0) : 0;
}

Store::Table Store::query(const std::string& sql, const std::vector<std::string>& params) const {
  Stmt s(impl_->db, sql);
  for (std::size_t i = 0; i < params.size(); ++i) s.bind(static_cast<int>(i + 1), params[i]);
  return table_read(s);
}

Store::Table Store::state_counts(const std::string& campaign) const {
  if (campaign.empty()) return query("SELECT state, COUNT(*) FROM cases c GROUP BY state ORDER BY state");
  return query("SELECT state, COUNT(*) FROM cases c WHERE " + sql_in_campaign("c.case_id") +
                   " GROUP BY state ORDER BY state",
               {campaign});
}

Store::Table Store::run_last(const std::string& campaign) const {
  const std::string sql =
      "SELECT run_id, campaign, host, pid, backend, jobs, threads_per_job, heartbeat_unix, "
      "end_unix, ended_how, eta_s FROM runs";
  const std::string last = " ORDER BY run_id DESC LIMIT 1";
  if (campaign.empty()) return query(sql + last);
  return query(sql + " WHERE campaign = ?1" + last, {campaign});
}

std::vector<CostFeatures> Store::cost_unfinished(const std::string& campaign) const {
  const std::string sql =
      "SELECT c.cost_particle_steps, c.N_t + CASE WHEN c.N_p = -1 THEN c.N_t / 10 ELSE c.N_p END, "
      "COALESCE(json_extract(c.scene_json, '$.gravity_every'), 1), "
      "COALESCE(json_extract(c.scene_json, '$.early_stop'), 0) FROM cases c WHERE " +
      (campaign.empty() ? std::string() : sql_in_campaign("c.case_id") + " AND ") +
      "c.state IN ('pending', 'running')";
  const auto t = campaign.empty() ? query(sql) : query(sql, {campaign});
  std::vector<CostFeatures> out;
  for (const auto& r : t.rows)
    out.push_back({std::stod(r.at(0).value_or("0")), std::stod(r.at(1).value_or("0")),
                   std::max(1.0, std::stod(r.at(2).value_or("1"))), r.at(3).value_or("0") != "0"});
  return out;
}

Store::Table Store::failures(const std::string& campaign) const {
  const std::string sql =
      "SELECT c.case_id, c.b, c.delta_deg, " + sql_spin_text("c.P_spin_h") +
      ", c.v_imp_mps, c.attempts, (SELECT a.error FROM attempts a WHERE a.case_id = "
      "c.case_id AND a.status IN ('failed', 'timeout') ORDER BY a.attempt_id DESC LIMIT 1) "
      "FROM cases c WHERE " +
      (campaign.empty() ? std::string() : sql_in_campaign("c.case_id") + " AND ") +
      "c.state = 'failed' ORDER BY c.case_id";
  return campaign.empty() ? query(sql) : query(sql, {campaign});
}

Store::Table Store::results_table(const std::string& campaign) const {
  // Scene keys that differ between the rows (besides the grid axes) follow the fixed columns: rows that
  // differ in them are different physics. Keys come from stored scenes, which only hold scene keys.
  std::string varying;
  for (const auto& [key, values] : scene_keys_varying(campaign))
    varying += fmt::format(", json_extract(c.scene_json, '$.{}') AS {}", key, key);
  const std::string sql =
      "SELECT r.b, r.delta_deg, " + sql_spin_text("r.P_spin_h") +
      " AS P_spin_h, r.v_imp_mps, r.M_LR_over_M_tot, r.M_SLR_over_M_tot, r.n_fragments, r.M_proj_in_LR_kg, "
      "r.LR_spin_period_h, r.LR_axis_ratio_b_over_a, r.M_t_kg, r.M_p_kg, r.N_t, r.N_p, r.energy_drift_rel, "
      "r.solve_wall_s, r.case_id, r.replica, (SELECT group_concat(g.name, ' ') FROM campaign_cases cc JOIN "
      "campaigns g ON g.campaign_id = cc.campaign_id WHERE cc.case_id = r.case_id AND cc.superseded_unix IS "
      "NULL) AS campaigns" +
      varying + " FROM results r JOIN cases c ON c.case_id = r.case_id WHERE c.state = 'done' " +
      (campaign.empty() ? std::string() : "AND " + sql_in_campaign("r.case_id")) + " ORDER BY " +
      sql_by_grid("r");
  return campaign.empty() ? query(sql) : query(sql, {campaign});
}

namespace {

// Refuses what a read-only connection would still allow: attaching (and so creating) another database file,
// PRAGMAs that set something, and loading an extension (code from a file). The first refusal's reason is kept
// for the error message: SQLite itself says only "not authorized".
int query_authorizer(void* why, int action, const char* arg1, const char* arg2, const char*, const char*) {
  auto& reason = *static_cast<std::string*>(why);
  const auto deny = [&](std::string text) {
    if (reason.empty()) reason = std::move(text);
    return SQLITE_DENY;
  };
  if (action == SQLITE_ATTACH || action == SQLITE_DETACH)
    return deny(
        "ATTACH/DETACH (rubble query reads this database only; attaching would create or open another "
        "file)");
  if (action == SQLITE_PRAGMA && arg2 != nullptr) {
    // A PRAGMA with an argument sets something, except these, whose argument names what to describe.
    static const std::set<std::string> describe{"table_info", "table_xinfo", "index_list",
                                                "index_info", "index_xinfo", "foreign_key_list"};
    if (arg1 != nullptr && describe.count(arg1)) return SQLITE_OK;
    return deny(fmt::format("PRAGMA {} = ... (a PRAGMA with a value changes the database or the connection; "
                            "rubble query only reads: give it without a value to read it)",
                            arg1 ? arg1 : "?"));
  }
  if (action == SQLITE_FUNCTION && arg2 != nullptr && std::string(arg2) == "load_extension")
    return deny("load_extension() (rubble query loads no code; open the database in the sqlite3 shell "
                "for that)");
  return SQLITE_OK;
}

// Authorizer in place for one scope (the report commands' own queries run without it).
struct AuthorizerScope {
  sqlite3* db;
  std::string reason; // what it refused, if anything
  explicit AuthorizerScope(sqlite3* d) : db(d) { sqlite3_set_authorizer(db, query_authorizer, &reason); }
  ~AuthorizerScope() { sqlite3_set_authorizer(db, nullptr, nullptr); }
};

} // namespace

void Store::query_readonly(const std::string& sql,
                           const std::function<void(const std::vector<std::string>&)>& on_columns,
                           const std::function<void(const Row&)>& on_row) const {
  AuthorizerScope auth(impl_->db);
  sqlite3_stmt* raw = nullptr;
  const char* tail = nullptr;
  if (sqlite3_prepare_v2(impl_->db, sql.c_str(), static_cast<int>(sql.size()), &raw, &tail) != SQLITE_OK) {
    // A refused or bad statement is bad input (exit 2); a damaged, locked or unreadable file is not a bad
    // query: name the file, and exit as an I/O error does.
    const int code = sqlite3_errcode(impl_->db);
    if (!auth.reason.empty()) throw ConfigError("refused: " + auth.reason);
    if (code != SQLITE_ERROR) throw DbError(sqlite_failure(impl_->db));
    throw ConfigError(fmt::format("SQL error: {}", sqlite3_errmsg(impl_->db)));
  }
  std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> stmt(raw, sqlite3_finalize);
  if (!stmt) throw ConfigError("no SQL statement given (the text is empty or only comments)");
  // The rest must be empty (or only comments): SQLite would otherwise silently ignore it.
  if (tail && *tail) {
    sqlite3_stmt* next = nullptr;
    const char* rest = tail;
    const int rc = sqlite3_prepare_v2(impl_->db, rest, -1, &next, &tail);
    const bool more = rc != SQLITE_OK || next != nullptr;
    sqlite3_finalize(next);
    if (more) throw ConfigError("refused: give exactly one SQL statement (a second one follows the first)");
  }
  if (!sqlite3_stmt_readonly(stmt.get()))
    throw ConfigError("refused: not a readonly statement (rubble query only reads; the runner writes)");
  const int n = sqlite3_column_count(stmt.get());
  std::vector<std::string> columns;
  for (int c = 0; c < n; ++c) columns.push_back(sqlite3_column_name(stmt.get(), c));
  on_columns(columns);
  Row row(n);
  while (true) {
    const int rc = sqlite3_step(stmt.get());
    if (rc == SQLITE_DONE) break;
    if (rc != SQLITE_ROW) {
      // A runtime error of the statement itself (malformed JSON to json_extract, ...) is bad input.
      if (sqlite3_errcode(impl_->db) == SQLITE_ERROR)
        throw ConfigError(fmt::format("SQL error: {}", sqlite3_errmsg(impl_->db)));
      throw DbError(sqlite_failure(impl_->db));
    }
    for (int c = 0; c < n; ++c) {
      const auto* text = sqlite3_column_text(stmt.get(), c);
      row[c] = text ? std::optional<std::string>(std::string(reinterpret_cast<const char*>(text),
                                                             sqlite3_column_bytes(stmt.get(), c)))
                    : std::nullopt;
    }
    on_row(row);
  }
}

namespace {

// A case's stored scene is what its id hashes (the runner's cases; imported rows have ids of their own): a
// scene edited in the database would otherwise be analysed as what it now says (issue 26, NW7).
void stored_scene_check(sqlite3* db, const std::string& id, const nlohmann::json& scene, int id_version) {
  if (id.starts_with("import-") || id_version < 2) return; // version 1's ids hashed another scene form
  nlohmann::json upgraded = scene;
  scene_json_upgrade(upgraded, id_version);
  if (scene_case_id(upgraded) != id)
    throw DbError(fmt::format("{}: case {}: its stored scene does not hash to its id (edited, or written by "
                              "another program?): restore the database from a copy",
                              sqlite3_db_filename(db, "main"), id));
}

// The scene of each done case of a campaign (all when empty): fn(case_id, scene as a JSON object).
template <class Fn>
void done_scenes_each(sqlite3* db, const std::string& campaign, const Fn& fn) {
  const std::string sql =
      "SELECT c.case_id, c.scene_json, r.physics_version, c.physics_version FROM cases c JOIN results r ON "
      "r.case_id = c.case_id" +
      std::string(campaign.empty()
                      ? " WHERE c.state = 'done'"
                      : " JOIN campaign_cases cc ON cc.case_id = c.case_id JOIN campaigns g ON "
                        "g.campaign_id = cc.campaign_id WHERE c.state = 'done' AND g.name = ? AND "
                        "cc.superseded_unix IS NULL");
  Stmt s(db, sql);
  if (!campaign.empty()) s.bind(1, campaign);
  while (s.step()) {
    auto scene = nlohmann::json::parse(s.is_null(1) ? "{}" : s.text(1), nullptr, false);
    if (!scene.is_object()) continue;
    const std::string id = s.text(0);
    const int version = s.is_null(2) ? kPhysicsVersion : static_cast<int>(s.integer(2));
    stored_scene_check(db, id, scene, s.is_null(3) ? version : static_cast<int>(s.integer(3)));
    // Whole, so that a scene stored before a key existed shows the value it ran with.
    scene_json_complete(scene, version);
    fn(id, scene);
  }
}

} // namespace

std::map<std::string, std::set<std::string>> Store::scene_keys_varying(const std::string& campaign) const {
  const auto& kAxes = scene_keys_not_setting();
  std::map<std::string, std::set<std::string>> values;
  done_scenes_each(impl_->db, campaign, [&](const std::string&, const nlohmann::json& scene) {
    for (const auto& [k, v] : scene.items())
      if (!kAxes.count(k)) values[k].insert(v.dump());
  });
  std::map<std::string, std::set<std::string>> varying;
  for (auto& [k, v] : values)
    if (v.size() > 1) varying[k] = std::move(v);
  return varying;
}

void Store::fits_replace(const std::string& campaign, const std::vector<FitRow>& rows) {
  auto* db = impl_->db;
  Transaction t(db);
  db_exec(db, "CREATE TABLE IF NOT EXISTS fits (campaign TEXT NOT NULL, setting TEXT NOT NULL, b REAL, "
              "delta_deg REAL, P_spin_h REAL, estimator TEXT NOT NULL, value REAL, stderr REAL, ci_lo REAL, "
              "ci_hi REAL, n_runs INTEGER, analyzed_unix REAL)");
  Stmt(db, "DELETE FROM fits WHERE campaign = ?").bind(1, campaign).run();
  const auto real = [](double x) { return std::isfinite(x) ? std::optional<double>(x) : std::nullopt; };
  const double now = unix_now();
  for (const auto& r : rows)
    Stmt(db, "INSERT INTO fits VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
        .bind(1, campaign)
        .bind(2, r.setting)
        .bind(3, real(r.b))
        .bind(4, real(r.delta_deg))
        .bind(5, std::isnan(r.P_spin_h) ? std::nullopt : spin_to_sql(r.P_spin_h))
        .bind(6, r.estimator)
        .bind(7, real(r.value))
        .bind(8, real(r.stderr_))
        .bind(9, real(r.ci_lo))
        .bind(10, real(r.ci_hi))
        .bind(11, static_cast<std::int64_t>(r.n_runs))
        .bind(12, now)
        .run();
  t.commit();
}

std::map<std::string, nlohmann::json> Store::done_scenes(const std::string& campaign) const {
  std::map<std::string, nlohmann::json> out;
  done_scenes_each(impl_->db, campaign,
                   [&](const std::string& case_id, const nlohmann::json& scene) { out[case_id] = scene; });
  return out;
}

std::map<std::string, std::map<std::string, std::string>>
Store::scene_keys_of_cases(const std::string& campaign, const std::set<std::string>& keys) const {
  std::map<std::string, std::map<std::string, std::string>> out;
  done_scenes_each(impl_->db, campaign, [&](const std::string& case_id, const nlohmann::json& scene) {
    auto& values = out[case_id];
    for (const auto& k : keys) values[k] = scene.contains(k) ? scene[k].dump() : "null";
  });
  return out;
}

} // namespace rubble::sweep
