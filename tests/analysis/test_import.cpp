// Outcome tables (rubble import's input): well-formed rows read exactly, malformed rows named by file:line.
#include "analysis/bodies.hpp"
#include "analysis/outcome_table.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <sstream>

namespace rubble::analysis {
namespace {

const sweep::Bodies bodies = bodies_default();

TEST(OutcomeTable, ReadsWellFormedRowsAndInf) {
  std::istringstream in("# comment\n"
                        "b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot\n"
                        "0,90,inf,6,0.81\n"
                        "\n"
                        "-0.7, 90, 3, 25.5, 0.2\n");
  const auto t = outcome_table_parse(in, "t.csv", bodies);
  EXPECT_TRUE(t.errors.empty());
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_TRUE(std::isinf(t.rows[0].P_spin_h));
  EXPECT_EQ(t.rows[0].M_LR_over_M_tot, 0.81);
  EXPECT_EQ(t.rows[1].b, -0.7);
  EXPECT_EQ(t.rows[1].v_imp_mps, 25.5);
  EXPECT_EQ(t.rows[1].case_id, "import:t.csv:5");
  EXPECT_EQ(t.rows[1].bodies.M_t_kg, bodies.M_t_kg);
}

TEST(OutcomeTable, ColumnsInAnyOrder) {
  std::istringstream in("v_imp_mps,M_LR_over_M_tot,b,delta_deg,P_spin_h\n7,0.6,0.5,90,6\n");
  const auto t = outcome_table_parse(in, "t.csv", bodies);
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0].b, 0.5);
  EXPECT_EQ(t.rows[0].P_spin_h, 6.0);
  EXPECT_EQ(t.rows[0].v_imp_mps, 7.0);
}

TEST(OutcomeTable, MalformedRowsReportedWithFileLineAndReason) {
  std::istringstream in("b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot\n"
                        "0,90,inf,6,0.8\n"   // 2: fine
                        "0,90,inf,6\n"       // 3: field count
                        "0,90,inf,abc,0.8\n" // 4: not a number
                        "1.5,90,inf,6,0.8\n" // 5: |b| > 1
                        "0,90,-3,6,0.8\n"    // 6: negative period
                        "0,90,inf,6,1.2\n"   // 7: fraction > 1
                        "0,90,inf,inf,0.5\n" // 8: infinite speed
                        "0,200,6,6,0.5\n");  // 9: delta out of range
  const auto t = outcome_table_parse(in, "bad.csv", bodies);
  EXPECT_EQ(t.rows.size(), 1u);
  ASSERT_EQ(t.errors.size(), 7u);
  EXPECT_EQ(t.errors[0], "bad.csv:3: 4 fields, the header has 5");
  EXPECT_EQ(t.errors[1], "bad.csv:4: v_imp_mps 'abc' is not a number");
  EXPECT_EQ(t.errors[2], "bad.csv:5: |b| must be <= 1 (got 1.5)");
  EXPECT_NE(t.errors[3].find("bad.csv:6: P_spin_h"), std::string::npos);
  EXPECT_NE(t.errors[4].find("bad.csv:7: M_LR_over_M_tot"), std::string::npos);
  EXPECT_NE(t.errors[5].find("bad.csv:8: v_imp_mps"), std::string::npos);
  EXPECT_NE(t.errors[6].find("bad.csv:9: delta_deg"), std::string::npos);
}

TEST(OutcomeTable, BadHeaderStopsWithReason) {
  std::istringstream in("b,delta,P_spin_h,v_imp_mps,M_LR_over_M_tot\n0,90,inf,6,0.8\n");
  const auto t = outcome_table_parse(in, "h.csv", bodies);
  EXPECT_TRUE(t.rows.empty());
  ASSERT_EQ(t.errors.size(), 2u);
  EXPECT_EQ(t.errors[0].rfind("h.csv:1: unknown column 'delta'", 0), 0u);
  EXPECT_EQ(t.errors[1], "h.csv:1: missing column 'delta_deg'");
}

TEST(OutcomeTable, QuotedFieldsAndExtraColumnsAsSpreadsheetsWriteThem) {
  // A spreadsheet's export: quoted header names, a quoted number, an extra column (a note with a comma in
  // it).
  std::istringstream in("\"b\",\"delta_deg\",\"P_spin_h\",\"v_imp_mps\",\"M_LR_over_M_tot\",\"note\"\n"
                        "0,90,inf,\"6\",0.81,\"first, \"\"best\"\" run\"\n");
  const auto t = outcome_table_parse(in, "s.csv", bodies);
  EXPECT_TRUE(t.errors.empty()) << t.errors.front();
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(t.rows[0].v_imp_mps, 6.0);
  ASSERT_EQ(t.warnings.size(), 1u);
  EXPECT_EQ(t.warnings[0].rfind("s.csv:1: column 'note' ignored", 0), 0u) << t.warnings[0];
}

TEST(OutcomeTable, HexadecimalIsNotANumberHere) {
  // strtod reads 0x0 and 0x1p3; the scene parser refuses them, and so does the table.
  std::istringstream in(
      "b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot\n0x0,90,inf,6,0.8\n0,90,inf,0x1p3,0.8\n");
  const auto t = outcome_table_parse(in, "x.csv", bodies);
  EXPECT_TRUE(t.rows.empty());
  ASSERT_EQ(t.errors.size(), 2u);
  EXPECT_EQ(t.errors[0], "x.csv:2: b '0x0' is not a number");
  EXPECT_EQ(t.errors[1], "x.csv:3: v_imp_mps '0x1p3' is not a number");
}

TEST(OutcomeTable, WriteThenReadIsExact) {
  std::vector<sweep::OutcomeRow> rows(2);
  rows[0] = {"x",
             0.7,
             90,
             std::numeric_limits<double>::infinity(),
             12.345678901234567,
             0.123456789012345,
             {},
             {},
             {},
             {},
             {},
             {},
             {},
             0,
             ""};
  rows[1] = {"y", -0.5, 45, 4.5, 1.0 / 3.0, 2.0 / 3.0, {}, {}, {}, {}, {}, {}, {}, 0, ""};
  std::stringstream io;
  outcome_table_write(io, rows);
  const auto t = outcome_table_parse(io, "rt.csv", bodies);
  ASSERT_TRUE(t.errors.empty());
  ASSERT_EQ(t.rows.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(t.rows[i].b, rows[i].b);
    EXPECT_EQ(t.rows[i].delta_deg, rows[i].delta_deg);
    EXPECT_EQ(t.rows[i].P_spin_h, rows[i].P_spin_h);
    EXPECT_EQ(t.rows[i].v_imp_mps, rows[i].v_imp_mps);
    EXPECT_EQ(t.rows[i].M_LR_over_M_tot, rows[i].M_LR_over_M_tot);
  }
}

TEST(OutcomeTable, ShippedPublishedStyleTableReadsCleanly) {
  const auto t =
      outcome_table_read(std::string(RUBBLE_SOURCE_DIR) + "/tests/analysis/data/published_style.csv", bodies);
  EXPECT_TRUE(t.errors.empty()) << (t.errors.empty() ? "" : t.errors[0]);
  // 10 head-on groups (4 + 3 + 3 spins) x 6 speeds + 12 oblique groups x 6 speeds (see
  // make_published_style.py).
  EXPECT_EQ(t.rows.size(), 10u * 6u + 12u * 6u);
}

} // namespace
} // namespace rubble::analysis
