// Seconds of thread time per particle-step, the cost model's one constant (ETA, `--dry-run` core-hours).
// Measured per database from its finished attempts; before a database has any, the machine's last measured
// value (a small file in the user's cache, per host) replaces the fixed prior, which is a loose guess.
#pragma once

#include "sweep/store.hpp"

#include <filesystem>
#include <string>

namespace rubble::sweep {

// The fixed prior (seconds per particle-step) used when nothing was measured anywhere: twice what the quick
// campaign measured on the project machine (9.9e-8 at load 10 on 2 cores); the old 1e-6 was 10x pessimistic.
constexpr double kPriorSecondsPerCost = 2e-7;

// $RUBBLE_COST_MODEL, else $XDG_CACHE_HOME/rubble/cost_model.json, else ~/.cache/rubble/cost_model.json.
std::filesystem::path cost_model_path();
// This host's recorded seconds per particle-step, 0 if none (or the file is unreadable).
double cost_model_machine();
// Records this host's value (atomic write; failures are ignored: the cache is an optimisation).
void cost_model_record(double seconds_per_cost);

struct CostEstimate {
  double seconds_per_cost = kPriorSecondsPerCost;
  std::string source; // "this database (N attempts)", "this machine (cost model file)", "prior"
};
// The database's measurement if it has one (and then records it for the machine), else the machine's, else
// the prior.
CostEstimate cost_estimate(const Store* store);

} // namespace rubble::sweep
