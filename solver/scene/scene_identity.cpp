#include "solver/scene/scene_identity.hpp"

#include "solver/contact/material.hpp"
#include "solver/core/version.hpp"
#include "solver/scene/scene_config.hpp"

#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <xxhash.h>

namespace rubble {
namespace {

// The law a scene's JSON names (absent keys keep ContactLaw's defaults, as scene_from_json would).
ContactLaw scene_json_law(const nlohmann::json& j) {
  ContactLaw law;
  law.slip_reset_b = j.value("slip_reset_b", law.slip_reset_b);
  law.normal_clamp = j.value("normal_clamp", law.normal_clamp);
  law.spring_rotation = j.value("spring_rotation", law.spring_rotation);
  return law;
}

// The target relaxes while spinning only with spin_relax_tdyn > 0 and a finite period.
bool spin_relaxes(const nlohmann::json& j) {
  const auto t = j.find("spin_relax_tdyn");
  const auto P = j.find("P_spin_h");
  return t != j.end() && t->is_number() && t->get<double>() > 0 && !(P != j.end() && P->is_string());
}

std::string number_canonical(double x) {
  if (std::isinf(x)) return x > 0 ? "\"inf\"" : "\"-inf\"";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x == 0 ? 0.0 : x); // -0 and 0 are the same scene
  return buf;
}

void canonical_write(const nlohmann::json& j, std::string& out) {
  switch (j.type()) {
  case nlohmann::json::value_t::object: {
    out += '{';
    bool first = true;
    for (const auto& [k, v] : j.items()) { // nlohmann's object is a std::map: keys come sorted
      if (!first) out += ',';
      first = false;
      out += nlohmann::json(k).dump();
      out += ':';
      canonical_write(v, out);
    }
    out += '}';
    break;
  }
  case nlohmann::json::value_t::array: {
    out += '[';
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (i) out += ',';
      canonical_write(j[i], out);
    }
    out += ']';
    break;
  }
  case nlohmann::json::value_t::number_integer:
  case nlohmann::json::value_t::number_unsigned:
  case nlohmann::json::value_t::number_float:
    out += number_canonical(j.get<double>());
    break;
  case nlohmann::json::value_t::string: {
    const auto& s = j.get_ref<const std::string&>();
    if (s == "inf" || s == ".inf" || s == "+inf")
      out += "\"inf\"";
    else
      out += j.dump();
    break;
  }
  default:
    out += j.dump(); // null, boolean
  }
}

template <class Pick>
std::set<std::string> keys_where(Pick pick) {
  std::set<std::string> out;
  for (const auto& key : scene_keys())
    if (pick(*scene_key_identity(key))) out.insert(key);
  return out;
}

} // namespace

nlohmann::json scene_identity_json(const nlohmann::json& scene) {
  if (!scene.is_object()) return scene;
  const bool coulomb = scene_json_law(scene).is_coulomb();
  const bool relaxes = spin_relaxes(scene);
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [key, value] : scene.items()) {
    const KeyIdentityInfo* id = scene_key_identity(key);
    if (!id) {
      out[key] = value;
      continue;
    }
    switch (id->identity) {
    case KeyIdentity::Physics:
      out[key] = value;
      break;
    case KeyIdentity::OmittedAtDefault:
      if (value != (id->legacy_default.is_null() ? id->default_value : id->legacy_default)) out[key] = value;
      break;
    case KeyIdentity::LegacyDefault:
      out[key] = value == id->default_value ? id->legacy_default : value;
      break;
    case KeyIdentity::SpinRelax:
      if (relaxes) out[key] = value;
      break;
    case KeyIdentity::ContactLaw:
      if (!coulomb) out[key] = value;
      break;
    case KeyIdentity::PileFile:
      if (value.is_object()) {
        nlohmann::json hashes = nlohmann::json::object();
        for (const char* h : {"target_xxh3", "projectile_xxh3"})
          if (value.contains(h)) hashes[h] = value[h];
        if (!hashes.empty()) out[key] = hashes;
      }
      break;
    case KeyIdentity::NotPhysics:
      break;
    }
  }
  return out;
}

std::string scene_canonical(const nlohmann::json& scene) {
  std::string out;
  canonical_write(scene_identity_json(scene), out);
  return out;
}

std::string scene_case_id(const nlohmann::json& scene) {
  const std::string text =
      fmt::format("rubble-case physics_version={}\n{}", scene_physics_version(scene), scene_canonical(scene));
  return fmt::format("{:016x}", static_cast<unsigned long long>(XXH3_64bits(text.data(), text.size())));
}

const std::set<std::string>& scene_keys_non_physics() {
  static const std::set<std::string> keys =
      keys_where([](const KeyIdentityInfo& i) { return i.identity == KeyIdentity::NotPhysics; });
  return keys;
}

const std::set<std::string>& scene_keys_not_setting() {
  static const std::set<std::string> keys = [] {
    auto k =
        keys_where([](const KeyIdentityInfo& i) { return i.axis || i.identity == KeyIdentity::NotPhysics; });
    k.insert("replica_mode"); // a campaign key, should a scene ever carry it
    return k;
  }();
  return keys;
}

int scene_physics_version(const nlohmann::json& scene) {
  return scene_json_law(scene).is_coulomb() ? kPhysicsVersionCoulomb : kPhysicsVersion;
}

void scene_json_upgrade(nlohmann::json& j, int version) {
  if (version > kPhysicsVersionCoulomb || !j.is_object()) return;
  const ContactLaw coulomb = ContactLaw::coulomb();
  if (!j.contains("slip_reset_b")) j["slip_reset_b"] = coulomb.slip_reset_b;
  if (!j.contains("normal_clamp")) j["normal_clamp"] = coulomb.normal_clamp;
  if (!j.contains("spring_rotation")) j["spring_rotation"] = coulomb.spring_rotation;
}

void scene_json_complete(nlohmann::json& j, int version) {
  scene_json_upgrade(j, version);
  if (!j.is_object()) return;
  for (const auto& key : scene_keys()) {
    if (j.contains(key)) continue;
    const KeyIdentityInfo* id = scene_key_identity(key);
    const nlohmann::json& value = id->legacy_default.is_null() ? id->default_value : id->legacy_default;
    if (!value.is_null()) j[key] = value;
  }
}

} // namespace rubble
