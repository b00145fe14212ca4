#include "sweep/store.hpp"

#include "sweep/campaign.hpp"
#include "sweep/sqlite_db.hpp"
#include "sweep/views.hpp"

#include <cctype>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <memory>
#include <unistd.h>
#include <xxhash.h>

namespace rubble::sweep {
namespace {

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Migration i takes the schema from user_version i to i + 1. Never edit a released entry: append one.
const char* const kMigrations[] = {
    R"SQL(
CREATE TABLE campaigns (
  campaign_id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  description TEXT NOT NULL DEFAULT '',
  yaml_text TEXT,
  created_unix REAL NOT NULL
);
CREATE TABLE cases (
  case_id TEXT PRIMARY KEY,
  physics_version INTEGER,
  b REAL, delta_deg REAL, P_spin_h REAL, v_imp_mps REAL,
  N_t INTEGER, N_p INTEGER, t_end_tdyn REAL, seed INTEGER,
  scene_json TEXT,
  cost_particle_steps REAL NOT NULL DEFAULT 0,
  state TEXT NOT NULL DEFAULT 'pending' CHECK (state IN ('pending', 'running', 'done', 'failed')),
  attempts INTEGER NOT NULL DEFAULT 0,
  runner_host TEXT, runner_pid INTEGER, heartbeat_unix REAL,
  created_unix REAL NOT NULL, updated_unix REAL NOT NULL
);
CREATE INDEX cases_state ON cases(state);
CREATE TABLE campaign_cases (
  campaign_id INTEGER NOT NULL REFERENCES campaigns(campaign_id),
  case_id TEXT NOT NULL REFERENCES cases(case_id),
  PRIMARY KEY (campaign_id, case_id)
);
CREATE TABLE attempts (
  attempt_id INTEGER PRIMARY KEY,
  case_id TEXT NOT NULL REFERENCES cases(case_id),
  status TEXT NOT NULL,
  code_version TEXT, host TEXT, backend TEXT, rank INTEGER,
  start_unix REAL, end_unix REAL, wall_s REAL, cpu_user_s REAL, cpu_sys_s REAL, peak_rss_kb INTEGER,
  threads INTEGER, seed INTEGER, exit_code INTEGER, signal INTEGER,
  error TEXT, log_tail TEXT
);
CREATE INDEX attempts_case ON attempts(case_id);
CREATE TABLE results (
  case_id TEXT PRIMARY KEY REFERENCES cases(case_id),
  b REAL, delta_deg REAL, P_spin_h REAL, v_imp_mps REAL,
  rubble_version TEXT, physics_version INTEGER, seed INTEGER,
  N_t INTEGER, N_p INTEGER, M_t_kg REAL, M_p_kg REAL, R_t_m REAL, R_p_m REAL, r_particle_m REAL,
  density_t_kgm3 REAL, packing_fraction_t REAL, omega_crit_rad_s REAL, t_dyn_s REAL,
  k_n_kg_s2 REAL, k_t_kg_s2 REAL, tau_s REAL, dt_s REAL, dt_limited_by TEXT, steps INTEGER, t_end_s REAL,
  t_sim_s REAL, gravity_method TEXT, theta REAL, gravity_every INTEGER, stop_reason TEXT,
  M_tot_kg REAL, M_LR_kg REAL, M_LR_over_M_tot REAL, M_SLR_kg REAL, M_SLR_over_M_tot REAL,
  n_fragments INTEGER, n_LR INTEGER, M_proj_in_LR_kg REAL, LR_spin_period_h REAL,
  LR_axis_ratio_b_over_a REAL, LR_axis_ratio_c_over_a REAL, bound_iterations INTEGER,
  energy_drift_rel REAL, angmom_drift_rel REAL, max_overlap_frac REAL, max_overlap_step INTEGER,
  energy_kinetic_J REAL, energy_rotational_J REAL, energy_gravitational_J REAL, energy_spring_J REAL,
  energy_dissipated_J REAL, energy_total_J REAL, warnings_json TEXT,
  solve_wall_s REAL, phase_pile_s REAL, phase_setup_s REAL, phase_neighbours_s REAL, phase_contacts_s REAL,
  phase_gravity_s REAL, phase_integrate_s REAL, phase_outcome_s REAL, phase_output_s REAL,
  particle_steps_per_s REAL, threads INTEGER,
  result_json TEXT NOT NULL
);
CREATE TABLE provenance (
  case_id TEXT NOT NULL REFERENCES cases(case_id),
  kind TEXT NOT NULL CHECK (kind IN ('lon', 'lat')),
  bin INTEGER NOT NULL,
  lo_deg REAL, hi_deg REAL, mass_kg REAL, mass_in_LR_kg REAL,
  PRIMARY KEY (case_id, kind, bin)
);
CREATE TABLE runs (
  run_id INTEGER PRIMARY KEY,
  campaign TEXT, host TEXT, pid INTEGER, backend TEXT, jobs INTEGER, threads_per_job INTEGER,
  start_unix REAL, heartbeat_unix REAL, end_unix REAL, ended_how TEXT, eta_s REAL, s_per_cost REAL
);
)SQL",
    // 1 -> 2: a campaign is its current file. Cases an edit dropped stay (their results too) but are flagged
    // superseded and left out of status, results and analyze (docs/sweep.md, "Editing a campaign").
    R"SQL(
ALTER TABLE campaign_cases ADD COLUMN superseded_unix REAL;
)SQL",
    // 2 -> 3: replicas (docs/sweep.md): the replica index of a case (0 = the scene as given).
    R"SQL(
ALTER TABLE cases ADD COLUMN replica INTEGER NOT NULL DEFAULT 0;
ALTER TABLE results ADD COLUMN replica INTEGER;
)SQL",
};
constexpr int kMigrationCount = sizeof(kMigrations) / sizeof(kMigrations[0]);
static_assert(kMigrationCount == Store::kSchemaVersion);

enum class Kind { Real, Integer, Text, JsonText };
struct ResultColumn {
  const char* column;
  const char* pointer; // into result.json
  Kind kind;
};
// Every scalar field of result.json (docs/result.md), units in the column names.
const ResultColumn kResultColumns[] = {
    {"rubble_version", "/rubble_version", Kind::Text},
    {"physics_version", "/physics_version", Kind::Integer},
    {"seed", "/seed", Kind::Integer},
    {"replica", "/replica", Kind::Integer},
    {"N_t", "/bodies/N_t", Kind::Integer},
    {"N_p", "/bodies/N_p", Kind::Integer},
    {"M_t_kg", "/bodies/M_t_kg", Kind::Real},
    {"M_p_kg", "/bodies/M_p_kg", Kind::Real},
    {"R_t_m", "/bodies/R_t_m", Kind::Real},
    {"R_p_m", "/bodies/R_p_m", Kind::Real},
    {"r_particle_m", "/bodies/r_particle_m", Kind::Real},
    {"density_t_kgm3", "/bodies/density_t_kgm3", Kind::Real},
    {"packing_fraction_t", "/bodies/packing_fraction_t", Kind::Real},
    {"omega_crit_rad_s", "/bodies/omega_crit_rad_s", Kind::Real},
    {"t_dyn_s", "/bodies/t_dyn_s", Kind::Real},
    {"k_n_kg_s2", "/numerics/k_n_kg_s2", Kind::Real},
    {"k_t_kg_s2", "/numerics/k_t_kg_s2", Kind::Real},
    {"tau_s", "/numerics/tau_s", Kind::Real},
    {"dt_s", "/numerics/dt_s", Kind::Real},
    {"dt_limited_by", "/numerics/dt_limited_by", Kind::Text},
    {"steps", "/numerics/steps", Kind::Integer},
    {"t_end_s", "/numerics/t_end_s", Kind::Real},
    {"t_sim_s", "/numerics/t_sim_s", Kind::Real},
    {"gravity_method", "/numerics/gravity_method", Kind::Text},
    {"theta", "/numerics/theta", Kind::Real},
    {"gravity_every", "/numerics/gravity_every", Kind::Integer},
    {"stop_reason", "/numerics/stop_reason", Kind::Text},
    {"M_tot_kg", "/outcome/M_tot_kg", Kind::Real},
    {"M_LR_kg", "/outcome/M_LR_kg", Kind::Real},
    {"M_LR_over_M_tot", "/outcome/M_LR_over_M_tot", Kind::Real},
    {"M_SLR_kg", "/outcome/M_SLR_kg", Kind::Real},
    {"M_SLR_over_M_tot", "/outcome/M_SLR_over_M_tot", Kind::Real},
    {"n_fragments", "/outcome/n_fragments", Kind::Integer},
    {"n_LR", "/outcome/n_LR", Kind::Integer},
    {"M_proj_in_LR_kg", "/outcome/M_proj_in_LR_kg", Kind::Real},
    {"LR_spin_period_h", "/outcome/LR_spin_period_h", Kind::Real},
    {"LR_axis_ratio_b_over_a", "/outcome/LR_axis_ratio_b_over_a", Kind::Real},
    {"LR_axis_ratio_c_over_a", "/outcome/LR_axis_ratio_c_over_a", Kind::Real},
    {"bound_iterations", "/outcome/bound_iterations", Kind::Integer},
    {"energy_drift_rel", "/diagnostics/energy_drift_rel", Kind::Real},
    {"angmom_drift_rel", "/diagnostics/angmom_drift_rel", Kind::Real},
    {"max_overlap_frac", "/diagnostics/max_overlap_frac", Kind::Real},
    {"max_overlap_step", "/diagnostics/max_overlap_step", Kind::Integer},
    {"energy_kinetic_J", "/diagnostics/energy_ledger_J/end/kinetic", Kind::Real},
    {"energy_rotational_J", "/diagnostics/energy_ledger_J/end/rotational", Kind::Real},
    {"energy_gravitational_J", "/diagnostics/energy_ledger_J/end/gravitational", Kind::Real},
    {"energy_spring_J", "/diagnostics/energy_ledger_J/end/spring", Kind::Real},
    {"energy_dissipated_J", "/diagnostics/energy_ledger_J/end/dissipated", Kind::Real},
    {"energy_total_J", "/diagnostics/energy_ledger_J/end/total", Kind::Real},
    {"warnings_json", "/diagnostics/warnings", Kind::JsonText},
    {"solve_wall_s", "/timing/wall_s", Kind::Real},
    {"phase_pile_s", "/timing/phases_s/pile", Kind::Real},
    {"phase_setup_s", "/timing/phases_s/setup", Kind::Real},
    {"phase_neighbours_s", "/timing/phases_s/neighbours", Kind::Real},
    {"phase_contacts_s", "/timing/phases_s/contacts", Kind::Real},
    {"phase_gravity_s", "/timing/phases_s/gravity", Kind::Real},
    {"phase_integrate_s", "/timing/phases_s/integrate", Kind::Real},
    {"phase_outcome_s", "/timing/phases_s/outcome", Kind::Real},
    {"phase_output_s", "/timing/phases_s/output", Kind::Real},
    {"particle_steps_per_s", "/timing/particle_steps_per_s", Kind::Real},
    {"threads", "/timing/threads", Kind::Integer},
};

// A number from JSON; "inf" strings and nulls are NULL (inf is stored as NULL, docs/database.md).
std::optional<double> json_real(const nlohmann::json& v) {
  if (v.is_number()) {
    const double x = v.get<double>();
    if (std::isfinite(x)) return x;
  }
  return std::nullopt;
}

void json_bind(Stmt& s, int i, const nlohmann::json& v, Kind kind) {
  if (v.is_null()) {
    s.bind_null(i);
    return;
  }
  switch (kind) {
  case Kind::Real:
    s.bind(i, json_real(v));
    break;
  case Kind::Integer:
    if (v.is_number())
      s.bind(i, static_cast<std::int64_t>(v.get<double>()));
    else
      s.bind_null(i);
    break;
  case Kind::Text:
    v.is_string() ? s.bind(i, v.get<std::string>()) : s.bind(i, v.dump());
    break;
  case Kind::JsonText:
    s.bind(i, v.dump());
    break;
  }
}

const nlohmann::json& json_at(const nlohmann::json& j, const char* pointer) {
  static const nlohmann::json null;
  const nlohmann::json::json_pointer p(pointer);
  return j.contains(p) ? j.at(p) : null;
}

std::optional<double> inf_as_null(double x) {
  return std::isinf(x) ? std::nullopt : std::optional<double>(x);
}

void provenance_insert(sqlite3* db, const std::string& case_id, const char* kind,
                       const std::vector<double>& edges, const std::vector<double>& mass,
                       const std::vector<double>& mass_in_LR) {
  Stmt s(db, "INSERT OR REPLACE INTO provenance (case_id, kind, bin, lo_deg, hi_deg, mass_kg, mass_in_LR_kg) "
             "VALUES (?, ?, ?, ?, ?, ?, ?)");
  for (std::size_t k = 0; k < mass.size(); ++k) {
    s.bind(1, case_id).bind(2, kind).bind(3, static_cast<std::int64_t>(k));
    s.bind(4, k < edges.size() ? std::optional<double>(edges[k]) : std::nullopt);
    s.bind(5, k + 1 < edges.size() ? std::optional<double>(edges[k + 1]) : std::nullopt);
    s.bind(6, mass[k]).bind(7, k < mass_in_LR.size() ? std::optional<double>(mass_in_LR[k]) : std::nullopt);
    s.run();
  }
}

std::vector<double> json_doubles(const nlohmann::json& j, const char* pointer) {
  std::vector<double> out;
  const auto& v = json_at(j, pointer);
  if (v.is_array())
    for (const auto& x : v) out.push_back(x.is_number() ? x.get<double>() : std::nan(""));
  return out;
}

} // namespace

struct Store::Impl {
  sqlite3* db = nullptr;
  bool read_only = false;
  ~Impl() { sqlite3_close_v2(db); }
};

Store::Store(Impl* impl) : impl_(impl) {}
Store::~Store() {
  delete impl_;
}
Store::Store(Store&& o) noexcept : impl_(o.impl_) {
  o.impl_ = nullptr;
}
Store& Store::operator=(Store&& o) noexcept {
  std::swap(impl_, o.impl_);
  return *this;
}

Store Store::open(const std::filesystem::path& path, bool read_only) {
  auto impl = std::make_unique<Impl>();
  impl->read_only = read_only;
  int flags = read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw std::runtime_error(fmt::format("{}: is a directory, not a database file (--db names the file, e.g. "
                                         "{}/results.sqlite)",
                                         path.string(), path.string()));
  if (read_only && !std::filesystem::exists(path))
    throw std::runtime_error(fmt::format("{}: no such database", path.string()));
  std::string name = path.string();
  // A WAL database needs its -shm file; in a directory we cannot write (a shared, archived or read-only
  // copy) SQLite cannot create it. Nobody can be writing there, so read it as immutable.
  const auto dir = std::filesystem::absolute(path).parent_path();
  if (read_only && access(dir.c_str(), W_OK) != 0 && !std::filesystem::exists(name + "-shm")) {
    std::string uri = "file:";
    for (unsigned char ch : std::filesystem::absolute(path).string())
      uri += std::isalnum(ch) || ch == '/' || ch == '.' || ch == '-' || ch == '_'
                 ? std::string(1, static_cast<char>(ch))
                 : fmt::format("%{:02X}", ch);
    name = uri + "?immutable=1";
    flags |= SQLITE_OPEN_URI;
  }
  if (sqlite3_open_v2(name.c_str(), &impl->db, flags, nullptr) != SQLITE_OK)
    throw std::runtime_error(fmt::format("{}: cannot open database: {}", path.string(),
                                         impl->db ? sqlite3_errmsg(impl->db) : "out of memory"));
  sqlite3_busy_timeout(impl->db, 30000); // the one writer's transactions are short; readers wait, not fail
  try {
    int version = 0;
    {
      Stmt s(impl->db, "PRAGMA user_version");
      if (s.step()) version = static_cast<int>(s.integer(0));
    }
    if (version > kSchemaVersion)
      throw std::runtime_error(fmt::format(
          "schema version {} is newer than this rubble's ({}); upgrade rubble", version, kSchemaVersion));
    if (!read_only) {
      db_exec(impl->db, "PRAGMA journal_mode=WAL");
      db_exec(impl->db, "PRAGMA foreign_keys=ON");
      for (int v = version; v < kMigrationCount; ++v) {
        Transaction t(impl->db);
        db_exec(impl->db, kMigrations[v]);
        db_exec(impl->db, fmt::format("PRAGMA user_version = {}", v + 1));
        t.commit();
      }
      views_ensure(impl->db);
    } else if (version < kSchemaVersion) {
      throw std::runtime_error(
          fmt::format("schema version {} is older than {}: open it once for writing (e.g. "
                      "`rubble run`) to migrate",
                      version, kSchemaVersion));
    }
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}: {}", path.string(), e.what()));
  }
  return Store(impl.release());
}

int Store::schema_version() const {
  Stmt s(impl_->db, "PRAGMA user_version");
  return s.step() ? static_cast<int>(s.integer(0)) : 0;
}

std::int64_t Store::campaign_ensure(const std::string& name, const std::string& description) {
  Transaction t(impl_->db);
  Stmt(impl_->db, "INSERT INTO campaigns (name, description, created_unix) VALUES (?, ?, ?) "
                  "ON CONFLICT(name) DO UPDATE SET description = excluded.description")
      .bind(1, name)
      .bind(2, description)
      .bind(3, unix_now())
      .run();
  Stmt q(impl_->db, "SELECT campaign_id FROM campaigns WHERE name = ?");
  q.bind(1, name);
  q.step();
  const auto id = q.integer(0);
  while (q.step()) {
  }
  t.commit();
  return id;
}

std::vector<std::string> Store::campaign_names() const {
  std::vector<std::string> out;
  Stmt s(impl_->db, "SELECT name FROM campaigns ORDER BY name");
  while (s.step()) out.push_back(s.text(0));
  return out;
}

void Store::campaign_cases_add(std::int64_t campaign_id, const std::string& yaml_text,
                               const std::vector<Case>& cases) {
  Transaction t(impl_->db);
  Stmt(impl_->db, "UPDATE campaigns SET yaml_text = ? WHERE campaign_id = ?")
      .bind(1, yaml_text)
      .bind(2, campaign_id)
      .run();
  Stmt ins(impl_->db,
           "INSERT OR IGNORE INTO cases (case_id, physics_version, b, delta_deg, P_spin_h, v_imp_mps, N_t, "
           "N_p, t_end_tdyn, seed, scene_json, cost_particle_steps, created_unix, updated_unix, replica) "
           "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  const double now = unix_now();
  // The file as it is now is the campaign: every link is superseded, then the current cases' links revived.
  Stmt(impl_->db,
       "UPDATE campaign_cases SET superseded_unix = ? WHERE campaign_id = ? AND superseded_unix IS "
       "NULL")
      .bind(1, now)
      .bind(2, campaign_id)
      .run();
  Stmt link(impl_->db,
            "INSERT INTO campaign_cases (campaign_id, case_id) VALUES (?, ?) ON CONFLICT DO UPDATE "
            "SET superseded_unix = NULL");
  for (const auto& c : cases) {
    const auto& p = c.params;
    ins.bind(1, c.id)
        .bind(2, kPhysicsVersion)
        .bind(3, p.b)
        .bind(4, p.delta_deg)
        .bind(5, inf_as_null(p.P_spin_h));
    ins.bind(6, p.v_imp_mps).bind(7, p.N_t).bind(8, scene_projectile_count(p)).bind(9, p.t_end_tdyn);
    ins.bind(10, static_cast<std::int64_t>(p.seed)).bind(11, c.scene.dump()).bind(12, c.cost).bind(13, now);
    ins.bind(14, now).bind(15, p.replica).run();
    link.bind(1, campaign_id).bind(2, c.id).run();
  }
  t.commit();
}

std::map<std::string, Store::CaseStatus> Store::case_statuses(const std::string& campaign) const {
  std::map<std::string, CaseStatus> out;
  const std::string sql =
      "SELECT c.case_id, c.state, c.attempts, c.runner_host, c.runner_pid, c.heartbeat_unix, "
      "c.cost_particle_steps "
      "FROM cases c" +
      std::string(campaign.empty() ? ""
                                   : " JOIN campaign_cases cc ON cc.case_id = c.case_id JOIN campaigns g ON "
                                     "g.campaign_id = cc.campaign_id WHERE g.name = ? AND "
                                     "cc.superseded_unix IS NULL");
  Stmt s(impl_->db, sql);
  if (!campaign.empty()) s.bind(1, campaign);
  while (s.step()) {
    CaseStatus c;
    c.case_id = s.text(0);
    c.state = s.text(1);
    c.attempts = static_cast<int>(s.integer(2));
    c.runner_host = s.text(3);
    c.runner_pid = s.integer(4);
    c.heartbeat_unix = s.real(5);
    c.cost = s.real(6);
    out.emplace(c.case_id, c);
  }
  return out;
}

void Store::case_claim(const std::string& case_id, const std::string& host, std::int64_t pid) {
  Transaction t(impl_->db);
  const double now = unix_now();
  Stmt(impl_->db, "UPDATE cases SET state = 'running', runner_host = ?, runner_pid = ?, heartbeat_unix = ?, "
                  "updated_unix = ? WHERE case_id = ?")
      .bind(1, host)
      .bind(2, pid)
      .bind(3, now)
      .bind(4, now)
      .bind(5, case_id)
      .run();
  t.commit();
}

void Store::case_requeue(const std::string& case_id) {
  Transaction t(impl_->db);
  Stmt(impl_->db,
       "UPDATE cases SET state = 'pending', runner_host = NULL, runner_pid = NULL, updated_unix = ? "
       "WHERE case_id = ? AND state = 'running'")
      .bind(1, unix_now())
      .bind(2, case_id)
      .run();
  t.commit();
}

void Store::cases_heartbeat(const std::vector<std::string>& case_ids) {
  if (case_ids.empty()) return;
  Transaction t(impl_->db);
  Stmt s(impl_->db, "UPDATE cases SET heartbeat_unix = ? WHERE case_id = ?");
  const double now = unix_now();
  for (const auto& id : case_ids) s.bind(1, now).bind(2, id).run();
  t.commit();
}

void Store::attempt_record(const Attempt& a, const std::string& new_state, const std::string* result_json) {
  nlohmann::json result;
  if (result_json)
    result = nlohmann::json::parse(*result_json); // before the transaction: a bad file changes nothing
  Transaction t(impl_->db);
  auto* db = impl_->db;
  Stmt(db, "INSERT INTO attempts (case_id, status, code_version, host, backend, rank, start_unix, end_unix, "
           "wall_s, "
           "cpu_user_s, cpu_sys_s, peak_rss_kb, threads, seed, exit_code, signal, error, log_tail) "
           "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
      .bind(1, a.case_id)
      .bind(2, a.status)
      .bind(3, a.code_version)
      .bind(4, a.host)
      .bind(5, a.backend)
      .bind(6, a.rank)
      .bind(7, a.start_unix)
      .bind(8, a.end_unix)
      .bind(9, a.wall_s)
      .bind(10, a.cpu_user_s)
      .bind(11, a.cpu_sys_s)
      .bind(12, a.peak_rss_kb)
      .bind(13, a.threads)
      .bind(14, static_cast<std::int64_t>(a.seed))
      .bind(15, a.exit_code)
      .bind(16, a.signal)
      .bind(17, a.error)
      .bind(18, a.log_tail)
      .run();
  const bool counts = a.status != "interrupted";
  Stmt(db, "UPDATE cases SET state = ?, attempts = attempts + ?, runner_host = NULL, runner_pid = NULL, "
           "updated_unix = ? WHERE case_id = ?")
      .bind(1, new_state)
      .bind(2, counts ? 1 : 0)
      .bind(3, unix_now())
      .bind(4, a.case_id)
      .run();
  if (result_json) {
    std::string cols = "case_id, b, delta_deg, P_spin_h, v_imp_mps, result_json", marks = "?, ?, ?, ?, ?, ?";
    for (const auto& c : kResultColumns) {
      cols += fmt::format(", {}", c.column);
      marks += ", ?";
    }
    Stmt s(db, fmt::format("INSERT OR REPLACE INTO results ({}) VALUES ({})", cols, marks));
    // The collision parameters come from the case row (the solver echoes them in result.json's scene).
    Stmt p(db, "SELECT b, delta_deg, P_spin_h, v_imp_mps FROM cases WHERE case_id = ?");
    p.bind(1, a.case_id);
    if (!p.step()) throw DbError(fmt::format("unknown case {}", a.case_id));
    s.bind(1, a.case_id);
    for (int k = 0; k < 4; ++k) p.is_null(k) ? s.bind_null(2 + k) : s.bind(2 + k, p.real(k));
    while (p.step()) {
    }
    s.bind(6, *result_json);
    int i = 7;
    for (const auto& c : kResultColumns) json_bind(s, i++, json_at(result, c.pointer), c.kind);
    s.run();
    Stmt(db, "DELETE FROM provenance WHERE case_id = ?").bind(1, a.case_id).run();
    provenance_insert(db, a.case_id, "lon", json_doubles(result, "/outcome/provenance/lon_bin_edges_deg"),
                      json_doubles(result, "/outcome/provenance/lon_mass_kg"),
                      json_doubles(result, "/outcome/provenance/lon_mass_in_LR_kg"));
    provenance_insert(db, a.case_id, "lat", json_doubles(result, "/outcome/provenance/lat_bin_edges_deg"),
                      json_doubles(result, "/outcome/provenance/lat_mass_kg"),
                      json_doubles(result, "/outcome/provenance/lat_mass_in_LR_kg"));
  }
  t.commit();
}

namespace {

// One imported row as a done case linked to the campaign (no transaction of its own). `extra` goes into the
// row's result_json (where it came from).
void import_row_insert(sqlite3* db, std::int64_t campaign_id, const OutcomeRow& row, const std::string& id,
                       const nlohmann::json& extra) {
  const auto P = inf_as_null(row.P_spin_h);
  nlohmann::json result = {{"imported", true},
                           {"scene",
                            {{"b", row.b},
                             {"delta_deg", row.delta_deg},
                             {"P_spin_h", P ? nlohmann::json(*P) : nlohmann::json("inf")},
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
  const auto P = inf_as_null(row.P_spin_h);
  std::string id = row.case_id;
  if (id.empty()) {
    nlohmann::json key = {{"import", true},
                          {"b", row.b},
                          {"delta_deg", row.delta_deg},
                          {"P_spin_h", P ? nlohmann::json(*P) : nlohmann::json("inf")},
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
  auto* db = impl_->db;
  const std::string sql =
      "SELECT r.case_id, r.b, r.delta_deg, r.P_spin_h, r.v_imp_mps, r.M_LR_over_M_tot, r.M_t_kg, r.R_t_m, "
      "r.M_p_kg, "
      "r.R_p_m, c.replica FROM results r JOIN cases c ON c.case_id = r.case_id" +
      std::string(campaign.empty()
                      ? " WHERE c.state = 'done'"
                      : " JOIN campaign_cases cc ON cc.case_id = r.case_id JOIN campaigns g ON "
                        "g.campaign_id = cc.campaign_id WHERE c.state = 'done' AND g.name = ? AND "
                        "cc.superseded_unix IS NULL") +
      " ORDER BY r.b, r.delta_deg, r.P_spin_h IS NULL, r.P_spin_h, r.v_imp_mps";
  Stmt s(db, sql);
  if (!campaign.empty()) s.bind(1, campaign);
  std::vector<OutcomeRow> out;
  while (s.step()) {
    OutcomeRow r;
    r.case_id = s.text(0);
    r.b = s.real(1);
    r.delta_deg = s.real(2);
    r.P_spin_h = s.is_null(3) ? std::numeric_limits<double>::infinity() : s.real(3);
    r.v_imp_mps = s.real(4);
    r.M_LR_over_M_tot = s.is_null(5) ? std::nan("") : s.real(5);
    r.bodies = {s.real(6), s.real(7), s.real(8), s.real(9)};
    r.replica = s.is_null(10) ? 0 : static_cast<int>(s.integer(10));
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

std::int64_t Store::run_begin(const std::string& campaign, const std::string& host, std::int64_t pid,
                              int jobs, int threads_per_job, const std::string& backend) {
  Transaction t(impl_->db);
  const double now = unix_now();
  Stmt(impl_->db,
       "INSERT INTO runs (campaign, host, pid, backend, jobs, threads_per_job, start_unix, heartbeat_unix) "
       "VALUES (?, ?, ?, ?, ?, ?, ?, ?)")
      .bind(1, campaign)
      .bind(2, host)
      .bind(3, pid)
      .bind(4, backend)
      .bind(5, jobs)
      .bind(6, threads_per_job)
      .bind(7, now)
      .bind(8, now)
      .run();
  const auto id = sqlite3_last_insert_rowid(impl_->db);
  t.commit();
  return id;
}

void Store::run_update(std::int64_t run_id, double eta_s, double s_per_cost) {
  Transaction t(impl_->db);
  Stmt(impl_->db, "UPDATE runs SET heartbeat_unix = ?, eta_s = ?, s_per_cost = ? WHERE run_id = ?")
      .bind(1, unix_now())
      .bind(2, eta_s)
      .bind(3, s_per_cost)
      .bind(4, run_id)
      .run();
  t.commit();
}

void Store::run_end(std::int64_t run_id, const std::string& how) {
  Transaction t(impl_->db);
  Stmt(impl_->db, "UPDATE runs SET end_unix = ?, ended_how = ? WHERE run_id = ?")
      .bind(1, unix_now())
      .bind(2, how)
      .bind(3, run_id)
      .run();
  t.commit();
}

double Store::seconds_per_cost() const {
  Stmt s(impl_->db,
         "SELECT SUM(a.wall_s * a.threads), SUM(c.cost_particle_steps) FROM attempts a JOIN cases c ON "
         "c.case_id = a.case_id WHERE a.status = 'ok' AND c.cost_particle_steps > 0 AND a.threads > 0");
  if (!s.step() || s.is_null(0) || s.real(1) <= 0) return 0;
  const double r = s.real(0) / s.real(1);
  while (s.step()) {
  }
  return r;
}

Store::Table Store::query(const std::string& sql) const {
  Table t;
  Stmt s(impl_->db, sql);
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

namespace {

// Refuses what a read-only connection would still allow: attaching (and so creating) another database file,
// and PRAGMAs that set something.
int query_authorizer(void*, int action, const char*, const char* arg2, const char*, const char*) {
  if (action == SQLITE_ATTACH || action == SQLITE_DETACH) return SQLITE_DENY;
  if (action == SQLITE_PRAGMA && arg2 != nullptr) return SQLITE_DENY;
  return SQLITE_OK;
}

// Authorizer in place for one scope (the report commands' own queries run without it).
struct AuthorizerScope {
  sqlite3* db;
  explicit AuthorizerScope(sqlite3* d) : db(d) { sqlite3_set_authorizer(db, query_authorizer, nullptr); }
  ~AuthorizerScope() { sqlite3_set_authorizer(db, nullptr, nullptr); }
};

} // namespace

void Store::query_readonly(const std::string& sql,
                           const std::function<void(const std::vector<std::string>&)>& on_columns,
                           const std::function<void(const Row&)>& on_row) const {
  const AuthorizerScope auth(impl_->db);
  sqlite3_stmt* raw = nullptr;
  const char* tail = nullptr;
  if (sqlite3_prepare_v2(impl_->db, sql.c_str(), static_cast<int>(sql.size()), &raw, &tail) != SQLITE_OK)
    throw ConfigError(fmt::format("SQL error: {}", sqlite3_errmsg(impl_->db)));
  std::unique_ptr<sqlite3_stmt, int (*)(sqlite3_stmt*)> stmt(raw, sqlite3_finalize);
  if (!stmt) throw DbError("SQL error: no statement");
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
    if (rc != SQLITE_ROW) throw DbError(fmt::format("SQL error: {}", sqlite3_errmsg(impl_->db)));
    for (int c = 0; c < n; ++c) {
      const auto* text = sqlite3_column_text(stmt.get(), c);
      row[c] = text ? std::optional<std::string>(std::string(reinterpret_cast<const char*>(text),
                                                             sqlite3_column_bytes(stmt.get(), c)))
                    : std::nullopt;
    }
    on_row(row);
  }
}

std::map<std::string, std::set<std::string>> Store::scene_keys_varying(const std::string& campaign) const {
  // Grid axes, replicas (same physics, another target) and keys that do not change the physics.
  static const std::set<std::string> kAxes{
      "b",          "delta_deg",      "P_spin_h",        "v_imp_mps", "seed", "replica", "replica_mode",
      "pile_cache", "snapshot_every", "snapshot_frames", "preset"};
  const std::string sql =
      "SELECT c.scene_json FROM cases c JOIN results r ON r.case_id = c.case_id" +
      std::string(campaign.empty()
                      ? " WHERE c.state = 'done'"
                      : " JOIN campaign_cases cc ON cc.case_id = c.case_id JOIN campaigns g ON "
                        "g.campaign_id = cc.campaign_id WHERE c.state = 'done' AND g.name = ? AND "
                        "cc.superseded_unix IS NULL");
  Stmt s(impl_->db, sql);
  if (!campaign.empty()) s.bind(1, campaign);
  std::map<std::string, std::set<std::string>> values;
  while (s.step()) {
    const auto scene = nlohmann::json::parse(s.is_null(0) ? "{}" : s.text(0), nullptr, false);
    if (!scene.is_object()) continue;
    for (const auto& [k, v] : scene.items())
      if (!kAxes.count(k)) values[k].insert(v.dump());
  }
  std::map<std::string, std::set<std::string>> varying;
  for (auto& [k, v] : values)
    if (v.size() > 1) varying[k] = std::move(v);
  return varying;
}

void Store::case_reset(const std::string& case_id) {
  Transaction t(impl_->db);
  Stmt(impl_->db, "UPDATE cases SET state = 'pending', attempts = 0, runner_host = NULL, runner_pid = NULL, "
                  "heartbeat_unix = NULL, updated_unix = ? WHERE case_id = ?")
      .bind(1, unix_now())
      .bind(2, case_id)
      .run();
  Stmt(impl_->db, "DELETE FROM provenance WHERE case_id = ?").bind(1, case_id).run();
  Stmt(impl_->db, "DELETE FROM results WHERE case_id = ?").bind(1, case_id).run();
  t.commit();
}

} // namespace rubble::sweep
