// One scene end to end: bodies -> piles (built or cached) -> set-up -> step loop -> outcome -> files.
#pragma once

#include "solver/pile_builder.hpp"
#include "solver/scene_params.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rubble {

struct SolveOptions {
  std::filesystem::path out_dir; // result.json, final.h5 (and snapshots.h5) go here
  int threads = 0;               // 0: OpenMP default
  bool progress = false;         // live progress line on stderr
  bool log = true;               // one-line summaries on stderr
};

// The scene's target and projectile piles (METHOD 1: equal particles, the projectile's radius and mass those
// of the target's), from the cache or built.
struct ScenePiles {
  Pile target, projectile;
};
ScenePiles scene_piles_obtain(const SceneParams& params, int threads);

// Runs the scene and writes DIR/result.json and DIR/final.h5 atomically; returns the result document.
// Throws ConfigError for an impossible scene (e.g. dt above tau/5), SolverError when the run goes unstable.
nlohmann::json solve_run(const SceneParams& params, const SolveOptions& options);

} // namespace rubble
