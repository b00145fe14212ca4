// How long a case takes: the ETA, `--dry-run`'s core-hours and `rubble status`'s remaining work.
//
// A run's thread-seconds are modelled from what drives them (docs/sweep.md, "Cost model"):
//   core_s = S (a + b log2(N) / gravity_every) + c N
// with N the particles, S the particle-steps the run takes (its planned particle-steps, times the fraction of
// t_end that early-stopped runs reach), a the per-particle-step cost of contacts, neighbours and integration,
// b that of tree gravity (N log N work every gravity_every steps), c a per-particle set-up and output cost.
// The coefficients are fitted to the database's finished runs (relative least squares, each >= 0) as soon as
// they span enough settings; with fewer, the machine's last fit (a small file in the user's cache, per host)
// or the prior is scaled to them. Pile building is not in the model (piles are built once and cached).
#pragma once

#include "sweep/cost_sample.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace rubble {
struct SceneParams;
}

namespace rubble::sweep {
class Store;

CostFeatures cost_features(const SceneParams& p);

struct CostModel {
  // The prior: fitted to this project's runs on an AMD EPYC with AVX-512, 2 cores (docs/sweep.md): N_t = 1000
  // `standard` with gravity every 10 and 50 steps, N_t = 10^4 `fast` (headon-10k) and `standard`.
  double a = 9.0e-9, b = 1.4e-8, c = 2.0e-4;
  double stop_fraction = 0.4; // median fraction of t_end an early-stopped run reaches
  std::string source = "prior (nothing measured yet)";

  double core_seconds(const CostFeatures& f) const;
  // "a + b log2 N / gravity_every s per particle-step, ...": for the dry-run and status lines.
  std::string describe() const;
};

// The fit to finished runs, starting from `start` (whose shape is kept when the runs span fewer than three
// settings of (N, gravity_every): then only a common scale is fitted). No samples: `start` unchanged.
CostModel cost_model_fit(const std::vector<CostSample>& samples, const CostModel& start);

// $RUBBLE_COST_MODEL, else $XDG_CACHE_HOME/rubble/cost_model.json, else ~/.cache/rubble/cost_model.json.
std::filesystem::path cost_model_path();
// This host's recorded model, or the prior when there is none (or the file is unreadable / of an older form).
CostModel cost_model_machine();
// Records this host's model (atomic write; failures are ignored: the cache is an optimisation).
void cost_model_record(const CostModel& m);

// The database's fit if it has finished runs (and then records it for the machine), else the machine's model,
// else the prior.
CostModel cost_estimate(const Store* store);

} // namespace rubble::sweep
