// A double as JSON. JSON has no inf or NaN: a non-finite value is null. This is how result.json says "no
// spin" (LR_spin_period_h of a remnant that does not rotate) and how the analysis writes an undefined fit;
// the database's side of the same rule (inf stored as NULL) is in sweep/store_sql.hpp.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>

namespace rubble {

inline nlohmann::json json_number(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

} // namespace rubble
