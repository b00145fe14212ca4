// Scene YAML: parse, validate, override, serialise. Schema and defaults: docs/scene.md. Implemented in
// scene_values.cpp (scalar parsing, suggestions), scene_keys.cpp (the key table, presets, serialisation) and
// scene_validate.cpp (cross-key checks, estimates, limits).
//
// Every error names the source (file), the line and the key, e.g.
//   "campaigns/scenes/headon.yaml:4: unknown key 'v_imp' (did you mean 'v_imp_mps'?)".
#pragma once

#include "solver/scene/scene_identity.hpp"
#include "solver/scene/scene_params.hpp"
#include "solver/scene/scene_physics.hpp"

#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>
#include <yaml-cpp/yaml.h>

namespace rubble {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// YAML::Load for files: syntax errors and a second document ('---') are ConfigErrors naming source:line.
YAML::Node yaml_load_one(const std::string& text, const std::string& source);

// All keys of the schema, in documentation order.
const std::vector<std::string>& scene_keys();
// Keys whose value may be a mapping (size_dist: {kind: ..., ...}); every other key takes a scalar.
bool scene_key_takes_mapping(const std::string& key);

// Which keys a case id hashes, and how: solver/scene/scene_identity.hpp.

// Names of the numerical-knob presets (fast, standard, paper); their values: docs/scene.md.
const std::vector<std::string>& scene_preset_names();

// Set one key from a YAML scalar (value checked for type and range). `where` is "file:line" for messages;
// `base` is where a relative file path of the value starts (pile_file: the scene file's directory; "" = the
// working directory). Setting "preset" applies that preset's knobs to p at once. The key is recorded in
// p.keys_given; with a body from a file (pile_file) the keys it determines are then checked and derived.
void scene_set(SceneParams& p, const std::string& key, const YAML::Node& value, const std::string& where,
               const std::filesystem::path& base = {});

// Apply a YAML mapping of scene keys onto p (a preset key is applied first). source names the file.
void scene_apply(SceneParams& p, const YAML::Node& map, const std::string& source);

// Apply "key=value" overrides (the value is parsed as YAML), in order; a preset among them goes first.
void scene_apply_overrides(SceneParams& p, const std::vector<std::string>& overrides);

// Load a scene file: defaults, then the preset (the last one named by the overrides, else the file's), then
// the file's other keys, then the overrides' other keys; then scene_validate (its warnings are dropped here:
// call scene_validate again to show them).
SceneParams scene_load(const std::string& path, const std::vector<std::string>& overrides = {});

// Cross-key checks that need the whole scene; throws ConfigError. Returns warnings (e.g. spin above
// break-up).
std::vector<std::string> scene_validate(const SceneParams& p);

// The slowest v_imp_mps at which the scene, its other keys as given, still collides in time on the nominal
// bodies' two-body orbit: above the mutual escape speed from its start distance and touching t_end's margin
// before t_end (both checks rise with the speed). To 1 mm/s, rounded up; 0 when expect_contact is false.
// `why` (optional) gets the refusal just below it. A search never proposes slower (sweep/search.cpp).
double scene_slowest_speed(const SceneParams& p, std::string* why = nullptr);

// What a scene will cost, from its parameters alone (before any pile is built): the cost model of the sweep
// (docs/sweep.md) and the memory estimate of docs/scene.md ("Resource limits").
struct SceneEstimate {
  double particles = 0;     // N_t + N_p
  double m_particle_kg = 0; // M_t / N_t
  double r_particle_m = 0;  // R_t (phi / N_t)^(1/3)
  GrainExtremes grains;     // the particle extremes k_n and dt follow (scene_grains_nominal)
  double k_n = 0, tau_s = 0, dt_s = 0, t_end_s = 0;
  double steps = 0;                // ceil(t_end / dt)
  double relax_particle_steps = 0; // the spin relaxation's N_t x ceil(t_relax / dt) (0 when off or no spin)
  double memory_bytes = 0; // particles x the measured peak resident bytes per particle (scene_validate.cpp)
};
SceneEstimate scene_estimate(const SceneParams& p);

// Limits a scene must stay within (exit 2 past them, naming the key and the estimate). Those who mean it
// raise them: `rubble solve --max-steps N --max-memory-gb G` (and `rubble run`, which passes them on).
struct ResourceLimits {
  double max_steps = 1e8;      // ~75x the reference scene's 1.32 M steps
  double max_memory_bytes = 0; // 0: half of the machine's physical memory
};
double memory_physical_bytes();
void scene_limits_check(const SceneParams& p, const ResourceLimits& limits = {});

// scene_projectile_count: solver/scene/scene_physics.hpp.

// Fully resolved scene as JSON (every key, canonical types; inf as the string "inf"; unset optionals as
// null).
nlohmann::json scene_to_json(const SceneParams& p);

// The scene of a result.json document (its "scene", upgraded by its physics_version). Errors name `source`.
SceneParams scene_from_result(const nlohmann::json& result, const std::string& source);

// Inverse of scene_to_json: defaults, then the preset, then every key present (values checked as in YAML;
// a number key takes a JSON number or the string "inf"). Errors name `source`.
SceneParams scene_from_json(const nlohmann::json& j, const std::string& source = "json");

// A YAML scene file holding every key, which scene_load reads back to an identical SceneParams.
std::string scene_to_yaml(const SceneParams& p);

} // namespace rubble
