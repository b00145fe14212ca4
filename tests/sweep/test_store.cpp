// The results store: schema version, recording a result in one transaction, outcomes for the analysis,
// imports, read-only connections.
#include "sweep/campaign.hpp"
#include "sweep/store.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

using namespace rubble;
using namespace rubble::sweep;
namespace fs = std::filesystem;

namespace {

fs::path temp_db(const std::string& name) {
  const auto dir =
      fs::temp_directory_path() / ("rubble_test_store_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir / "r.sqlite";
}

std::string result_text(double m_lr) {
  nlohmann::json r = {
      {"rubble_version", "test"},
      {"physics_version", 1},
      {"seed", 1},
      {"bodies",
       {{"N_t", 50}, {"N_p", 5}, {"M_t_kg", 8.0e12}, {"M_p_kg", 8.0e11}, {"R_t_m", 990.0}, {"R_p_m", 460.0}}},
      {"numerics", {{"steps", 1234}, {"stop_reason", "t_end"}, {"dt_s", 0.5}, {"t_end_s", 1234.0}}},
      {"outcome",
       {{"M_LR_over_M_tot", m_lr},
        {"LR_spin_period_h", nullptr},
        {"n_fragments", 7},
        {"provenance",
         {{"lon_bin_edges_deg", {-180, -150, -120, -90, -60, -30, 0, 30, 60, 90, 120, 150, 180}},
          {"lon_mass_kg", std::vector<double>(12, 2.0)},
          {"lon_mass_in_LR_kg", std::vector<double>(12, 1.0)},
          {"lat_bin_edges_deg", {0, 10, 20, 30, 45, 60, 90}},
          {"lat_mass_kg", std::vector<double>(6, 4.0)},
          {"lat_mass_in_LR_kg", std::vector<double>(6, 3.0)}}}}},
      {"diagnostics",
       {{"energy_ledger_J",
         {{"start", {{"total", -1.0e9}}}, {"end", {{"kinetic", 2.5e8}, {"total", -1.5e9}}}}},
        {"warnings", {"a"}}}},
      {"timing", {{"wall_s", 2.5}, {"phases_s", {{"gravity", 1.25}}}, {"threads", 1}}}};
  return r.dump();
}

} // namespace

TEST(Store, CreatesTheSchemaAtTheCurrentVersion) {
  const auto db = temp_db("schema");
  {
    auto s = Store::open(db);
    EXPECT_EQ(s.schema_version(), Store::kSchemaVersion);
  }
  // Re-opening migrates nothing and keeps the version; read-only works too.
  auto s = Store::open(db, true);
  EXPECT_EQ(s.schema_version(), Store::kSchemaVersion);
  const auto t = s.query("PRAGMA journal_mode");
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(*t.rows[0][0], "wal");
}

TEST(Store, RecordsAResultWithEveryColumnAndProvenance) {
  const auto db = temp_db("record");
  auto s = Store::open(db);
  const auto c = campaign_parse(
      "name: t\ndefaults: {N_t: 50}\ngrid: [{b: 0.5, P_spin_h: [inf, 3], v_imp_mps: 7}]\n", "t");
  const auto id = s.campaign_ensure(c.name, c.description);
  s.campaign_cases_add(id, c.text, c.cases);
  ASSERT_EQ(c.cases.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    Store::Attempt a;
    a.case_id = c.cases[i].id;
    a.status = "ok";
    a.threads = 1;
    a.wall_s = 2.0;
    const auto text = result_text(0.5 + 0.1 * i);
    s.attempt_record(a, "done", &text);
  }
  const auto rows = s.outcomes("t");
  ASSERT_EQ(rows.size(), 2u);
  // Ordered by P with inf last; P = inf stored as NULL and read back as +inf.
  EXPECT_EQ(rows[0].P_spin_h, 3.0);
  EXPECT_TRUE(std::isinf(rows[1].P_spin_h));
  EXPECT_DOUBLE_EQ(rows[1].M_LR_over_M_tot, 0.5);
  EXPECT_DOUBLE_EQ(rows[0].b, 0.5);
  EXPECT_DOUBLE_EQ(rows[0].v_imp_mps, 7.0);
  EXPECT_DOUBLE_EQ(rows[0].bodies.M_t_kg, 8.0e12);
  EXPECT_DOUBLE_EQ(rows[0].bodies.R_p_m, 460.0);
  ASSERT_EQ(rows[0].lon_edges_deg.size(), 13u);
  ASSERT_EQ(rows[0].lon_mass_kg.size(), 12u);
  EXPECT_DOUBLE_EQ(rows[0].lon_edges_deg.front(), -180);
  EXPECT_DOUBLE_EQ(rows[0].lon_edges_deg.back(), 180);
  ASSERT_EQ(rows[0].lat_mass_in_LR_kg.size(), 6u);
  EXPECT_DOUBLE_EQ(rows[0].lat_mass_in_LR_kg[2], 3.0);
  const auto t = s.query("SELECT steps, stop_reason, n_fragments, energy_total_J, phase_gravity_s, "
                         "LR_spin_period_h, json_extract(result_json, '$.seed') FROM results LIMIT 1");
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(*t.rows[0][0], "1234");
  EXPECT_EQ(*t.rows[0][1], "t_end");
  EXPECT_EQ(*t.rows[0][2], "7");
  EXPECT_DOUBLE_EQ(std::stod(*t.rows[0][3]), -1.5e9);
  EXPECT_DOUBLE_EQ(std::stod(*t.rows[0][4]), 1.25);
  EXPECT_FALSE(t.rows[0][5].has_value()); // null = not rotating
  EXPECT_EQ(*t.rows[0][6], "1");
  // result.json nests the ledger as start / end: the columns are the end state (issue 11: they were empty).
  const auto e = s.query("SELECT energy_kinetic_J, energy_total_J FROM results LIMIT 1");
  ASSERT_TRUE(e.rows[0][0].has_value());
  EXPECT_DOUBLE_EQ(std::stod(*e.rows[0][0]), 2.5e8);
  // The cost model's view of the two attempts: 2 thread-s each, half the planned steps (1234 of 1234 / 0.5),
  // the 55 particles of the result.
  const auto samples = s.cost_samples();
  ASSERT_EQ(samples.size(), 2u);
  for (const auto& x : samples) {
    EXPECT_DOUBLE_EQ(x.core_s, 2.0);
    EXPECT_DOUBLE_EQ(x.steps_fraction, 0.5);
    EXPECT_DOUBLE_EQ(x.features.particles, 55);
    EXPECT_GT(x.features.particle_steps, 0);
  }
}

TEST(Store, ABadResultFileChangesNothing) {
  const auto db = temp_db("bad");
  auto s = Store::open(db);
  const auto c = campaign_parse("name: t\ngrid: [{v_imp_mps: 7}]\n", "t");
  s.campaign_cases_add(s.campaign_ensure("t", ""), c.text, c.cases);
  Store::Attempt a;
  a.case_id = c.cases[0].id;
  a.status = "ok";
  const std::string broken = "{\"outcome\": ";
  EXPECT_ANY_THROW(s.attempt_record(a, "done", &broken));
  EXPECT_EQ(s.query("SELECT COUNT(*) FROM attempts").rows[0][0], "0");
  EXPECT_EQ(s.case_statuses("t").at(c.cases[0].id).state, "pending");
}

TEST(Store, ImportedOutcomesComeBack) {
  const auto db = temp_db("import");
  auto s = Store::open(db);
  OutcomeRow r;
  r.b = 0;
  r.delta_deg = 90;
  r.P_spin_h = INFINITY;
  r.v_imp_mps = 9;
  r.M_LR_over_M_tot = 0.42;
  r.bodies = {1e13, 1000, 1e12, 464};
  r.lat_edges_deg = {0, 45, 90};
  r.lat_mass_kg = {5, 5};
  r.lat_mass_in_LR_kg = {2, 3};
  s.outcome_import("paper", r);
  s.outcome_import("paper", r); // idempotent: same parameters, same imported case
  const auto rows = s.outcomes("paper");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_TRUE(std::isinf(rows[0].P_spin_h));
  EXPECT_DOUBLE_EQ(rows[0].M_LR_over_M_tot, 0.42);
  EXPECT_DOUBLE_EQ(rows[0].bodies.R_p_m, 464);
  EXPECT_EQ(rows[0].lat_edges_deg, (std::vector<double>{0, 45, 90}));
  EXPECT_EQ(rows[0].lat_mass_in_LR_kg, (std::vector<double>{2, 3}));
  EXPECT_EQ(s.campaign_names(), std::vector<std::string>{"paper"});
  EXPECT_TRUE(s.outcomes("other").empty());
}

TEST(Store, ACopyWithItsLiveLogInAnUnwritableFolderIsNotReadStale) {
  // A live database: a writer holds it open, so its last transaction sits in the -wal file, not in the main
  // file. Copied (main file and -wal, no -shm) into a folder we cannot write, an immutable read would miss
  // it.
  const auto db = temp_db("walcopy");
  auto writer = Store::open(db);
  writer.query("PRAGMA wal_autocheckpoint = 0"); // keep the transaction in the log
  writer.query("CREATE TABLE t (x)");
  writer.query("INSERT INTO t VALUES (1)");
  const fs::path copy = db.parent_path() / "copy.sqlite";
  fs::copy_file(db, copy, fs::copy_options::overwrite_existing);
  fs::copy_file(db.string() + "-wal", copy.string() + "-wal", fs::copy_options::overwrite_existing);
  ASSERT_GT(fs::file_size(copy.string() + "-wal"), 0u);
  // The folder's writability is the caller's test (access(W_OK), true for root everywhere): asked directly.
  EXPECT_EQ(store_read_only_open_mode(copy, false), ReadOnlyOpen::Refuse);
  EXPECT_EQ(store_read_only_open_mode(copy, true), ReadOnlyOpen::Normal);
  fs::remove(copy.string() + "-wal");
  EXPECT_EQ(store_read_only_open_mode(copy, false), ReadOnlyOpen::Immutable); // nothing to miss
  std::ofstream(copy.string() + "-wal").flush();                              // an empty log: the same
  EXPECT_EQ(store_read_only_open_mode(copy, false), ReadOnlyOpen::Immutable);
  std::ofstream(copy.string() + "-shm").flush(); // SQLite can use the folder's shared memory file
  EXPECT_EQ(store_read_only_open_mode(copy, false), ReadOnlyOpen::Normal);
}

TEST(Store, ReadOnlyRefusesWrites) {
  const auto db = temp_db("ro");
  { Store::open(db); }
  auto s = Store::open(db, true);
  EXPECT_THROW(s.query("DELETE FROM cases"), std::runtime_error);
  EXPECT_THROW(s.query("CREATE TABLE x (y)"), std::runtime_error);
  EXPECT_THROW(Store::open(db.parent_path() / "missing.sqlite", true), std::runtime_error);
}
