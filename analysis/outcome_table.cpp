#include "analysis/outcome_table.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <optional>
#include <stdexcept>

namespace rubble::analysis {
namespace {

constexpr std::array<const char*, 5> columns{"b", "delta_deg", "P_spin_h", "v_imp_mps", "M_LR_over_M_tot"};

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

// RFC 4180 fields: a field may be quoted ("a,b", "say ""x"""), as spreadsheets write headers; each field
// trimmed of the blanks around it.
std::vector<std::string> fields_split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  bool quoted = false, was_quoted = false;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    const char ch = i < line.size() ? line[i] : ',';
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        field += ch;
      }
    } else if (ch == '"' && trim(field).empty()) {
      quoted = was_quoted = true;
      field.clear();
    } else if (ch == ',') {
      out.push_back(was_quoted ? field : trim(field));
      field.clear();
      was_quoted = false;
    } else if (!(was_quoted && (ch == ' ' || ch == '\t' || ch == '\r'))) {
      field += ch;
    }
  }
  return out;
}

// The whole field must be a number; strtod accepts "inf"/"infinity" in any case. A number beyond double
// precision (1e-400, 1e400) is a number out of range, not "not a number".
struct Parsed {
  std::optional<double> value;
  bool out_of_range = false;
};
Parsed number_parse(const std::string& s) {
  if (s.empty()) return {};
  // strtod reads hexadecimal (0x1p3) too; an outcome table's numbers are decimal (the scene parser agrees).
  if (s.find_first_of("xX") != std::string::npos) return {};
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || std::isnan(x)) return {};
  if (errno == ERANGE) return {std::nullopt, true};
  return {x, false};
}

// Bad fields are echoed up to this many characters.
std::string excerpt(const std::string& s) {
  constexpr std::size_t kMax = 64;
  return s.size() <= kMax ? s : fmt::format("{}... ({} bytes)", s.substr(0, kMax - 8), s.size());
}

// The reason a value is out of range, empty when fine.
std::string range_check(std::size_t column, double x) {
  switch (column) {
  case 0:
    return std::abs(x) <= 1 ? "" : "|b| must be <= 1";
  case 1:
    return x >= 0 && x <= 180 ? "" : "delta_deg must be in [0, 180]";
  case 2:
    return x > 0 ? "" : "P_spin_h must be > 0 (inf for no spin)";
  case 3:
    return x > 0 && std::isfinite(x) ? "" : "v_imp_mps must be > 0 and finite";
  default:
    return x >= 0 && x <= 1 ? "" : "M_LR_over_M_tot must be in [0, 1]";
  }
}

} // namespace

OutcomeTable outcome_table_parse(std::istream& in, const std::string& name, const sweep::Bodies& bodies) {
  OutcomeTable table;
  std::array<std::size_t, 5> index{}; // position in the file of each of `columns`
  bool have_header = false;
  std::size_t n_fields = 0;
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    // A UTF-8 byte-order mark (spreadsheet exports) is not part of the first column's name.
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    const std::string t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    const auto fields = fields_split(t);
    const auto error = [&](const std::string& reason) {
      table.errors.push_back(fmt::format("{}:{}: {}", name, line_no, reason));
    };
    if (!have_header) {
      have_header = true;
      n_fields = fields.size();
      std::array<bool, 5> seen{};
      std::vector<std::string> unknown;
      for (std::size_t f = 0; f < fields.size(); ++f) {
        std::size_t c = 0;
        while (c < columns.size() && fields[f] != columns[c]) ++c;
        if (c == columns.size()) {
          unknown.push_back(fields[f]);
          continue;
        }
        if (seen[c]) error(fmt::format("column '{}' appears twice", fields[f]));
        seen[c] = true;
        index[c] = f;
      }
      const bool complete = std::all_of(seen.begin(), seen.end(), [](bool b) { return b; });
      // Extra columns are ignored, and said; with a column missing they are the likely typos, so errors.
      for (const auto& u : unknown)
        if (complete)
          table.ignored.push_back(trim(u)),
              table.warnings.push_back(fmt::format("{}:{}: column '{}' ignored (not one of {})", name,
                                                   line_no, excerpt(u), fmt::join(columns, ",")));
        else
          error(fmt::format("unknown column '{}' (expected {})", excerpt(u), fmt::join(columns, ",")));
      for (std::size_t c = 0; c < columns.size(); ++c)
        if (!seen[c]) error(fmt::format("missing column '{}'", columns[c]));
      if (!table.errors.empty()) return table; // no row can be read without its header
      continue;
    }
    if (fields.size() != n_fields) {
      error(fmt::format("{} fields, the header has {}", fields.size(), n_fields));
      continue;
    }
    std::array<double, 5> value{};
    std::string reason;
    for (std::size_t c = 0; c < columns.size() && reason.empty(); ++c) {
      const auto parsed = number_parse(fields[index[c]]);
      const auto& x = parsed.value;
      if (parsed.out_of_range)
        reason = fmt::format("{} '{}' is out of the range of double precision", columns[c],
                             excerpt(fields[index[c]]));
      else if (!x)
        reason = fmt::format("{} '{}' is not a number", columns[c], excerpt(fields[index[c]]));
      else if (const auto r = range_check(c, *x); !r.empty())
        reason = fmt::format("{} (got {})", r, excerpt(fields[index[c]]));
      else
        value[c] = *x;
    }
    if (!reason.empty()) {
      error(reason);
      continue;
    }
    sweep::OutcomeRow row;
    row.case_id = fmt::format("import:{}:{}", name, line_no);
    row.b = value[0];
    row.delta_deg = value[1];
    row.P_spin_h = value[2];
    row.v_imp_mps = value[3];
    row.M_LR_over_M_tot = value[4];
    row.bodies = bodies;
    table.rows.push_back(row);
  }
  if (!have_header) table.errors.push_back(fmt::format("{}:1: empty table (no header)", name));
  return table;
}

OutcomeTable outcome_table_read(const std::filesystem::path& path, const sweep::Bodies& bodies) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(fmt::format("cannot open {}", path.string()));
  return outcome_table_parse(in, path.filename().string(), bodies);
}

void outcome_table_write(std::ostream& out, const std::vector<sweep::OutcomeRow>& rows) {
  out << fmt::format("{}\n", fmt::join(columns, ","));
  for (const auto& r : rows)
    out << fmt::format("{},{},{},{},{}\n", r.b, r.delta_deg,
                       std::isinf(r.P_spin_h) ? "inf" : fmt::format("{}", r.P_spin_h), r.v_imp_mps,
                       r.M_LR_over_M_tot);
}

} // namespace rubble::analysis
