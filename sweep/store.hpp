// The results database (SQLite): campaigns, cases, attempts, results, provenance.
// Schema, versions and migrations: docs/database.md. One writer (the runner, or `rubble import`);
// any number of readers while a campaign runs (WAL mode).
//
// One class, three files by concern: store_schema.cpp (open, migrations), store_lifecycle.cpp (the runner:
// cases, attempts, runs), store_results.cpp (imports, the analysis reads, reports, queries); their shared
// internals are in store_sql.hpp.
#pragma once

#include "solver/scene/scene_identity.hpp"
#include "sweep/cost_sample.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace rubble::sweep {

struct Case; // sweep/campaign.hpp

// The bodies of a collision, as analysed (METHOD 1, 8).
struct Bodies {
  double M_t_kg = 0, R_t_m = 0, M_p_kg = 0, R_p_m = 0;
};

// One finished case as the analysis sees it. P_spin_h is +inf for no spin.
struct OutcomeRow {
  std::string case_id;
  double b = 0, delta_deg = 90, P_spin_h = 0, v_imp_mps = 0;
  double M_LR_over_M_tot = 0;
  Bodies bodies;
  // Provenance (may be empty for imported rows): target mass per original bin and the part in the LR, kg.
  std::vector<double> lon_edges_deg, lon_mass_kg, lon_mass_in_LR_kg;
  std::vector<double> lat_edges_deg, lat_mass_kg, lat_mass_in_LR_kg;
  int replica = 0; // the replica of its grid point (docs/sweep.md): the analysis's unit of scatter
  // The SIMD target the run's kernels (and its piles) ran on; empty for imported rows. Runs of two targets
  // are two sets of piles (they differ in the last bits, then chaotically): analyze and compare say so.
  std::string simd_target;
};

// How a read-only open treats a database in a folder it cannot write (`dir_writable` false): Normal when its
// -shm file is there (SQLite uses it), Immutable when there is no -wal or an empty one (nothing to miss),
// Refuse when a -wal holds transactions (immutable reading would skip them: a copy of a live database).
enum class ReadOnlyOpen { Normal, Immutable, Refuse };
ReadOnlyOpen store_read_only_open_mode(const std::filesystem::path& path, bool dir_writable);

// One fitted value of `rubble analyze` (the fits table, docs/database.md). Group estimates carry their group
// (b, delta, P; P inf = no spin, stored as NULL like every spin); campaign-wide ones (K, c*) and per-|b| ones
// (alpha, A) leave what does not apply NaN (NULL).
struct FitRow {
  std::string setting = "{}"; // the setting's keys as JSON ({} when the campaign is one setting)
  double b = std::numeric_limits<double>::quiet_NaN(), delta_deg = std::numeric_limits<double>::quiet_NaN();
  double P_spin_h = std::numeric_limits<double>::quiet_NaN();
  std::string estimator; // qstar_vline, qstar_law, K_vline, K_law, cstar_vline, cstar_law, alpha, A
  double value = std::numeric_limits<double>::quiet_NaN(), stderr_ = std::numeric_limits<double>::quiet_NaN();
  double ci_lo = std::numeric_limits<double>::quiet_NaN(), ci_hi = std::numeric_limits<double>::quiet_NaN();
  long long n_runs = 0;
};

// scene_keys_not_setting (the keys that vary within one setting by design): solver/scene/scene_identity.hpp.
using rubble::scene_keys_not_setting;

class Store {
public:
  // Opens (creating and migrating the schema unless read_only). Throws std::runtime_error with the path and
  // SQLite's reason (locked, corrupt, not a database).
  static Store open(const std::filesystem::path& path, bool read_only = false);
  ~Store();
  Store(Store&&) noexcept;
  Store& operator=(Store&&) noexcept;

  // Creates the campaign if absent; returns its id.
  std::int64_t campaign_ensure(const std::string& name, const std::string& description);
  std::vector<std::string> campaign_names() const;

  // Records an externally obtained outcome (rubble import) as a done case of `campaign`, in one transaction.
  void outcome_import(const std::string& campaign, const OutcomeRow& row);

  // Every done case of a campaign (all campaigns when empty), ordered by b, delta, P, v; runs that ended
  // before the bodies touched (expect_contact: false) are left out: no_collision_count says how many.
  std::vector<OutcomeRow> outcomes(const std::string& campaign = "") const;
  std::int64_t no_collision_count(const std::string& campaign = "") const;

  // The campaign file's text as last run (empty for an imported campaign); nullopt when there is no such
  // campaign.
  std::optional<std::string> campaign_text(const std::string& name) const;

  // A done case in full: its resolved scene, the solver's result.json and the CPU time (user + sys) of the
  // attempt that finished it (NaN when not recorded). For the accuracy study.
  struct FinishedCase {
    std::string case_id, scene_json, result_json;
    double cpu_s = 0;
  };
  std::vector<FinishedCase> finished_cases(const std::string& campaign) const;

  // ---- Additions for the runner and the CLI (sweep/runner.cpp, cli/sweep_commands.cpp) ----

  // The schema version this code writes (PRAGMA user_version after migration).
  static constexpr int kSchemaVersion = 3;
  int schema_version() const;

  // Stores the campaign's file text, registers its cases (kept if already known) and links them to it.
  void campaign_cases_add(std::int64_t campaign_id, const std::string& yaml_text,
                          const std::vector<Case>& cases);

  // What the runner needs to know of a case.
  struct CaseStatus {
    std::string case_id, state; // pending | running | done | failed
    int attempts = 0;           // attempts that counted (not interrupted ones)
    std::string runner_host;
    std::int64_t runner_pid = 0;
    double heartbeat_unix = 0;
    double cost = 0;
    std::string simd_target; // of its result (done cases; empty when unknown: imported, or older results)
  };
  // Every case of a campaign (all when empty), by case id.
  std::map<std::string, CaseStatus> case_statuses(const std::string& campaign = "") const;

  // State changes, each in its own transaction.
  void case_claim(const std::string& case_id, const std::string& host, std::int64_t pid);
  // Back to pending for a rerun: attempts count from 0, the result and provenance rows go (the attempts
  // table keeps the history).
  void case_reset(const std::string& case_id);
  void case_requeue(const std::string& case_id); // back to pending (dead runner, interrupt)
  void cases_heartbeat(const std::vector<std::string>& case_ids);

  // Provenance of one attempt to run a case (METHOD: every attempt is kept, successful or not).
  struct Attempt {
    std::string case_id;
    std::string status; // ok | failed | timeout | interrupted | recovered
    std::string code_version, host, backend;
    int rank = 0;
    double start_unix = 0, end_unix = 0, wall_s = 0, cpu_user_s = 0, cpu_sys_s = 0;
    std::int64_t peak_rss_kb = 0;
    int threads = 0;
    std::uint64_t seed = 0;
    int exit_code = -1, signal = 0; // signal != 0: killed by it
    std::string error, log_tail;
  };
  // Records an attempt and the case's new state in ONE transaction; with result_json (the text of
  // DIR/result.json) also the results and provenance rows. A kill leaves either all of it or none.
  void attempt_record(const Attempt& attempt, const std::string& new_state, const std::string* result_json);

  // A runner's session (for `rubble status`: who runs, how fast, ETA).
  std::int64_t run_begin(const std::string& campaign, const std::string& host, std::int64_t pid, int jobs,
                         int threads_per_job, const std::string& backend);
  void run_update(std::int64_t run_id, double eta_s, double s_per_cost);
  void run_end(std::int64_t run_id, const std::string& how);

  // Every finished run of the database as the cost model sees it (sweep/cost_model.hpp).
  std::vector<CostSample> cost_samples() const;

  // Arbitrary SQL, for tests and tools: column names and rows as text (NULL as std::nullopt). Each `?`
  // (or `?N`) is bound to params[N - 1] as text: a value is never spliced into the SQL. On a read-only store
  // any write is refused by SQLite.
  struct Table {
    std::vector<std::string> columns;
    std::vector<std::vector<std::optional<std::string>>> rows;
    std::vector<std::vector<int>> types; // per cell: SQLITE_INTEGER, SQLITE_FLOAT, SQLITE_TEXT, ...
  };
  Table query(const std::string& sql, const std::vector<std::string>& params = {}) const;

  // The reports of `rubble status` and `rubble results`, for one campaign (all when empty).
  Table state_counts(const std::string& campaign) const; // state, COUNT(*), by state
  // The latest runner session: run_id, campaign, host, pid, backend, jobs, threads_per_job, heartbeat_unix,
  // end_unix, ended_how, eta_s (no row when none).
  Table run_last(const std::string& campaign) const;
  // What the cost model needs of each pending and running case.
  std::vector<CostFeatures> cost_unfinished(const std::string& campaign) const;
  // Failed cases: case_id, b, delta_deg, P_spin_h (inf as text), v_imp_mps, attempts, the last error.
  Table failures(const std::string& campaign) const;
  // One row per done case: fixed columns first (the CSV header starts with exactly these; the analysis and
  // the README rely on it), then each key of scene_keys_varying as a column of its own.
  Table results_table(const std::string& campaign) const;

  // `rubble query`: exactly one statement, and a read-only one (sqlite3_stmt_readonly, plus an authorizer
  // that refuses ATTACH, DETACH and PRAGMAs that set a value); anything else throws DbError naming why.
  // Rows are handed over as SQLite produces them (nothing is buffered here).
  using Row = std::vector<std::optional<std::string>>;
  void query_readonly(const std::string& sql,
                      const std::function<void(const std::vector<std::string>&)>& on_columns,
                      const std::function<void(const Row&)>& on_row) const;

  // Scene keys other than the grid axes (b, delta_deg, P_spin_h, v_imp_mps) and the seed whose values differ
  // among the done cases of a campaign (all when empty): key -> its distinct values, as JSON text.
  std::map<std::string, std::set<std::string>> scene_keys_varying(const std::string& campaign = "") const;
  // For the same cases: case id -> the value of each of `keys` in its scene (JSON text, "null" when absent).
  std::map<std::string, std::map<std::string, std::string>>
  scene_keys_of_cases(const std::string& campaign, const std::set<std::string>& keys) const;
  // `rubble analyze`: the campaign's rows of the fits table replaced by `rows`, in one transaction (the table
  // is made if absent; it is not part of the schema version: an older database gains it when analysed).
  void fits_replace(const std::string& campaign, const std::vector<FitRow>& rows);
  // For the same cases: case id -> its whole scene.
  std::map<std::string, nlohmann::json> done_scenes(const std::string& campaign) const;

  // `rubble import`: the rows a campaign imported from `source` (a resolved path) are replaced by `rows`, in
  // one transaction. Case ids are content ids: "import-" + XXH3 of the file's hash and the row's values.
  void outcomes_import_replace(const std::string& campaign, const std::string& source,
                               const std::string& file_hash, std::vector<OutcomeRow> rows);

  struct Impl;

private:
  explicit Store(Impl* impl);
  Impl* impl_ = nullptr;
};

} // namespace rubble::sweep
