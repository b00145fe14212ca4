// The accuracy study (issue 5, docs/accuracy.md): each case of an accuracy campaign against the reference
// case of its scene. A scene is (b, delta_deg, P_spin_h, v_imp_mps); its reference is the case whose every
// other key equals the campaign's defaults. A case is named after what differs from its reference: one knob
// (N_t, steps_per_contact, x_max_frac, theta, gravity_every, early_stop, seed), a preset, or several keys.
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
  std::string value; // the knob's value ("250", "fast", "fast + x_max_frac=0.02")
  std::string case_id;
  double M_LR_over_M_tot = 0;
  double error = 0; // |M_LR/M_tot - the reference's|
  double energy_drift = 0, angmom_drift = 0, max_overlap = 0;
  double t_sim_tdyn = 0; // simulated time (the early stop ends before t_end)
  std::int64_t steps = 0;
  double wall_s = 0; // solver wall time without the pile phase (piles are cached and shared)
  double cost_s = 0; // CPU time without the pile phase (wall when no CPU time was recorded)
  double particle_steps_per_s = 0;
  double speedup = 0;  // the reference's cost_s / this cost_s
  bool pareto = false; // no run of the same scene has both a lower error and a lower cost
};

struct AccuracyScene {
  std::string scene;
  bool has_reference = false;
  double reference_M_LR = 0, reference_cost_s = 0;
  int seeds = 0;          // runs in the noise-floor group (the reference and its seed variations)
  double noise_floor = 0; // sample standard deviation of M_LR/M_tot over those runs (0 when fewer than 2)
  std::vector<AccuracyRow> rows; // the reference first, then by knob and value
};

struct PresetMeasure {
  std::string name;
  int scenes = 0; // scenes with a run of this preset (alone, no other key changed)
  double max_error = 0, mean_error = 0;
  double median_speedup = 0, min_speedup = 0;
};

struct AccuracyReport {
  std::vector<AccuracyScene> scenes;
  std::vector<PresetMeasure> presets;
  std::vector<std::string> warnings; // scenes without a reference, runs without an outcome
};

// reference: the campaign's defaults as resolved scene keys (scene_to_json of Campaign::defaults).
AccuracyReport accuracy_compute(const std::vector<AccuracyRun>& runs, const nlohmann::json& reference);

// One line per run: scene, knob, value, case_id, M_LR_over_M_tot, error, noise_floor, energy_drift, ...
std::string accuracy_to_csv(const AccuracyReport& report);
// The per-scene tables, the preset table and the noise floors, as Markdown.
std::string accuracy_to_markdown(const AccuracyReport& report);
// The preset table and the per-knob worst case, for the terminal.
std::string accuracy_to_terminal(const AccuracyReport& report);

} // namespace rubble::analysis
