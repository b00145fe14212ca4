// A scene's identity: what a case id and a checkpoint key hash (docs/conventions.md "Case identity"). One
// rule, driven by each key's KeyIdentity in the key table (scene_keys.cpp): hash what the user chose that
// changes the physics, leave out what only watches or writes the run, and hash keys added after cases existed
// so that their old cases keep their ids (tests/sweep/test_campaign.cpp CaseIdsArePinned).
#pragma once

#include <nlohmann/json.hpp>
#include <set>
#include <string>

namespace rubble {

enum class KeyIdentity {
  Physics,          // hashed, whatever its value
  OmittedAtDefault, // hashed unless it does what the code did before the key existed: its default, or its
                    // legacy_default once the default has changed since (then that value is left out)
  LegacyDefault,    // at its default, hashed as the value it replaced (KeyIdentityInfo::legacy_default)
  SpinRelax,        // hashed only when the target relaxes while spinning (spin_relax_tdyn > 0, finite P)
  ContactLaw,       // left out when the three law keys make the Coulomb law: physics version 2's, bit for bit
  PileFile,   // pile_file: left out when no body comes from a file; else hashed as the particles' hashes
              // only (target_xxh3, projectile_xxh3), never the paths
  NotPhysics, // never hashed: how the run is watched and written (frames, history, cache, preset name)
};

struct KeyIdentityInfo {
  KeyIdentity identity = KeyIdentity::Physics;
  bool axis = false; // a grid axis, the seed or the replica: varies within one setting by design
  nlohmann::json default_value, legacy_default; // legacy_default: null unless the rule names one
};

// The key's entry of the key table; nullptr for an unknown key (its value is then hashed as given).
const KeyIdentityInfo* scene_key_identity(const std::string& key);

// The scene JSON as it is hashed: NotPhysics keys dropped, the others by their KeyIdentity. Not an object:
// returned as is.
nlohmann::json scene_identity_json(const nlohmann::json& scene);

// scene_identity_json in canonical text (sorted keys, numbers to 17 digits, -0 as 0, inf as "inf").
std::string scene_canonical(const nlohmann::json& scene);

// A case id: XXH3-64 (16 hex digits) of the physics version the scene is made with and its canonical text.
// The checkpoint key of a run is the same id: a checkpoint resumes only its own case.
std::string scene_case_id(const nlohmann::json& scene);

// Keys whose identity is NotPhysics (the accuracy study does not count them as knobs).
const std::set<std::string>& scene_keys_non_physics();
// Keys that vary within one setting by design: the axes and the NotPhysics keys. Every other key that differs
// between two cases makes them two settings (Store::scene_keys_varying, rubble analyze, rubble compare).
const std::set<std::string>& scene_keys_not_setting();

// The physics version a scene's case id is made with: kPhysicsVersionCoulomb for the Coulomb law (the
// physics is version 2's), kPhysicsVersion otherwise.
int scene_physics_version(const nlohmann::json& scene);

// A scene read back from a result of physics version `version` (result.json's physics_version): up to
// version 2 the law was not a key and was the Coulomb law, so its keys are added as such where absent.
void scene_json_upgrade(nlohmann::json& scene, int version);

// A stored scene made whole: upgraded from its physics version, then every schema key it lacks (it was
// stored before the key existed) set to what the code did then: the key's legacy default where it names one,
// else its default (keys whose default is unset stay absent). Two scenes then differ in a key exactly when
// they ran differently (the settings of rubble analyze and rubble compare).
void scene_json_complete(nlohmann::json& scene, int version);

} // namespace rubble
