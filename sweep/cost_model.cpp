#include "sweep/cost_model.hpp"

#include "solver/io/atomic_file.hpp"
#include "sweep/child.hpp"

#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace rubble::sweep {
namespace fs = std::filesystem;

fs::path cost_model_path() {
  if (const char* p = std::getenv("RUBBLE_COST_MODEL"); p && *p) return p;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
    return fs::path(x) / "rubble" / "cost_model.json";
  const char* home = std::getenv("HOME");
  return fs::path(home && *home ? home : "/tmp") / ".cache" / "rubble" / "cost_model.json";
}

namespace {
// The model, {} when there is none yet or it is not a JSON object (a cache: rebuilt from the next runs). A
// path that cannot be a file is an error naming it (a directory would otherwise fail deep in the stream).
nlohmann::json cost_model_read() {
  const fs::path path = cost_model_path();
  if (fs::is_directory(path))
    throw std::runtime_error(
        fmt::format("cost model {} is a directory, not a file (set RUBBLE_COST_MODEL to a "
                    "file path, or remove the directory)",
                    path.string()));
  std::ifstream in(path);
  if (!in) return nlohmann::json::object();
  const auto j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() ? j : nlohmann::json::object();
}
} // namespace

double cost_model_machine() {
  const auto j = cost_model_read();
  const auto it = j.find(host_name());
  if (it == j.end() || !it->is_object() || !it->contains("seconds_per_particle_step")) return 0;
  const auto& v = (*it)["seconds_per_particle_step"];
  return v.is_number() && v.get<double>() > 0 ? v.get<double>() : 0;
}

void cost_model_record(double seconds_per_cost) {
  if (!(seconds_per_cost > 0)) return;
  try {
    auto j = cost_model_read();
    j[host_name()] = {{"seconds_per_particle_step", seconds_per_cost}};
    fs::create_directories(cost_model_path().parent_path());
    file_write_atomic(cost_model_path(), j.dump(2) + "\n");
  } catch (const std::exception&) {
    // A read-only home must not stop a campaign: the prior is used next time instead.
  }
}

CostEstimate cost_estimate(const Store* store) {
  if (store) {
    if (const double spc = store->seconds_per_cost(); spc > 0) {
      cost_model_record(spc);
      return {spc, "measured in this database"};
    }
  }
  if (const double spc = cost_model_machine(); spc > 0)
    return {spc, "measured on this machine (" + cost_model_path().string() + ")"};
  return {kPriorSecondsPerCost, "prior (nothing measured yet)"};
}

} // namespace rubble::sweep
