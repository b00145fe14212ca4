// Published-style outcome tables (CSV): b,delta_deg,P_spin_h,v_imp_mps,M_LR_over_M_tot, read for `rubble
// import` and written for round trips. P_spin_h may be inf (no spin).
#pragma once

#include "sweep/store.hpp"

#include <filesystem>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

namespace rubble::analysis {

struct OutcomeTable {
  std::vector<sweep::OutcomeRow>
      rows;                        // the well-formed rows, each with `bodies` and case_id "import:FILE:LINE"
  std::vector<std::string> errors; // "FILE:LINE: reason", one per malformed row (or header)
  std::vector<std::string> warnings; // "FILE:1: column 'x' ignored ...", one per extra column
  std::vector<std::string> ignored;  // the extra columns' names (the import refuses scene keys among them)
};

// Header required: the five columns in any order; other columns are ignored (a warning each) when all five
// are there, and errors when one is missing (then they are the likely typos). Fields may be quoted (RFC 4180:
// "b","v_imp_mps"), numbers are decimal (no hexadecimal). Blank lines and lines starting with '#' are
// skipped. A row is malformed when it has the wrong number of fields, a field that is not a number, or a
// value outside its range: |b| <= 1, 0 <= delta_deg <= 180, P_spin_h > 0 (inf allowed), v_imp_mps > 0 finite,
// 0 <= M_LR_over_M_tot <= 1.
OutcomeTable outcome_table_parse(std::istream& in, const std::string& name, const sweep::Bodies& bodies);
// Throws std::runtime_error when the file cannot be opened.
OutcomeTable outcome_table_read(const std::filesystem::path& path, const sweep::Bodies& bodies);

// The same five columns, full precision (round trip exact), P = inf written as "inf".
void outcome_table_write(std::ostream& out, const std::vector<sweep::OutcomeRow>& rows);

} // namespace rubble::analysis
