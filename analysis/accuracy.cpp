#include "analysis/accuracy.hpp"

#include "solver/scene/scene_config.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <set>

namespace rubble::analysis {
namespace {
using nlohmann::json;

const std::vector<std::string> kSceneKeys{"b", "delta_deg", "P_spin_h", "v_imp_mps"};
// Table order of the single knobs.
const std::vector<std::string> kKnobOrder{"reference",        "seed",   "N_t",           "steps_per_contact",
                                          "x_max_frac",       "theta",  "gravity_every", "early_stop",
                                          "retire_beyond_Rt", "preset", "several"};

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
    if (scene_keys_non_physics().count(k)) continue;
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

// What a case changes against its scene's reference, the seed aside: (knob, value).
std::pair<std::string, std::string> knob_of(const json& scene, const json& reference) {
  auto diff = keys_differing(scene, reference);
  const bool other_seed = std::erase(diff, std::string("seed")) > 0;
  if (diff.empty())
    return other_seed ? std::pair{std::string("seed"), value_text(scene.at("seed"))}
                      : std::pair{std::string("reference"), std::string()};
  // Switching to the tree (with or without another theta) is the theta knob: the reference's direct
  // summation is the theta -> 0 limit.
  const bool tree_only = std::all_of(diff.begin(), diff.end(),
                                     [](const std::string& k) { return k == "gravity" || k == "theta"; }) &&
                         std::count(diff.begin(), diff.end(), "gravity");
  if (tree_only && scene.value("gravity", "") == "tree") return {"theta", value_text(scene.at("theta"))};
  if (diff.size() == 1) return {diff[0], value_text(scene.at(diff[0]))};
  const std::string preset = scene.value("preset", "");
  if (!preset.empty() && preset != reference.value("preset", "")) {
    json with_preset = preset_scene(reference, preset);
    with_preset["seed"] = scene.at("seed");
    const auto extra = keys_differing(scene, with_preset);
    return {"preset", extra.empty() ? preset : preset + " + " + assignments(scene, extra)};
  }
  return {"several", assignments(scene, diff)};
}

// The number at a JSON pointer, NaN when absent or not a number.
double json_number_at(const json& j, const char* pointer) {
  const json::json_pointer p(pointer);
  return j.contains(p) && j.at(p).is_number() ? j.at(p).get<double>() : NAN;
}

AccuracyRow row_make(const AccuracyRun& run) {
  AccuracyRow r;
  r.case_id = run.case_id;
  r.seed = run.scene.value("seed", std::uint64_t{0});
  r.M_LR_over_M_tot = json_number_at(run.result, "/outcome/M_LR_over_M_tot");
  r.energy_drift = json_number_at(run.result, "/diagnostics/energy_drift_rel");
  r.angmom_drift = json_number_at(run.result, "/diagnostics/angmom_drift_rel");
  r.max_overlap = json_number_at(run.result, "/diagnostics/max_overlap_frac");
  r.t_sim_tdyn =
      json_number_at(run.result, "/numerics/t_sim_s") / json_number_at(run.result, "/bodies/t_dyn_s");
  const double steps = json_number_at(run.result, "/numerics/steps");
  r.steps = std::isfinite(steps) ? static_cast<std::int64_t>(steps) : 0;
  double pile = json_number_at(run.result, "/timing/phases_s/pile");
  if (!std::isfinite(pile)) pile = 0;
  r.wall_s = json_number_at(run.result, "/timing/wall_s") - pile;
  r.cost_s = std::isfinite(run.cpu_s) && run.cpu_s > pile ? run.cpu_s - pile : r.wall_s;
  r.particle_steps_per_s = json_number_at(run.result, "/timing/particle_steps_per_s");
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
  if (a.value != b.value) return a.value < b.value;
  return a.seed < b.seed;
}

// Seed rows are not choices (they measure the scatter): they are neither on the front nor dominate.
void pareto_mark(std::vector<AccuracyRow>& rows) {
  for (auto& r : rows) {
    r.pareto = r.knob != "seed" && std::none_of(rows.begin(), rows.end(), [&](const AccuracyRow& o) {
                 return o.knob != "seed" && o.error <= r.error && o.cost_s <= r.cost_s &&
                        (o.error < r.error || o.cost_s < r.cost_s);
               });
  }
}

double mean_of(const std::vector<double>& v) {
  double sum = 0;
  for (double x : v) sum += x;
  return v.empty() ? NAN : sum / static_cast<double>(v.size());
}

double sample_sd(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = mean_of(v);
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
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
    std::map<std::uint64_t, const AccuracyRow*> reference_by_seed;
    std::vector<double> seeds;
    for (const auto& r : s.rows)
      if (r.knob == "reference" || r.knob == "seed") {
        reference_by_seed[r.seed] = &r;
        seeds.push_back(r.M_LR_over_M_tot);
      }
    s.seeds = static_cast<int>(seeds.size());
    s.seeds_mean = mean_of(seeds);
    s.noise_floor = sample_sd(seeds);
    // Seed rows are the noise: compared with the reference itself. Knob rows: with the same seed's reference.
    for (auto& r : s.rows) {
      const auto same = reference_by_seed.find(r.seed);
      r.paired = r.knob != "seed" && same != reference_by_seed.end();
      r.reference_M_LR = r.paired ? same->second->M_LR_over_M_tot : s.reference_M_LR;
      const double ref_cost = r.paired ? same->second->cost_s : s.reference_cost_s;
      r.error = std::abs(r.M_LR_over_M_tot - r.reference_M_LR);
      r.speedup = ref_cost / r.cost_s;
    }
    std::stable_sort(s.rows.begin(), s.rows.end(), row_before);
    pareto_mark(s.rows);
    for (std::size_t i = 0; i < s.rows.size();) {
      std::size_t j = i;
      while (j < s.rows.size() && s.rows[j].knob == s.rows[i].knob && s.rows[j].value == s.rows[i].value) ++j;
      if (s.rows[i].knob != "reference" && s.rows[i].knob != "seed") {
        AccuracyGroup g{label, s.rows[i].knob, s.rows[i].value};
        std::vector<double> diffs;
        double cost = 0, ref_cost = 0;
        for (std::size_t k = i; k < j; ++k) {
          diffs.push_back(s.rows[k].M_LR_over_M_tot - s.rows[k].reference_M_LR);
          g.max_error = std::max(g.max_error, s.rows[k].error);
          cost += s.rows[k].cost_s;
          ref_cost += s.rows[k].cost_s * s.rows[k].speedup; // the cost of the run it is compared with
        }
        g.n = static_cast<int>(diffs.size());
        g.bias = mean_of(diffs);
        if (g.n >= 2) g.bias_stderr = sample_sd(diffs) / std::sqrt(static_cast<double>(g.n));
        g.speedup = ref_cost / cost;
        s.groups.push_back(g);
      }
      i = j;
    }
    report.scenes.push_back(std::move(s));
  }

  for (const auto& name : scene_preset_names()) {
    PresetMeasure m;
    m.name = name;
    std::vector<double> speedups;
    const bool is_reference = reference.value("preset", "") == name;
    for (const auto& s : report.scenes) {
      if (is_reference) { // the preset is the reference configuration itself: error 0 by definition
        ++m.scenes;
        ++m.runs;
        speedups.push_back(1.0);
        continue;
      }
      for (const auto& g : s.groups) {
        if (g.knob != "preset" || g.value != name) continue;
        ++m.scenes;
        m.runs += g.n;
        m.max_error = std::max(m.max_error, g.max_error);
        m.max_bias = std::max(m.max_bias, std::abs(g.bias));
        if (std::isfinite(g.bias_stderr))
          m.max_bias_stderr =
              std::isfinite(m.max_bias_stderr) ? std::max(m.max_bias_stderr, g.bias_stderr) : g.bias_stderr;
        speedups.push_back(g.speedup);
      }
    }
    if (!speedups.empty()) {
      m.median_speedup = median(speedups);
      m.min_speedup = *std::min_element(speedups.begin(), speedups.end());
    }
    report.presets.push_back(m);
  }
  return report;
}

std::string accuracy_to_csv(const AccuracyReport& report) {
  std::string out =
      "scene,knob,value,seed,case_id,M_LR_over_M_tot,reference_M_LR,paired,error,noise_floor,"
      "energy_drift_rel,angmom_drift_rel,max_overlap_frac,t_sim_tdyn,steps,wall_s,cost_s,speedup,"
      "particle_steps_per_s,pareto\n";
  for (const auto& s : report.scenes)
    for (const auto& r : s.rows)
      out += fmt::format(
          "{},{},\"{}\",{},{},{:.6g},{:.6g},{},{:.6g},{:.6g},{:.4g},{:.4g},{:.4g},{:.4g},{},{:.4g},"
          "{:.4g},{:.4g},{:.4g},{}\n",
          s.scene, r.knob, r.value, r.seed, r.case_id, r.M_LR_over_M_tot, r.reference_M_LR, r.paired ? 1 : 0,
          r.error, s.noise_floor, r.energy_drift, r.angmom_drift, r.max_overlap, r.t_sim_tdyn, r.steps,
          r.wall_s, r.cost_s, r.speedup, r.particle_steps_per_s, r.pareto ? 1 : 0);
  return out;
}

namespace {

// A knob value over the scenes: the worst scene's bias and single-run error, the median speed-up.
struct KnobSummary {
  std::string knob, value;
  int scenes = 0, runs = 0;
  double max_bias = 0, max_bias_stderr = NAN, max_error = 0, max_error_over_noise = NAN, median_speedup = 0;
};

std::vector<KnobSummary> knob_summaries(const AccuracyReport& report) {
  std::vector<KnobSummary> out;
  std::vector<const AccuracyGroup*> groups;
  std::map<std::string, double> noise; // by scene
  for (const auto& s : report.scenes) {
    noise[s.scene] = s.noise_floor;
    for (const auto& g : s.groups) groups.push_back(&g);
  }
  std::map<std::pair<std::string, std::string>, std::vector<const AccuracyGroup*>> by_knob;
  std::vector<std::pair<std::string, std::string>> order;
  for (const auto* g : groups) {
    const auto key = std::make_pair(g->knob, g->value);
    if (!by_knob.count(key)) order.push_back(key);
    by_knob[key].push_back(g);
  }
  std::stable_sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    AccuracyRow ra, rb;
    std::tie(ra.knob, ra.value) = a;
    std::tie(rb.knob, rb.value) = b;
    return row_before(ra, rb);
  });
  for (const auto& key : order) {
    KnobSummary k{key.first, key.second};
    std::vector<double> speedups;
    for (const auto* g : by_knob[key]) {
      ++k.scenes;
      k.runs += g->n;
      k.max_bias = std::max(k.max_bias, std::abs(g->bias));
      if (std::isfinite(g->bias_stderr))
        k.max_bias_stderr =
            std::isfinite(k.max_bias_stderr) ? std::max(k.max_bias_stderr, g->bias_stderr) : g->bias_stderr;
      k.max_error = std::max(k.max_error, g->max_error);
      if (noise[g->scene] > 0) {
        const double r = g->max_error / noise[g->scene];
        k.max_error_over_noise =
            std::isfinite(k.max_error_over_noise) ? std::max(k.max_error_over_noise, r) : r;
      }
      speedups.push_back(g->speedup);
    }
    k.median_speedup = median(speedups);
    out.push_back(k);
  }
  return out;
}

std::string bias_text(double bias, double stderr_) {
  return std::isfinite(stderr_) ? fmt::format("{:.4f} ± {:.4f}", bias, stderr_) : fmt::format("{:.4f}", bias);
}

} // namespace

std::string accuracy_to_markdown(const AccuracyReport& report) {
  std::string out = "# Accuracy against cost\n\n";
  out +=
      "Error of a run: |M_LR/M_tot - the reference's| for the same scene and pile seed (paired). Bias of a "
      "knob "
      "value: the mean signed difference over the seeds it was run with, ± its standard error. Cost: CPU "
      "seconds without the pile phase (piles are built once and cached); speed-up: the reference's cost over "
      "the run's. Noise floor: standard deviation of M_LR/M_tot over the reference configuration's "
      "seeds.\n\n";
  out +=
      "## Presets\n\n| preset | scenes | runs | max error (one run) | max \\|bias\\| | max stderr | median "
      "speed-up | min speed-up |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : report.presets) {
    if (p.scenes == 0) {
      out += fmt::format("| {} | 0 | 0 | not measured | | | | |\n", p.name);
      continue;
    }
    out += fmt::format("| {} | {} | {} | {:.4f} | {:.4f} | {} | {:.2f} | {:.2f} |\n", p.name, p.scenes,
                       p.runs, p.max_error, p.max_bias, num(p.max_bias_stderr, "{:.4f}"), p.median_speedup,
                       p.min_speedup);
  }
  out += "\n## Each knob over the scenes\n\n| knob | value | scenes | runs | max \\|bias\\| | max stderr | "
         "max error "
         "(one run) | max error / noise floor | median speed-up |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& k : knob_summaries(report))
    out += fmt::format("| {} | {} | {} | {} | {:.4f} | {} | {:.4f} | {} | {:.2f} |\n", k.knob, k.value,
                       k.scenes, k.runs, k.max_bias, num(k.max_bias_stderr, "{:.4f}"), k.max_error,
                       num(k.max_error_over_noise, "{:.2f}"), k.median_speedup);
  for (const auto& s : report.scenes) {
    out += fmt::format(
        "\n## {}\n\nReference M_LR/M_tot = {:.4f} (seed 1), cost {:.1f} CPU s; over {} seeds: mean "
        "{:.4f}, noise floor {}.\n\n",
        s.scene, s.reference_M_LR, s.reference_cost_s, s.seeds, s.seeds_mean,
        s.seeds >= 2 ? fmt::format("{:.4f}", s.noise_floor) : std::string("not measured"));
    out += "| knob | value | seed | M_LR/M_tot | error | energy drift | max overlap / r | t_sim / t_dyn | "
           "steps | "
           "wall s | CPU s | speed-up | Mpart-steps/s | Pareto |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& r : s.rows)
      out += fmt::format(
          "| {} | {} | {} | {:.4f} | {:.4f}{} | {} | {} | {:.2f} | {} | {:.1f} | {:.1f} | {:.2f} | "
          "{:.2f} | {} |\n",
          r.knob, r.knob == "seed" ? "" : r.value, r.seed, r.M_LR_over_M_tot, r.error,
          r.paired || r.knob == "reference" || r.knob == "seed" ? "" : " (vs seed 1)",
          num(r.energy_drift, "{:.2e}"), num(r.max_overlap, "{:.4f}"), r.t_sim_tdyn, r.steps, r.wall_s,
          r.cost_s, r.speedup, r.particle_steps_per_s / 1e6, r.pareto ? "yes" : "");
  }
  if (!report.warnings.empty()) {
    out += "\n## Warnings\n\n";
    for (const auto& w : report.warnings) out += "- " + w + "\n";
  }
  return out;
}

std::string accuracy_to_terminal(const AccuracyReport& report) {
  std::string out = fmt::format("{:<10} {:>6} {:>5} {:>10} {:>18} {:>9}\n", "preset", "scenes", "runs",
                                "max_error", "max_bias", "speed-up");
  for (const auto& p : report.presets)
    out += p.scenes ? fmt::format("{:<10} {:>6} {:>5} {:>10.4f} {:>18} {:>9.2f}\n", p.name, p.scenes, p.runs,
                                  p.max_error, bias_text(p.max_bias, p.max_bias_stderr), p.median_speedup)
                    : fmt::format("{:<10} {:>6} {:>5} {:>10}\n", p.name, 0, 0, "not run");
  out += fmt::format("\n{:<18} {:<26} {:>6} {:>5} {:>10} {:>18} {:>9}\n", "knob", "value", "scenes", "runs",
                     "max_error", "max_bias", "speed-up");
  for (const auto& k : knob_summaries(report))
    out += fmt::format("{:<18} {:<26} {:>6} {:>5} {:>10.4f} {:>18} {:>9.2f}\n", k.knob, k.value, k.scenes,
                       k.runs, k.max_error, bias_text(k.max_bias, k.max_bias_stderr), k.median_speedup);
  for (const auto& s : report.scenes)
    out += fmt::format("scene {}: reference M_LR/M_tot {:.4f}; {} seeds: mean {:.4f}, noise floor {}\n",
                       s.scene, s.reference_M_LR, s.seeds, s.seeds_mean,
                       s.seeds >= 2 ? fmt::format("{:.4f}", s.noise_floor) : "-");
  for (const auto& w : report.warnings) out += "warning: " + w + "\n";
  return out;
}

} // namespace rubble::analysis
