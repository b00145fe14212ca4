// How long a case takes: the ETA, `--dry-run`'s core-hours and `rubble status`'s remaining work.
//
// A run's thread-seconds are modelled from what drives them (docs/sweep.md, "Cost model"):
//   thread_s = S (a + b G(N) / gravity_every) + c N          (the seconds of one thread)
//   wall_s(T) = thread_s / speedup(T),  speedup(T) = 1 / ((1 - p) + p / T)   (Amdahl, parallel fraction p)
// with N the particles, S the particle-steps the run takes (its planned particle-steps, times the fraction of
// t_end that early-stopped runs reach), a the per-particle-step cost of contacts, neighbours and integration,
// G(N) one gravity evaluation's seconds per particle by the solver's own model of direct summation and the
// tree (solver/gravity/gravity_cost.hpp), b its scale on this machine, c a per-particle set-up and output
// cost. p is the measured 0.6 (docs/performance.md: 1 -> 2 threads 1.43x at N_t = 10^4); runs on T threads
// enter the fit as wall x speedup(T). The coefficients are fitted to the database's finished runs (relative
// least squares, each >= 0) as soon as they span enough settings; with fewer, the machine's last fit (a small
// file in the user's cache, per host) or the prior is scaled to them. Pile building is not in the model
// (piles are built once and cached).
#pragma once

#include "sweep/cost_sample.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace rubble::sweep {
class Store;
struct Case;

// A case's features; its planned particle-steps are the cost the case already holds (case_cost).
CostFeatures cost_features(const Case& k);

struct CostModel {
  // The prior: fitted to this project's runs on an AMD EPYC with AVX-512, 2 cores (docs/sweep.md): N_t = 1000
  // `standard` with gravity every 10 and 50 steps, N_t = 10^4 `fast` (headon-10k) and `standard`.
  double a = 7.5e-9, b = 0.32, c = 3.4e-3;
  double stop_fraction = 0.37; // median fraction of t_end an early-stopped run reaches
  double parallel_fraction = 0.6;
  std::string source = "prior (nothing measured yet)";
  // A finished run as the local medians use it: what the fit derives from its sample, once.
  struct Calibration {
    CostFeatures features;
    double steps_fraction = 1;
    double per_step = 0;         // one thread's seconds per particle-step taken
    double gravity_per_step = 0; // the formula's gravity term of it, b G(N) / gravity_every
  };
  std::vector<Calibration> calibration; // the finished runs behind the local medians

  double thread_seconds(const CostFeatures& f) const;  // on one thread: the local medians, else the formula
  double formula_seconds(const CostFeatures& f) const; // the formula alone
  std::size_t like_runs(const CostFeatures& f) const;  // calibration runs like the case (its own medians)
  double speedup(int threads) const;
  double wall_seconds(const CostFeatures& f, int threads) const {
    return thread_seconds(f) / speedup(threads);
  }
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
