// libFuzzer target: the scene parser on arbitrary YAML text. Expected refusals are ConfigError (our
// messages) and YAML::Exception (yaml-cpp's syntax errors, which scene_load turns into ConfigError); any
// other exception, crash, hang or sanitizer report is a finding.
#include "solver/scene/scene_config.hpp"

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <yaml-cpp/yaml.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;
  }
  try {
    rubble::SceneParams p;
    rubble::scene_apply(p, node, "fuzz.yaml");
    rubble::scene_validate(p);
    // A scene that parsed must survive its own serialisations.
    const rubble::SceneParams back = rubble::scene_from_json(rubble::scene_to_json(p));
    (void)rubble::scene_to_yaml(back);
  } catch (const rubble::ConfigError&) {
  }
  return 0;
}
