// The accuracy study (issue 5, docs/accuracy.md): each case of an accuracy campaign against the reference
// case of its scene. A scene is (b, delta_deg, P_spin_h, v_imp_mps); its reference is the case whose every
// other key equals the campaign's defaults. A case is named after what differs from its reference apart from
// the pile seed: one knob (N_t, steps_per_contact, x_max_frac, theta, gravity_every, early_stop), a preset,
// or several keys; the reference configuration with another seed is a `seed` case (the noise floor).
//
// Errors are paired: a run with seed s is compared with the reference run of seed s when there is one (the
// same piles, only the knob differs), else with the seed of the reference. A knob run with several seeds
// gives an ensemble: the mean paired difference (the knob's bias) and its standard error.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rubble::analysis {

// One finished case, as the results database holds it.
struct AccuracyRun {
  std::string case_id;
  nlohmann::json scene;  // every resolved scene key (cases.scene_json)
  nlohmann::json result; // result.json of the solver
  double cpu_s = 0;      // CPU time of the successful attempt (user + sys), NaN when not recorded
};

struct AccuracyRow {
  std::string scene; // "b=0 delta=90 P=inf v=9"
  std::string knob;  // reference | seed | N_t | steps_per_contact | ... | preset | several
  std::string value; // the knob's value ("250", "fast", "fast + x_max_frac=0.02"); seed rows: the seed
  std::string case_id;
  std::uint64_t seed = 0;
  double M_LR_over_M_tot = 0;
  double reference_M_LR = 0; // what it is compared with (the paired reference run, see above)
  bool paired = false;       // the reference run of the same seed exists
  double error = 0;          // |M_LR/M_tot - reference_M_LR|
  double energy_drift = 0, angmom_drift = 0, max_overlap = 0;
  double t_sim_tdyn = 0; // simulated time (the early stop ends before t_end)
  std::int64_t steps = 0;
  double wall_s = 0; // solver wall time without the pile phase (piles are cached and shared)
  double cost_s = 0; // CPU time without the pile phase (wall when no CPU time was recorded)
  double particle_steps_per_s = 0;
  double speedup = 0;  // the reference's cost_s / this cost_s
  bool pareto = false; // no run of the same scene has both a lower error and a lower cost
};

// The runs of one (scene, knob, value) over seeds.
struct AccuracyGroup {
  std::string scene, knob, value;
  int n = 0;                // runs (seeds)
  double bias = 0;          // mean of the signed paired differences M - reference_M
  double bias_stderr = NAN; // their standard error (NaN for one run)
  double max_error = 0;     // the largest |difference| of a single run
  double speedup = 0;       // mean reference cost / mean cost of the runs
};

struct AccuracyScene {
  std::string scene;
  bool has_reference = false;
  double reference_M_LR = 0, reference_cost_s = 0;
  int seeds = 0;          // runs of the reference configuration (the reference and its seed variations)
  double seeds_mean = 0;  // their mean M_LR/M_tot
  double noise_floor = 0; // their sample standard deviation (0 when fewer than 2)
  std::vector<AccuracyRow> rows;     // the reference first, then by knob, value and seed
  std::vector<AccuracyGroup> groups; // one per knob value (not the reference, not seeds)
};

struct PresetMeasure {
  std::string name;
  int scenes = 0;               // scenes with a run of this preset (alone, no other key changed)
  int runs = 0;                 // runs over all scenes and seeds
  double max_error = 0;         // the largest single-run |difference|
  double max_bias = 0;          // the largest |bias| of a scene (ensemble over seeds where run)
  double max_bias_stderr = NAN; // the largest standard error of those biases
  double median_speedup = 0, min_speedup = 0;
};

struct AccuracyReport {
  std::vector<AccuracyScene> scenes;
  std::vector<PresetMeasure> presets;
  std::vector<std::string> warnings; // scenes without a reference, runs without an outcome
};

// reference: the campaign's defaults as resolved scene keys (scene_to_json of Campaign::defaults).
AccuracyReport accuracy_compute(const std::vector<AccuracyRun>& runs, const nlohmann::json& reference);

// One line per run: scene, knob, value, seed, case_id, M_LR_over_M_tot, reference_M_LR, error, ...
std::string accuracy_to_csv(const AccuracyReport& report);
// The preset table, the per-knob table over the scenes, the per-scene tables, as Markdown.
std::string accuracy_to_markdown(const AccuracyReport& report);
// The preset and knob tables, for the terminal.
std::string accuracy_to_terminal(const AccuracyReport& report);

} // namespace rubble::analysis
