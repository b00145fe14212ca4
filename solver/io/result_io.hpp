// result.json pieces (docs/result.md) and the final particle file.
#pragma once

#include "solver/core/particles.hpp"
#include "solver/io/json_number.hpp"
#include "solver/outcome/outcome.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>

namespace rubble {

// The "outcome" object of result.json (masses in kg, spin period in hours, null when not rotating).
nlohmann::json outcome_to_json(const Outcome& o);

// DIR/result.json, atomically, pretty-printed.
void result_write(const std::filesystem::path& dir, const nlohmann::json& result);

} // namespace rubble
