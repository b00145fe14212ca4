// The results database (SQLite): campaigns, cases, attempts, results, provenance.
// Schema, versions and migrations: docs/database.md. One writer (the runner, or `rubble import`);
// any number of readers while a campaign runs (WAL mode).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rubble::sweep {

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
};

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

  // Every done case of a campaign (all campaigns when empty), ordered by b, delta, P, v.
  std::vector<OutcomeRow> outcomes(const std::string& campaign = "") const;

  struct Impl;

private:
  explicit Store(Impl* impl);
  Impl* impl_ = nullptr;
};

} // namespace rubble::sweep
