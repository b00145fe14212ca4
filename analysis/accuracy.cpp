#include "analysis/accuracy.hpp"

#include "solver/scene_config.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <set>

namespace rubble::analysis {
namespace {
using nlohmann::json;

const std::vector<std::string> kSceneKeys{"b", "delta_deg", "P_spin_h", "v_imp_mps"};
// Keys that do not change the physics (scene_canonical drops them too); "preset" only names knob values.
const std::set<std::string> kIgnored{"pile_cache", "snapshot_every", "preset"};
// Table order of the single knobs.
const std::vector<std::string> kKnobOrder{"reference",  "seed",   "N_t",           "steps_per_contact",
                                          "x_max_frac", "theta",  "gravity_every", "early_stop",
                                          "preset",     "several"};

std::string value_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number()) return fmt::format("{:g}", v.get<double>());
  return v.dump();
}

double number_of(const json& v) {
  if (v.is_number()) return v.get<double>();
  if (v.is_string() && v.get<std::string>() == "inf") return INFINITY;
  return NAN;
}

std::string scene_label(const json& s) {
  return fmt::format("b={} delta={} P={} v={}", value_text(s.at("b")), value_text(s.at("delta_deg")),
                     value_text(s.at("P_spin_h")), value_text(s.at("v_imp_mps")));
}

json scene_keys_from(json reference, const json& scene) {
  for (const auto& k : kSceneKeys) reference[k] = scene.at(k);
  return reference;
}

// Physics keys whose values differ between a and b (numbers compare by value: 500 == 500.0).
std::vector<std::string> keys_differing(const json& a, const json& b) {
  std::set<std::string> keys;
  for (const auto& [k, v] : a.items()) keys.insert(k);
  for (const auto& [k, v] : b.items()) keys.insert(k);
  std::vector<std::string> out;
  for (const auto& k : keys) {
    if (kIgnored.count(k)) continue;
    const json va = a.value(k, json()), vb = b.value(k, json());
    const double na = number_of(va), nb = number_of(vb);
    const bool same = (!std::isnan(na) && !std::isnan(nb)) ? na == nb : va == vb;
    if (!same) out.push_back(k);
  }
  return out;
}

std::string assignments(const json& scene, const std::vector<std::string>& keys) {
  std::string s;
  for (const auto& k : keys) s += (s.empty() ? "" : ", ") + k + "=" + value_text(scene.at(k));
  return s;
}

// The reference's keys with a preset applied on top (what `preset: NAME` in a grid block gives).
json preset_scene(const json& reference, const std::string& name) {
  SceneParams p = scene_from_json(reference, "reference");
  scene_set(p, "preset", YAML::Node(name), "preset");
  return scene_to_json(p);
}

// What a case changes against its scene's reference: (knob, value).
std::pair<std::string, std::string> knob_of(const json& scene, const json& reference) {
  const auto diff = keys_differing(scene, reference);
  if (diff.empty()) return {"reference", ""};
  if (diff.size() == 1) return {diff[0], value_text(scene.at(diff[0]))};
  const bool gravity_theta = diff.size() == 2 && std::count(diff.begin(), diff.end(), "gravity") &&
                             std::count(diff.begin(), diff.end(), "theta");
  if (gravity_theta && scene.value("gravity", "") == "tree") return {"theta", value_text(scene.at("theta"))};
  const std::string preset = scene.value("preset", "");
  if (!preset.empty() && preset != reference.value("preset", "")) {
    const auto extra = keys_differing(scene, preset_scene(reference, preset));
    return {"preset", extra.empty() ? preset : preset + " + " + assignments(scene, extra)};
  }
  return {"several", assignments(scene, diff)};
}

double json_number(const json& j, const char* pointer) {
  const json::json_pointer p(pointer);
  return j.contains(p) && j.at(p).is_number() ? j.at(p).get<double>() : NAN;
}

AccuracyRow row_make(const AccuracyRun& run) {
  AccuracyRow r;
  r.case_id = run.case_id;
  r.M_LR_over_M_tot = json_number(run.result, "/outcome/M_LR_over_M_tot");
  r.energy_drift = json_number(run.result, "/diagnostics/energy_drift_rel");
  r.angmom_drift = json_number(run.result, "/diagnostics/angmom_drift_rel");
  r.max_overlap = json_number(run.result, "/diagnostics/max_overlap_frac");
  r.t_sim_tdyn = json_number(run.result, "/numerics/t_sim_s") / json_number(run.result, "/bodies/t_dyn_s");
  const double steps = json_number(run.result, "/numerics/steps");
  r.steps = std::isfinite(steps) ? static_cast<std::int64_t>(steps) : 0;
  double pile = json_number(run.result, "/timing/phases_s/pile");
  if (!std::isfinite(pile)) pile = 0;
  r.wall_s = json_number(run.result, "/timing/wall_s") - pile;
  r.cost_s = std::isfinite(run.cpu_s) && run.cpu_s > pile ? run.cpu_s - pile : r.wall_s;
  r.particle_steps_per_s = json_number(run.result, "/timing/particle_steps_per_s");
  return r;
}

// Rows in table order: by knob, then by the value's number (or text).
bool row_before(const AccuracyRow& a, const AccuracyRow& b) {
  const auto rank = [](const std::string& k) {
    return std::find(kKnobOrder.begin(), kKnobOrder.end(), k) - kKnobOrder.begin();
  };
  if (a.knob != b.knob) return rank(a.knob) < rank(b.knob);
  const double va = std::strtod(a.value.c_str(), nullptr), vb = std::strtod(b.value.c_str(), nullptr);
  if (va != vb) return va < vb;
  return a.value < b.value;
}

void pareto_mark(std::vector<AccuracyRow>& rows) {
  for (auto& r : rows) {
    r.pareto = std::none_of(rows.begin(), rows.end(), [&](const AccuracyRow& o) {
      return o.error <= r.error && o.cost_s <= r.cost_s && (o.error < r.error || o.cost_s < r.cost_s);
    });
  }
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const auto n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string num(double x, const char* f = "{:.3g}") {
  return std::isfinite(x) ? fmt::format(fmt::runtime(f), x) : std::string("-");
}

} // namespace

AccuracyReport accuracy_compute(const std::vector<AccuracyRun>& runs, const nlohmann::json& reference) {
  AccuracyReport report;
  std::map<std::string, AccuracyScene> scenes; // by label
  std::vector<std::string> order;              // first appearance
  std::map<std::string, json> scene_reference; // the reference's keys for each scene
  for (const auto& run : runs) {
    if (!run.scene.is_object() || !run.result.is_object()) {
      report.warnings.push_back(fmt::format("case {}: no scene or result recorded, skipped", run.case_id));
      continue;
    }
    const std::string label = scene_label(run.scene);
    if (!scenes.count(label)) {
      order.push_back(label);
      scenes[label].scene = label;
      scene_reference[label] = scene_keys_from(reference, run.scene);
    }
    AccuracyRow row = row_make(run);
    row.scene = label;
    std::tie(row.knob, row.value) = knob_of(run.scene, scene_reference[label]);
    if (!std::isfinite(row.M_LR_over_M_tot)) {
      report.warnings.push_back(
          fmt::format("case {}: no M_LR_over_M_tot in its result, skipped", run.case_id));
      continue;
    }
    scenes[label].rows.push_back(row);
  }

  for (const auto& label : order) {
    auto& s = scenes[label];
    const auto ref = std::find_if(s.rows.begin(), s.rows.end(),
                                  [](const AccuracyRow& r) { return r.knob == "reference"; });
    if (ref == s.rows.end()) {
      report.warnings.push_back(
          fmt::format("scene {}: the reference case (the campaign defaults) has not finished: no errors "
                      "computed for its {} run(s)",
                      label, s.rows.size()));
      continue;
    }
    s.has_reference = true;
    s.reference_M_LR = ref->M_LR_over_M_tot;
    s.reference_cost_s = ref->cost_s;
    std::vector<double> seeds;
    for (auto& r : s.rows) {
      r.error = std::abs(r.M_LR_over_M_tot - s.reference_M_LR);
      r.speedup = s.reference_cost_s / r.cost_s;
      if (r.knob == "reference" || r.knob == "seed") seeds.push_back(r.M_LR_over_M_tot);
    }
    s.seeds = static_cast<int>(seeds.size());
    if (seeds.size() >= 2) {
      double mean = 0, ss = 0;
      for (double m : seeds) mean += m / static_cast<double>(seeds.size());
      for (double m : seeds) ss += (m - mean) * (m - mean);
      s.noise_floor = std::sqrt(ss / static_cast<double>(seeds.size() - 1));
    }
    std::stable_sort(s.rows.begin(), s.rows.end(), row_before);
    pareto_mark(s.rows);
    report.scenes.push_back(std::move(s));
  }

  for (const auto& name : scene_preset_names()) {
    PresetMeasure m;
    m.name = name;
    std::vector<double> errors, speedups;
    for (const auto& s : report.scenes) {
      for (const auto& r : s.rows) {
        const bool is_preset = (r.knob == "preset" && r.value == name) ||
                               (r.knob == "reference" && reference.value("preset", "") == name);
        if (!is_preset) continue;
        errors.push_back(r.error);
        speedups.push_back(r.speedup);
        break;
      }
    }
    m.scenes = static_cast<int>(errors.size());
    if (!errors.empty()) {
      m.max_error = *std::max_element(errors.begin(), errors.end());
      for (double e : errors) m.mean_error += e / static_cast<double>(errors.size());
      m.median_speedup = median(speedups);
      m.min_speedup = *std::min_element(speedups.begin(), speedups.end());
    }
    report.presets.push_back(m);
  }
  return report;
}

std::string accuracy_to_csv(const AccuracyReport& report) {
  std::string out = "scene,knob,value,case_id,M_LR_over_M_tot,error,noise_floor,energy_drift_rel,"
                    "angmom_drift_rel,max_overlap_frac,t_sim_tdyn,steps,wall_s,cost_s,speedup,"
                    "particle_steps_per_s,pareto\n";
  for (const auto& s : report.scenes)
    for (const auto& r : s.rows)
      out += fmt::format("{},{},\"{}\",{},{:.6g},{:.6g},{:.6g},{:.4g},{:.4g},{:.4g},{:.4g},{},{:.4g},{:.4g},"
                         "{:.4g},{:.4g},{}\n",
                         s.scene, r.knob, r.value, r.case_id, r.M_LR_over_M_tot, r.error, s.noise_floor,
                         r.energy_drift, r.angmom_drift, r.max_overlap, r.t_sim_tdyn, r.steps, r.wall_s,
                         r.cost_s, r.speedup, r.particle_steps_per_s, r.pareto ? 1 : 0);
  return out;
}

namespace {

// Worst error over the scenes and median speed-up, per (knob, value) that every scene ran the same way.
struct KnobSummary {
  std::string knob, value;
  int scenes = 0;
  double max_error = 0, max_over_noise = 0, median_speedup = 0;
};

std::vector<KnobSummary> knob_summaries(const AccuracyReport& report) {
  std::vector<KnobSummary> out;
  std::map<std::pair<std::string, std::string>, std::pair<std::vector<double>, std::vector<double>>> acc;
  std::map<std::pair<std::string, std::string>, double> over_noise;
  std::vector<AccuracyRow> keys;
  for (const auto& s : report.scenes)
    for (const auto& r : s.rows) {
      const auto key = std::make_pair(r.knob, r.value);
      if (!acc.count(key)) keys.push_back(r);
      acc[key].first.push_back(r.error);
      acc[key].second.push_back(r.speedup);
      if (s.noise_floor > 0) over_noise[key] = std::max(over_noise[key], r.error / s.noise_floor);
    }
  std::stable_sort(keys.begin(), keys.end(), row_before);
  for (const auto& k : keys) {
    const auto key = std::make_pair(k.knob, k.value);
    const auto& [errors, speedups] = acc[key];
    out.push_back({k.knob, k.value, static_cast<int>(errors.size()),
                   *std::max_element(errors.begin(), errors.end()),
                   over_noise.count(key) ? over_noise[key] : NAN, median(speedups)});
  }
  return out;
}

} // namespace

std::string accuracy_to_markdown(const AccuracyReport& report) {
  std::string out = "# Accuracy against cost\n\n";
  out += "Error: |M_LR/M_tot - the reference's| for the same scene. Cost: CPU seconds of the run without the "
         "pile phase (piles are built once and cached); speed-up: the reference's cost over the run's. "
         "Noise floor: standard deviation of M_LR/M_tot over the reference and its seed variations.\n\n";
  out += "## Presets\n\n| preset | scenes | max error | mean error | median speed-up | min speed-up |\n"
         "|---|---|---|---|---|---|\n";
  for (const auto& p : report.presets) {
    if (p.scenes == 0) {
      out += fmt::format("| {} | 0 | not measured | | | |\n", p.name);
      continue;
    }
    out += fmt::format("| {} | {} | {:.4f} | {:.4f} | {:.2f} | {:.2f} |\n", p.name, p.scenes, p.max_error,
                       p.mean_error, p.median_speedup, p.min_speedup);
  }
  out += "\n## Each knob over the scenes\n\n| knob | value | scenes | max error | max error / noise floor | "
         "median speed-up |\n|---|---|---|---|---|---|\n";
  for (const auto& k : knob_summaries(report))
    out += fmt::format("| {} | {} | {} | {:.4f} | {} | {:.2f} |\n", k.knob, k.value, k.scenes, k.max_error,
                       num(k.max_over_noise, "{:.2f}"), k.median_speedup);
  for (const auto& s : report.scenes) {
    out += fmt::format("\n## {}\n\nReference M_LR/M_tot = {:.4f}, cost {:.1f} CPU s; noise floor {} ({} "
                       "seeds).\n\n",
                       s.scene, s.reference_M_LR, s.reference_cost_s,
                       s.seeds >= 2 ? fmt::format("{:.4f}", s.noise_floor) : std::string("not measured"),
                       s.seeds);
    out += "| knob | value | M_LR/M_tot | error | energy drift | max overlap / r | t_sim / t_dyn | steps | "
           "wall s | CPU s | speed-up | Mpart-steps/s | Pareto |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : s.rows)
      out += fmt::format("| {} | {} | {:.4f} | {:.4f} | {} | {} | {:.2f} | {} | {:.1f} | {:.1f} | {:.2f} | "
                         "{:.2f} | {} |\n",
                         r.knob, r.value, r.M_LR_over_M_tot, r.error, num(r.energy_drift, "{:.2e}"),
                         num(r.max_overlap, "{:.4f}"), r.t_sim_tdyn, r.steps, r.wall_s, r.cost_s, r.speedup,
                         r.particle_steps_per_s / 1e6, r.pareto ? "yes" : "");
  }
  if (!report.warnings.empty()) {
    out += "\n## Warnings\n\n";
    for (const auto& w : report.warnings) out += "- " + w + "\n";
  }
  return out;
}

std::string accuracy_to_terminal(const AccuracyReport& report) {
  std::string out = fmt::format("{:<10} {:>6} {:>10} {:>10} {:>9}\n", "preset", "scenes", "max_error",
                                "mean_error", "speed-up");
  for (const auto& p : report.presets)
    out += p.scenes ? fmt::format("{:<10} {:>6} {:>10.4f} {:>10.4f} {:>9.2f}\n", p.name, p.scenes,
                                  p.max_error, p.mean_error, p.median_speedup)
                    : fmt::format("{:<10} {:>6} {:>10}\n", p.name, 0, "not run");
  out +=
      fmt::format("\n{:<18} {:<24} {:>6} {:>10} {:>9}\n", "knob", "value", "scenes", "max_error", "speed-up");
  for (const auto& k : knob_summaries(report))
    out += fmt::format("{:<18} {:<24} {:>6} {:>10.4f} {:>9.2f}\n", k.knob, k.value, k.scenes, k.max_error,
                       k.median_speedup);
  for (const auto& s : report.scenes)
    out += fmt::format("scene {}: reference M_LR/M_tot {:.4f}, noise floor {} ({} seeds)\n", s.scene,
                       s.reference_M_LR, s.seeds >= 2 ? fmt::format("{:.4f}", s.noise_floor) : "-", s.seeds);
  for (const auto& w : report.warnings) out += "warning: " + w + "\n";
  return out;
}

} // namespace rubble::analysis
