// `rubble import` and `rubble analyze` against a real results database (sweep::Store).
#include "analysis/bodies.hpp"
#include "analysis/commands.hpp"
#include "analysis/outcome_table.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unistd.h>

namespace rubble::analysis {
namespace {
namespace fs = std::filesystem;

const std::string published = std::string(RUBBLE_SOURCE_DIR) + "/tests/analysis/data/published_style.csv";

class Commands : public ::testing::Test {
protected:
  void SetUp() override {
    // The process id keeps two checkouts' suites running at once on one machine out of each other's way.
    dir_ = fs::temp_directory_path() /
           ("rubble_test_commands_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" +
            std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  // The published-style table imported as campaign "published"; returns the database path.
  std::string published_imported() {
    ImportOptions imp;
    imp.csv = published;
    imp.db = (dir_ / "r.sqlite").string();
    imp.campaign = "published";
    std::ostringstream out, err;
    EXPECT_EQ(import_command_run(imp, out, err), 0) << err.str();
    return imp.db;
  }
  fs::path dir_;
};

TEST_F(Commands, ImportRoundTripGivesTheSameTable) {
  ImportOptions opt;
  opt.csv = published;
  opt.db = (dir_ / "r.sqlite").string();
  opt.campaign = "published";
  std::ostringstream out, err;
  ASSERT_EQ(import_command_run(opt, out, err), 0) << err.str();
  const auto expected = outcome_table_read(published, import_bodies(opt)).rows;
  const auto got = sweep::Store::open(opt.db, true).outcomes("published");
  ASSERT_EQ(got.size(), expected.size());
  // The store orders by b, delta, P (inf last), v: compare as sets through the same order.
  auto key = [](const sweep::OutcomeRow& r) {
    return std::make_tuple(r.b, r.delta_deg, r.P_spin_h, r.v_imp_mps, r.M_LR_over_M_tot);
  };
  auto sorted = expected;
  std::sort(sorted.begin(), sorted.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
  auto got_sorted = got;
  std::sort(got_sorted.begin(), got_sorted.end(),
            [&](const auto& a, const auto& b) { return key(a) < key(b); });
  for (std::size_t i = 0; i < got.size(); ++i) {
    // SQLite REAL is an IEEE double: exact equality.
    EXPECT_EQ(key(got_sorted[i]), key(sorted[i])) << i;
    EXPECT_EQ(got_sorted[i].bodies.M_t_kg, sorted[i].bodies.M_t_kg);
    EXPECT_EQ(got_sorted[i].bodies.R_p_m, sorted[i].bodies.R_p_m);
  }
  // The table written back from the store reads as the input did.
  std::stringstream back;
  outcome_table_write(back, got);
  EXPECT_EQ(outcome_table_parse(back, "back.csv", import_bodies(opt)).rows.size(), expected.size());
  // Importing again replaces, not duplicates (case ids are FILE:LINE).
  ASSERT_EQ(import_command_run(opt, out, err), 0);
  EXPECT_EQ(sweep::Store::open(opt.db, true).outcomes("published").size(), expected.size());
}

TEST_F(Commands, ImportBodyOptionsAndDefaults) {
  ImportOptions opt;
  opt.M_t = 1e12;
  opt.R_t = 500;
  const auto b = import_bodies(opt);
  EXPECT_EQ(b.M_p_kg, 1e11);                        // 0.1 M_t
  EXPECT_NEAR(b.R_p_m, 500 * std::cbrt(0.1), 1e-9); // equal density
}

TEST_F(Commands, MalformedRowsRejectWholeImport) {
  const auto csv = dir_ / "bad.csv";
  std::ofstream(csv) << "b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot\n0,90,inf,6,0.8\n0,90,inf,x,0.8\n";
  ImportOptions opt;
  opt.csv = csv.string();
  opt.db = (dir_ / "r.sqlite").string();
  opt.campaign = "bad";
  std::ostringstream out, err;
  EXPECT_EQ(import_command_run(opt, out, err), exit_bad_input);
  EXPECT_NE(err.str().find("bad.csv:3: v_imp_mps 'x' is not a number"), std::string::npos) << err.str();
  EXPECT_FALSE(fs::exists(opt.db)); // nothing written, not even an empty database
  opt.skip_malformed = true;
  EXPECT_EQ(import_command_run(opt, out, err), exit_bad_input);
  EXPECT_EQ(sweep::Store::open(opt.db, true).outcomes("bad").size(), 1u);
}

TEST_F(Commands, AnalyzeImportedTableWritesSummaryAndFigures) {
  std::ostringstream out, err;
  AnalyzeOptions opt;
  opt.db = published_imported();
  opt.campaign = "published";
  opt.out = (dir_ / "analysis").string();
  ASSERT_EQ(analyze_command_run(opt, out, err), 0) << err.str();
  std::ifstream in(dir_ / "analysis" / "summary.json");
  const auto j = nlohmann::json::parse(in);
  // The shape.
  for (const char* k : {"bodies", "groups", "spin", "oblique"}) EXPECT_TRUE(j.contains(k)) << k;
  ASSERT_EQ(j["groups"].size(), 22u); // 10 head-on + 12 oblique groups in the table
  for (const auto& g : j["groups"])
    for (const char* k : {"b", "delta_deg", "P_spin_h", "n", "qstar_vline", "qstar_law", "max_residual"})
      EXPECT_TRUE(g.contains(k)) << k;
  EXPECT_TRUE(j["groups"].back()["P_spin_h"].is_null()); // b = 0.7, no spin: null
  for (const char* k : {"K_vline", "K_law", "cstar_vline", "cstar_law"})
    EXPECT_TRUE(j["spin"].contains(k)) << k;
  ASSERT_EQ(j["oblique"].size(), 2u);
  // The table was drawn with K = 0.3814 and noise 0.01: the law estimate within 3 stated stderr of it.
  const double K = j["spin"]["K_law"]["value"], K_err = j["spin"]["K_law"]["stderr"];
  EXPECT_LT(std::abs(K - 0.3814), 3 * K_err);
  // ... and (alpha, A) = (0.745, 0.845) for |b| = 0.7 within the 0.02 asked, noise included.
  EXPECT_NEAR(j["oblique"][1]["free"]["alpha"].get<double>(), 0.745, 0.02);
  EXPECT_NEAR(j["oblique"][1]["free"]["A"].get<double>(), 0.845, 0.02);
  // Every figure drawn except provenance (imported rows have none: noted).
  for (const auto& f : j["figures"]) {
    if (f["kind"] == "provenance") {
      EXPECT_FALSE(f["written"].get<bool>());
      continue;
    }
    EXPECT_TRUE(f["written"].get<bool>()) << f.dump();
    EXPECT_GT(fs::file_size(dir_ / "analysis" / f["png"].get<std::string>()), 5000u);
  }
  EXPECT_TRUE(fs::exists(dir_ / "analysis" / "summary.md"));
  EXPECT_NE(out.str().find("K (law)"), std::string::npos);
}

TEST_F(Commands, AnalyzeEmptyCampaignIsAnErrorNotACrash) {
  std::ostringstream out, err;
  AnalyzeOptions opt;
  opt.db = published_imported();
  opt.campaign = "nope";
  opt.out = (dir_ / "a").string();
  EXPECT_EQ(analyze_command_run(opt, out, err), exit_error);
  EXPECT_NE(err.str().find("campaigns: published"), std::string::npos) << err.str();
}

} // namespace
} // namespace rubble::analysis
