// Scene YAML: parse, validate, override, serialise. Schema and defaults: docs/scene.md.
//
// Every error names the source (file), the line and the key, e.g.
//   "campaigns/scenes/headon.yaml:4: unknown key 'v_imp' (did you mean 'v_imp_mps'?)".
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <yaml-cpp/yaml.h>

#include "solver/scene_params.hpp"

namespace rubble {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// All keys of the schema, in documentation order.
const std::vector<std::string>& scene_keys();

// Set one key from a YAML scalar (value checked for type and range). `where` is "file:line" for messages.
void scene_set(SceneParams& p, const std::string& key, const YAML::Node& value, const std::string& where);

// Apply a YAML mapping of scene keys onto p (a preset key is applied first). source names the file.
void scene_apply(SceneParams& p, const YAML::Node& map, const std::string& source);

// Apply "key=value" overrides (the value is parsed as YAML), in order.
void scene_apply_overrides(SceneParams& p, const std::vector<std::string>& overrides);

// Load a scene file (defaults, then the file, then overrides) and check cross-key constraints.
SceneParams scene_load(const std::string& path, const std::vector<std::string>& overrides = {});

// Cross-key checks that need the whole scene; throws ConfigError. Returns warnings (e.g. spin above break-up).
std::vector<std::string> scene_validate(const SceneParams& p);

// Fully resolved scene as JSON (every key, canonical types; inf as the string "inf"; unset optionals as null).
nlohmann::json scene_to_json(const SceneParams& p);

} // namespace rubble
