#include "analysis/outcome_table.hpp"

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

std::vector<std::string> fields_split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

// The whole field must be a number; strtod accepts "inf"/"infinity" in any case.
std::optional<double> number_parse(const std::string& s) {
  if (s.empty()) return std::nullopt;
  errno = 0;
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || errno == ERANGE || std::isnan(x)) return std::nullopt;
  return x;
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
      for (std::size_t f = 0; f < fields.size(); ++f) {
        std::size_t c = 0;
        while (c < columns.size() && fields[f] != columns[c]) ++c;
        if (c == columns.size()) {
          error(fmt::format("unknown column '{}' (expected {})", fields[f], fmt::join(columns, ",")));
          continue;
        }
        if (seen[c]) error(fmt::format("column '{}' appears twice", fields[f]));
        seen[c] = true;
        index[c] = f;
      }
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
      const auto x = number_parse(fields[index[c]]);
      if (!x)
        reason = fmt::format("{} '{}' is not a number", columns[c], fields[index[c]]);
      else if (const auto r = range_check(c, *x); !r.empty())
        reason = fmt::format("{} (got {})", r, fields[index[c]]);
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
