// Campaign files: a YAML grid of collision scenes, expanded into hashed, de-duplicated cases.
// Schema: docs/sweep.md. Every error names the file, the line and the key.
#pragma once

#include "solver/core/version.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/scene/scene_params.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace rubble::sweep {

// The solver's physics version (solver/core/version.hpp) is part of every case id, so results of an older
// physics are never mistaken for new ones.
using rubble::kPhysicsVersion;

// One fully resolved collision of a campaign.
struct Case {
  std::string id;     // case_id_compute(scene): 16 hex digits
  SceneParams params; // defaults + block values: the case itself
  double cost = 0;    // case_cost(params): particles x steps
  std::string origin; // "file:line" of the grid block that first produced it
  // scene_to_json(params): its canonical form (the id's input, the store's scene_json). Made when asked, not
  // kept: a JSON scene is ~5 KB, and a campaign may hold a million cases.
  nlohmann::json scene() const;
};

// `replicas: n` and `replica_mode` (defaults or a grid block): every grid point runs n times on
// statistically independent targets. Replica 0 is the scene as given; replica k > 0 sets the scene key
// `replica: k` (the target turned by a random rotation drawn from (seed, k)) and, with mode `pile`, also a
// new pile seed derived from the base seed and k (a new collapse per replica).
struct ReplicaSpec {
  int count = 1;
  bool new_piles = false; // replica_mode: rotation (false) | pile (true)
};

// The scene of replica k of a grid point whose scene (base seed included) is `point`.
SceneParams replica_params(const SceneParams& point, int k, const ReplicaSpec& spec);

// `search: {target, v_imp_mps: [lo, hi], rel_tol, max_runs}` in a grid block (docs/sweep.md): the runner
// proposes the speeds of the block's groups from their finished results (sweep/search.hpp).
struct SearchSpec {
  double target = 0.5; // M_LR/M_tot at the threshold
  double v_lo_mps = 0, v_hi_mps = 0;
  double rel_tol = 0.03; // stop once the 95% half-width of Q* is below rel_tol Q*
  int max_runs = 24;     // cases per group, replicas included
  // The slowest speed the group's scene collides in time at (scene_slowest_speed, set when the campaign is
  // read): the walk below the range stops there instead of proposing runs that would be refused.
  double v_floor_mps = 0;
};

// One searched group: a grid point without its speed.
struct SearchGroup {
  SceneParams base; // defaults + block values; v_imp_mps and replica are set per case
  ReplicaSpec replicas;
  SearchSpec spec;
  std::string origin; // file:line of the block
  std::string label;  // "b=0 delta=90 P=3h"
};

// A resolved case from its scene (id, cost, origin).
Case case_make(const SceneParams& params, const std::string& origin);

struct Campaign {
  std::string name, description;
  std::string source; // the file it came from
  std::string text;   // the file's text (stored with the campaign)
  SceneParams
      defaults; // the scene defaults with the file's `defaults` applied (an accuracy study's reference)
  std::vector<Case> cases;           // union of the blocks' products, first appearance order, no duplicates
  std::vector<SearchGroup> searches; // groups of `search:` blocks; their cases come from the runner
};

// What a campaign may expand to: the grid is counted before it is expanded, and every case's estimated steps
// and memory checked (solver/scene/scene_config.hpp), so a mistyped grid is refused instead of filling
// memory.
struct CampaignLimits {
  double max_cases = 1e5; // `rubble run --max-cases`
  ResourceLimits resources;
};

// Parse and expand a campaign; throws ConfigError naming file:line and key. Overrides (`rubble run --set
// key=value`) make a variant: the campaign `<name>@<key=value,...>`, its `set` list extended by them.
Campaign campaign_load(const std::filesystem::path& path, const CampaignLimits& limits = {},
                       const std::vector<std::string>& overrides = {});
Campaign campaign_with_overrides(const std::string& text, const std::string& source,
                                 const CampaignLimits& limits, const std::vector<std::string>& overrides);
// extra_set: items after the file's `set` (no renaming: campaign_with_overrides names the variant).
Campaign campaign_parse(const std::string& text, const std::string& source, const CampaignLimits& limits = {},
                        const std::vector<std::string>& extra_set = {});

// Case identity: scene_case_id (solver/scene/scene_identity.hpp), XXH3-64 of the physics version and the
// scene's canonical text (scene_canonical), as 16 hex digits. Reordered or reformatted input gives the same
// id.
using rubble::scene_canonical;
std::string case_id_compute(const nlohmann::json& scene);

// Expected cost in particle-steps: (N_t + N_p) x ceil(t_end / dt), with the nominal particle and the solver's
// step_choose (scene_estimate, solver/scene/scene_physics.hpp).
double case_cost(const SceneParams& p);

// The case file for `rubble solve`: scene_to_yaml(c.params), every key. Written from the params the case
// holds (no trip through its JSON); scene_load reads it back to the same params, so the same id.
std::string case_yaml(const Case& c);

} // namespace rubble::sweep
