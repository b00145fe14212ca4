// One scene end to end: bodies -> piles (built or cached) -> set-up -> step loop -> outcome -> files.
#pragma once

#include "solver/integrate/run_loop.hpp"
#include "solver/scene/pile_builder.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/scene/scene_params.hpp"

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace rubble {

struct SolveOptions {
  std::filesystem::path out_dir; // result.json, final.h5 (and snapshots.h5) go here
  int threads = 0;               // 0: OpenMP default
  bool progress = false;         // live progress line on stderr
  bool log = true;               // one-line summaries on stderr
  ResourceLimits limits;         // refused past them before anything is built (exit 2)
  // Checkpoints into DIR/checkpoint.bin (solver/integrate/checkpoint.hpp) every so many steps and/or wall
  // seconds, at the next block boundary; 0: never. With resume, a matching DIR/checkpoint.bin is continued
  // from.
  std::int64_t checkpoint_every_steps = 0;
  double checkpoint_every_s = 0;
  bool resume = false;
  int halt_after_checkpoints = 0; // TEST ONLY: stop (RunStopped, exit 75) after this many checkpoints
};

// RunStopped and solve_stop_signals_install: solver/integrate/run_loop.hpp.

// The opening of the warning of a run that ended before the bodies first touched (expect_contact: false).
inline constexpr const char* kNoCollisionWarning = "no collision: ";

// Identity of a scene for checkpoints: its case id (scene_case_id) and the SIMD target (`ID@AVX3`), so a
// checkpoint resumes only its own case on the target that built its pile (docs/sweep.md, "SIMD targets").
std::string checkpoint_scene_key(const SceneParams& params);

// The scene's target and projectile piles (METHOD 1: equal particles, the projectile's radius and mass those
// of the target's), from the cache or built.
struct ScenePiles {
  Pile target, projectile;
};
ScenePiles scene_piles_obtain(const SceneParams& params, int threads);

// Runs the scene and writes DIR/result.json and DIR/final.h5 atomically; returns the result document.
// Throws ConfigError for an impossible scene (e.g. dt above tau/5), SolverError when the run goes unstable
// (then DIR/failed.h5 holds the last state and DIR/snapshots.h5 the frames written so far), RunStopped.
nlohmann::json solve_run(const SceneParams& params, const SolveOptions& options);

} // namespace rubble
