// The runner's side of the store: campaigns and their cases, the case lifecycle (pending -> running ->
// done | failed, requeue, reset), attempts with their results, runner sessions and the cost they measure.
#include "sweep/campaign.hpp"
#include "sweep/store_sql.hpp"

#include <algorithm>
#include <fmt/format.h>

namespace rubble::sweep {
namespace {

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

std::vector<double> json_doubles(const nlohmann::json& j, const char* pointer) {
  std::vector<double> out;
  const auto& v = json_at(j, pointer);
  if (v.is_array())
    for (const auto& x : v) out.push_back(x.is_number() ? x.get<double>() : std::nan(""));
  return out;
}

} // namespace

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
    const nlohmann::json scene = c.scene();
    ins.bind(1, c.id)
        .bind(2, scene_physics_version(scene))
        .bind(3, p.b)
        .bind(4, p.delta_deg)
        .bind(5, spin_to_sql(p.P_spin_h));
    ins.bind(6, p.v_imp_mps).bind(7, p.N_t).bind(8, scene_projectile_count(p)).bind(9, p.t_end_tdyn);
    ins.bind(10, static_cast<std::int64_t>(p.seed)).bind(11, scene.dump()).bind(12, c.cost).bind(13, now);
    ins.bind(14, now).bind(15, p.replica).run();
    link.bind(1, campaign_id).bind(2, c.id).run();
  }
  t.commit();
}

std::map<std::string, Store::CaseStatus> Store::case_statuses(const std::string& campaign) const {
  std::map<std::string, CaseStatus> out;
  const std::string sql =
      "SELECT c.case_id, c.state, c.attempts, c.runner_host, c.runner_pid, c.heartbeat_unix, "
      "c.cost_particle_steps, (SELECT CASE WHEN json_valid(r.result_json) THEN "
      "json_extract(r.result_json, '$.numerics.simd_target') END FROM results r WHERE r.case_id = c.case_id) "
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
    c.simd_target = s.is_null(7) ? "" : s.text(7);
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

std::vector<CostSample> Store::cost_samples() const {
  // One row per successful attempt whose result is kept: its thread-seconds without pile building, and the
  // steps it took of those planned (a resumed attempt took only those after its checkpoint).
  Stmt s(impl_->db,
         "SELECT r.N_t + r.N_p, c.cost_particle_steps, COALESCE(r.gravity_every, 1), "
         "COALESCE(json_extract(c.scene_json, '$.early_stop'), 0), "
         "(r.steps - COALESCE(json_extract(r.result_json, '$.timing.resumed_from_step'), 0)) * r.dt_s / "
         "r.t_end_s, "
         "(a.wall_s - COALESCE(r.phase_pile_s, 0)) * a.threads, a.threads "
         "FROM attempts a JOIN cases c ON c.case_id = a.case_id JOIN results r ON r.case_id = a.case_id "
         "WHERE a.status = 'ok' AND a.threads > 0 AND c.cost_particle_steps > 0 AND r.t_end_s > 0 AND r.dt_s "
         "> 0");
  std::vector<CostSample> out;
  while (s.step()) {
    CostSample x;
    x.features = {s.real(1), s.real(0), std::max(1.0, s.real(2)), s.real(3) != 0};
    x.steps_fraction = s.real(4);
    x.core_s = s.real(5);
    x.threads = static_cast<int>(s.real(6));
    out.push_back(x);
  }
  return out;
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
