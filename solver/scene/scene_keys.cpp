// The scene's key table and presets: every key with its range and serialisation, the presets, applying YAML
// maps, overrides and JSON onto SceneParams, and writing them back (schema: docs/scene.md).
#include "solver/contact/material.hpp"
#include "solver/core/version.hpp"
#include "solver/scene/pile_builder.hpp"
#include "solver/scene/pile_file.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/scene/scene_identity.hpp"
#include "solver/scene/scene_values.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace rubble {
using namespace scene_value;
namespace {

// The numerical-knob presets, measured by the accuracy study (docs/accuracy.md): fast (5.7x cheaper than
// the reference, bias 0.016 +- 0.035 in M_LR/M_tot at N_t 500), standard (the study's numerics), paper
// (stricter tree and gravity updates at 1.4x the cost; no difference from standard is resolvable at
// N_t 500). Each preset sets all four knobs, so the result does not depend on what was set before it.
// The gravity intervals of fast and standard are 5x those the study measured (20 and 10 until 2026-12-23):
// on 16 piles and on the four reference scenes no change of M_LR/M_tot, Q*_RD or K is resolved
// (docs/measurements.md section 8), and the study's resolution runs 1.8x faster for it.
// Values are YAML scalars, checked by the same code as a scene file.
struct Preset {
  const char* name;
  std::vector<std::pair<const char*, const char*>> knobs;
};
const std::vector<Preset>& preset_table() {
  static const std::vector<Preset> table = {
      {"fast",
       {{"steps_per_contact", "15"}, {"theta", "0.7"}, {"gravity_every", "100"}, {"early_stop", "true"}}},
      {"standard",
       {{"steps_per_contact", "30"}, {"theta", "0.5"}, {"gravity_every", "50"}, {"early_stop", "false"}}},
      {"paper",
       {{"steps_per_contact", "30"}, {"theta", "0.3"}, {"gravity_every", "5"}, {"early_stop", "false"}}},
  };
  return table;
}

// One key of the schema: how to set it from YAML and how to write it to JSON and YAML.
struct KeyDef {
  std::string name;
  std::function<void(SceneParams&, const YAML::Node&)> set;
  std::function<nlohmann::json(const SceneParams&)> to_json;
  std::function<std::string(const SceneParams&)> to_yaml;
  KeyIdentityInfo identity = {}; // how it enters case ids (scene_identity.hpp); default_value filled in below
  // A key whose value names files (pile_file): set relative to the directory of the scene that gives it.
  std::function<void(SceneParams&, const YAML::Node&, const std::filesystem::path&)> set_in = {};
};

// The key with its identity (scene_identity.hpp).
KeyDef with(KeyDef def, KeyIdentity identity, nlohmann::json legacy_default = nullptr) {
  def.identity.identity = identity;
  def.identity.legacy_default = std::move(legacy_default);
  return def;
}
KeyDef axis(KeyDef def) {
  def.identity.axis = true;
  return def;
}

nlohmann::json real_json(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return x;
}
std::string real_yaml(double x) {
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  return number_shortest(x);
}

KeyDef key_real(const char* name, double SceneParams::*m, Interval range, bool allow_inf = false) {
  return {name,
          [=](SceneParams& p, const YAML::Node& n) {
            const double x = node_real(n, allow_inf);
            const bool ok = (allow_inf && x == kInf) || range.contains(x);
            if (!ok)
              throw ValueError{"must be " + range.text() + (allow_inf ? " or inf" : "") + ", got " +
                               number_format(x)};
            p.*m = x;
          },
          [=](const SceneParams& p) { return real_json(p.*m); },
          [=](const SceneParams& p) { return real_yaml(p.*m); }};
}

KeyDef key_optional_real(const char* name, std::optional<double> SceneParams::*m, Interval range) {
  return {name,
          [=](SceneParams& p, const YAML::Node& n) {
            if (node_is_auto(n)) {
              (p.*m).reset();
              return;
            }
            double x = 0.0;
            try {
              x = node_real(n, false);
            } catch (const ValueError& e) {
              throw ValueError{e.reason + " (or auto)"};
            }
            if (!range.contains(x)) throw ValueError{"must be " + range.text() + ", got " + number_format(x)};
            p.*m = x;
          },
          [=](const SceneParams& p) { return (p.*m) ? nlohmann::json(*(p.*m)) : nlohmann::json(nullptr); },
          [=](const SceneParams& p) { return (p.*m) ? number_shortest(*(p.*m)) : std::string("auto"); }};
}

KeyDef key_int(const char* name, int SceneParams::*m, long long lo,
               long long hi = std::numeric_limits<int>::max()) {
  return {name,
          [=](SceneParams& p, const YAML::Node& n) {
            const long long v = node_integer(n);
            if (v < lo || v > hi) {
              const std::string range = hi == std::numeric_limits<int>::max()
                                            ? fmt::format(">= {}", lo)
                                            : fmt::format("in [{}, {}]", lo, hi);
              throw ValueError{fmt::format("must be {}, got {}", range, v)};
            }
            p.*m = static_cast<int>(v);
          },
          [=](const SceneParams& p) { return nlohmann::json(p.*m); },
          [=](const SceneParams& p) { return std::to_string(p.*m); }};
}

KeyDef key_bool(const char* name, bool SceneParams::*m) {
  return {name, [=](SceneParams& p, const YAML::Node& n) { p.*m = node_bool(n); },
          [=](const SceneParams& p) { return nlohmann::json(p.*m); },
          [=](const SceneParams& p) { return std::string(p.*m ? "true" : "false"); }};
}

std::string yaml_quote(const std::string& s) {
  return nlohmann::json(s).dump();
}

KeyDef key_string(const char* name, std::string SceneParams::*m) {
  return {name, [=](SceneParams& p, const YAML::Node& n) { p.*m = node_string(n); },
          [=](const SceneParams& p) { return nlohmann::json(p.*m); },
          [=](const SceneParams& p) { return yaml_quote(p.*m); }};
}

// size_dist: a kind name alone (its parameters at their defaults) or a mapping {kind, r_max_over_r_min,
// slope, sigma}; a parameter its kind does not use is refused, so a case id never hides a dead parameter.
SizeDist size_dist_parse(const YAML::Node& n) {
  const std::vector<SizeKind> all = {SizeKind::Equal, SizeKind::Uniform, SizeKind::PowerLaw,
                                     SizeKind::LogNormal};
  std::vector<std::string> kinds;
  for (const SizeKind k : all) kinds.push_back(size_kind_name(k));
  const auto kind_of = [&](const YAML::Node& k) {
    const std::string name = k.IsScalar() ? text_lower(k.Scalar()) : "";
    for (std::size_t i = 0; i < kinds.size(); ++i)
      if (name == kinds[i]) return all[i];
    const std::string near = k.IsScalar() ? text_suggest(name, kinds) : "";
    throw ValueError{"kind must be one of equal, uniform, powerlaw, lognormal, got " + node_describe(k) +
                     (near.empty() ? "" : " (did you mean '" + near + "'?)")};
  };
  SizeDist d;
  if (n.IsScalar()) {
    d.kind = kind_of(n);
    return d;
  }
  if (!n.IsMap())
    throw ValueError{"expected a kind (equal, uniform, powerlaw, lognormal) or a mapping {kind: ..., "
                     "r_max_over_r_min: ..., slope: ...}, got " +
                     node_describe(n)};
  if (!n["kind"]) throw ValueError{"the mapping needs 'kind' (equal, uniform, powerlaw, lognormal)"};
  d.kind = kind_of(n["kind"]);
  const std::vector<std::string> fields = {"kind", "r_max_over_r_min", "slope", "sigma"};
  std::set<std::string> seen;
  for (const auto& kv : n) {
    const std::string f = kv.first.IsScalar() ? kv.first.Scalar() : node_describe(kv.first);
    if (!seen.insert(f).second) throw ValueError{"field '" + excerpt(f) + "' given twice"};
    if (std::find(fields.begin(), fields.end(), f) == fields.end()) {
      const std::string near = text_suggest(f, fields);
      throw ValueError{"unknown field '" + excerpt(f) + "'" +
                       (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                       "; fields: kind, r_max_over_r_min, slope (powerlaw), sigma (lognormal)"};
    }
    if (f == "kind") continue;
    const bool used = (f == "r_max_over_r_min" && !d.equal()) ||
                      (f == "slope" && d.kind == SizeKind::PowerLaw) ||
                      (f == "sigma" && d.kind == SizeKind::LogNormal);
    if (!used)
      throw ValueError{"field '" + f + "' does nothing for kind " + size_kind_name(d.kind) + ": remove it"};
    double x = 0.0;
    try {
      x = node_real(kv.second, false);
    } catch (const ValueError& e) {
      throw ValueError{"field '" + f + "': " + e.reason};
    }
    // Above a ratio of 10 the smallest grains set a step ~30x shorter than the largest need: no such pile
    // is affordable at the study's N, so a larger value is more likely a typo.
    const Interval range = f == "r_max_over_r_min" ? Interval{1.0, false, 10.0, true}
                           : f == "sigma"          ? Interval{0.0, false, 2.0, true}
                                                   : closed(-10.0, 10.0);
    if (!range.contains(x))
      throw ValueError{"field '" + f + "' must be " + range.text() + ", got " + number_format(x)};
    (f == "r_max_over_r_min" ? d.r_max_over_r_min : f == "slope" ? d.slope : d.sigma) = x;
  }
  return d;
}

std::string size_dist_yaml(const SizeDist& d) {
  std::string out = std::string("{kind: ") + size_kind_name(d.kind);
  if (!d.equal()) out += ", r_max_over_r_min: " + number_shortest(d.r_max_over_r_min);
  if (d.kind == SizeKind::PowerLaw) out += ", slope: " + number_shortest(d.slope);
  if (d.kind == SizeKind::LogNormal) out += ", sigma: " + number_shortest(size_dist_sigma(d));
  return out + "}";
}

// pile_file: a path (the target) or a mapping {target: PATH, projectile: PATH}; a relative path is taken from
// the directory of the scene (or campaign) file, from the working directory for --set. Each file is read
// here (pile_file_inspect): a missing, unreadable or unusable one is refused at the key's line. The hashes
// target_xxh3 / projectile_xxh3, which scene_to_yaml and scene_to_json write beside the paths, pin the
// particles instead: the file is then read by the run, which refuses it if its particles changed.
PileFiles pile_file_parse(const YAML::Node& n, const std::filesystem::path& base) {
  PileFiles f;
  if (!n.IsDefined() || n.IsNull()) return f;
  const auto path_of = [&](const YAML::Node& v, const std::string& field) {
    if (!v.IsScalar() || v.Scalar().empty())
      throw ValueError{"field '" + field + "': expected a file path, got " + node_describe(v)};
    const std::filesystem::path given = v.Scalar();
    return given.is_absolute() ? given : base.empty() ? given : base / given;
  };
  const auto body_read = [&](PileFileBody& body, const char* which, const YAML::Node& v,
                             const YAML::Node& hash) {
    const std::filesystem::path path = path_of(v, which);
    if (hash.IsDefined() && !hash.IsNull()) {
      const std::string h = hash.IsScalar() ? hash.Scalar() : "";
      if (h.size() != 16 || h.find_first_not_of("0123456789abcdef") != std::string::npos)
        throw ValueError{fmt::format("field '{}_xxh3': expected 16 lower-case hex digits, got {}", which,
                                     node_describe(hash))};
      std::error_code ec;
      const auto abs = std::filesystem::absolute(path, ec).lexically_normal();
      body.path = (ec ? path : abs).string();
      body.xxh3 = h;
      return;
    }
    try {
      body = pile_file_inspect(path);
    } catch (const PileFileError& e) {
      throw ValueError{fmt::format("{} file {}", which, e.what())};
    }
  };
  if (n.IsScalar()) {
    if (n.Scalar().empty()) return f;
    body_read(f.target, "target", n, YAML::Node());
    return f;
  }
  if (!n.IsMap())
    throw ValueError{"expected a file path (the target) or a mapping {target: PATH, projectile: PATH}, got " +
                     node_describe(n)};
  const std::vector<std::string> fields = {"target", "projectile", "target_xxh3", "projectile_xxh3"};
  std::set<std::string> seen;
  for (const auto& kv : n) {
    const std::string field = kv.first.IsScalar() ? kv.first.Scalar() : node_describe(kv.first);
    if (!seen.insert(field).second) throw ValueError{"field '" + excerpt(field) + "' given twice"};
    if (std::find(fields.begin(), fields.end(), field) == fields.end()) {
      const std::string near = text_suggest(field, fields);
      throw ValueError{"unknown field '" + excerpt(field) + "'" +
                       (near.empty() ? "" : " (did you mean '" + near + "'?)") +
                       "; fields: target, projectile"};
    }
  }
  for (const char* which : {"target", "projectile"}) {
    const YAML::Node hash = n[std::string(which) + "_xxh3"];
    if (!n[which]) {
      if (hash.IsDefined()) throw ValueError{fmt::format("field '{}_xxh3' without '{}'", which, which)};
      continue;
    }
    body_read(std::string(which) == "target" ? f.target : f.projectile, which, n[which], hash);
  }
  return f;
}

nlohmann::json pile_file_json(const PileFiles& f) {
  if (!f.any()) return nullptr;
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [which, body] : {std::pair{"target", &f.target}, std::pair{"projectile", &f.projectile}})
    if (body->set()) {
      j[which] = body->path;
      j[std::string(which) + "_xxh3"] = body->xxh3;
    }
  return j;
}

std::string pile_file_yaml(const PileFiles& f) {
  if (!f.any()) return "null";
  std::string out;
  for (const auto& [which, body] : {std::pair{"target", &f.target}, std::pair{"projectile", &f.projectile}})
    if (body->set())
      out += fmt::format("{}{}: {}, {}_xxh3: {}", out.empty() ? "" : ", ", which, yaml_quote(body->path),
                         which, body->xxh3);
  return "{" + out + "}";
}

// A body read from a file determines the keys that describe it: the target N_t, R_t_m, density_kgm3 and
// packing_fraction, the projectile N_p. A key not given takes the file's value; one given with another value
// is refused (naming both keys and the file). With both bodies from files, size_dist, pile_collapse_mu_s and
// pile_collapse_law shape nothing and are refused unless at their defaults. Bodies pinned by a hash (n = 0)
// are left as given.
void pile_file_apply(SceneParams& p) {
  const PileFileBody &t = p.pile_file.target, &q = p.pile_file.projectile;
  const auto given = [&](const char* key) { return p.keys_given.count(key) > 0; };
  const auto derive = [&](const char* key, auto& value, auto file_value, const PileFileBody& body,
                          const char* which) {
    if (given(key) && value != file_value)
      throw ValueError{fmt::format(
          "{} = {} is given, but pile_file's {} {} gives {}: a body from a file takes {} from it; remove {}",
          key, value, which, body.path, file_value,
          std::string(which) == "target" ? "N_t, R_t_m, density_kgm3 and packing_fraction" : "N_p", key)};
    value = file_value;
  };
  if (t.n > 0) {
    if (!(t.packing_fraction > 0 && t.packing_fraction <= 0.74))
      throw ValueError{
          fmt::format("pile_file's target {}: its packing fraction {:.4g} (particle volume over the "
                      "bulk sphere's) is outside packing_fraction's range (0, 0.74]",
                      t.path, t.packing_fraction)};
    derive("N_t", p.N_t, t.n, t, "target");
    derive("R_t_m", p.R_t_m, t.bulk_radius_m, t, "target");
    derive("density_kgm3", p.density_kgm3, t.bulk_density_kgm3, t, "target");
    derive("packing_fraction", p.packing_fraction, t.packing_fraction, t, "target");
  }
  if (q.n > 0) derive("N_p", p.N_p, q.n, q, "projectile");
  if (t.set() && q.set()) {
    if (given("size_dist") && !p.size_dist.equal())
      throw ValueError{"size_dist shapes only built bodies, and pile_file gives both: remove size_dist"};
    if (given("pile_collapse_mu_s") && p.pile_collapse_mu_s != kCollapseFriction)
      throw ValueError{
          "pile_collapse_mu_s shapes only built bodies, and pile_file gives both: remove pile_collapse_mu_s"};
    if (given("pile_collapse_law") && p.pile_collapse_law != CollapseLaw::Scene)
      throw ValueError{
          "pile_collapse_law shapes only built bodies, and pile_file gives both: remove pile_collapse_law"};
  }
}

// pile_collapse_law's values, in CollapseLaw's order (the parser's index is the enum's value).
const std::vector<std::string>& collapse_law_names() {
  static const std::vector<std::string> names = {"scene", "study", "coulomb"};
  return names;
}

const std::string& collapse_law_name(CollapseLaw law) {
  return collapse_law_names().at(static_cast<std::size_t>(law));
}

const char* gravity_name(GravityMethod g) {
  switch (g) {
  case GravityMethod::Direct:
    return "direct";
  case GravityMethod::Tree:
    return "tree";
  default:
    return "auto";
  }
}

const Preset* preset_find(const std::string& name) {
  for (const auto& preset : preset_table())
    if (name == preset.name) return &preset;
  return nullptr;
}

std::string preset_list() {
  std::string s;
  for (const auto& preset : preset_table()) s += (s.empty() ? "" : ", ") + std::string(preset.name);
  return s;
}

void preset_apply(SceneParams& p, const std::string& name);

const std::vector<KeyDef>& key_table() {
  using P = SceneParams;
  static const std::vector<KeyDef> table = [] {
    std::vector<KeyDef> t;
    // Collision
    t.push_back(axis(key_real("b", &P::b, closed(-1.0, 1.0))));
    t.push_back(axis(key_real("delta_deg", &P::delta_deg, closed(0.0, 180.0))));
    t.push_back(axis(key_real("P_spin_h", &P::P_spin_h, positive(), /*allow_inf=*/true)));
    t.push_back(axis(key_real("v_imp_mps", &P::v_imp_mps, positive())));
    t.push_back(key_real("start_distance_Rt", &P::start_distance_Rt, {1.0, false, kInf, false}));
    // Bodies
    t.push_back(key_int("N_t", &P::N_t, 1));
    t.push_back({"N_p",
                 [](SceneParams& p, const YAML::Node& n) {
                   const long long v = node_integer(n);
                   if (v != -1 && (v < 1 || v > std::numeric_limits<int>::max()))
                     throw ValueError{fmt::format("must be >= 1 or -1 (N_t / 10), got {}", v)};
                   p.N_p = static_cast<int>(v);
                 },
                 [](const SceneParams& p) { return nlohmann::json(p.N_p); },
                 [](const SceneParams& p) { return std::to_string(p.N_p); }});
    t.push_back(key_real("R_t_m", &P::R_t_m, positive()));
    t.push_back(key_real("density_kgm3", &P::density_kgm3, positive()));
    // Random close packing of equal spheres is ~0.64; above the densest packing (0.7405) no pile exists.
    t.push_back(key_real("packing_fraction", &P::packing_fraction, half_open(0.0, 0.74)));
    // Equal spheres (the default) are how every case ran before the key: left out of their ids.
    t.push_back(
        with({"size_dist", [](SceneParams& p, const YAML::Node& n) { p.size_dist = size_dist_parse(n); },
              [](const SceneParams& p) { return size_dist_json(p.size_dist); },
              [](const SceneParams& p) { return size_dist_yaml(p.size_dist); }},
             KeyIdentity::OmittedAtDefault));
    {
      KeyDef pile_file{"pile_file",
                       [](SceneParams& p, const YAML::Node& n) { p.pile_file = pile_file_parse(n, {}); },
                       [](const SceneParams& p) { return pile_file_json(p.pile_file); },
                       [](const SceneParams& p) { return pile_file_yaml(p.pile_file); }};
      pile_file.set_in = [](SceneParams& p, const YAML::Node& n, const std::filesystem::path& base) {
        p.pile_file = pile_file_parse(n, base);
      };
      t.push_back(with(pile_file, KeyIdentity::PileFile));
    }
    t.push_back(axis({"seed", [](SceneParams& p, const YAML::Node& n) { p.seed = node_unsigned(n); },
                      [](const SceneParams& p) { return nlohmann::json(p.seed); },
                      [](const SceneParams& p) { return std::to_string(p.seed); }}));
    // 0 (the pile as built) is how every case ran before replicas existed.
    t.push_back(axis(with(key_int("replica", &P::replica, 0), KeyIdentity::OmittedAtDefault)));
    // Material
    t.push_back(key_real("eps_n", &P::eps_n, half_open(0.0, 1.0)));
    t.push_back(key_real("eps_t", &P::eps_t, half_open(0.0, 1.0)));
    t.push_back(key_real("mu_s", &P::mu_s, non_negative()));
    t.push_back(key_real("mu_r", &P::mu_r, non_negative()));
    t.push_back(key_real("mu_t", &P::mu_t, non_negative()));
    t.push_back(key_real("beta", &P::beta, half_open(0.0, 1.0)));
    t.push_back(key_real("kt_over_kn", &P::kt_over_kn, closed(0.0, 1.0)));
    t.push_back(key_optional_real("k_n", &P::k_n, positive()));
    t.push_back(key_optional_real("v_max_mps", &P::v_max_mps, positive()));
    t.push_back(with(key_real("slip_reset_b", &P::slip_reset_b, closed(0.0, 1.0)), KeyIdentity::ContactLaw));
    t.push_back(with(key_bool("normal_clamp", &P::normal_clamp), KeyIdentity::ContactLaw));
    t.push_back(with(key_bool("spring_rotation", &P::spring_rotation), KeyIdentity::ContactLaw));
    // Overlaps of 50% of r are a failed run (METHOD 2): the design overlap must stay well below.
    t.push_back(key_real("x_max_frac", &P::x_max_frac, {0.0, false, 0.5, false}));
    t.push_back(key_real("steps_per_contact", &P::steps_per_contact, positive()));
    t.push_back(key_optional_real("dt_s", &P::dt_s, positive()));
    // Gravity
    t.push_back({"gravity",
                 [](SceneParams& p, const YAML::Node& n) {
                   const std::string s = n.IsScalar() ? text_lower(n.Scalar()) : "";
                   if (s == "auto")
                     p.gravity = GravityMethod::Auto;
                   else if (s == "direct")
                     p.gravity = GravityMethod::Direct;
                   else if (s == "tree")
                     p.gravity = GravityMethod::Tree;
                   else
                     throw ValueError{"expected one of auto, direct, tree, got " + node_describe(n)};
                 },
                 [](const SceneParams& p) { return nlohmann::json(gravity_name(p.gravity)); },
                 [](const SceneParams& p) { return std::string(gravity_name(p.gravity)); }});
    // -1 (the cost model) is hashed as the 2000 it replaced: it chooses differently from 2000 only between
    // the dispatched target's crossover and 2000 particles.
    t.push_back(with({"gravity_direct_below",
                      [](SceneParams& p, const YAML::Node& n) {
                        const long long v = node_integer(n);
                        if (v != -1 && (v < 0 || v > std::numeric_limits<int>::max()))
                          throw ValueError{fmt::format("must be >= 0 or -1 (the cost model), got {}", v)};
                        p.gravity_direct_below = static_cast<int>(v);
                      },
                      [](const SceneParams& p) { return nlohmann::json(p.gravity_direct_below); },
                      [](const SceneParams& p) { return std::to_string(p.gravity_direct_below); }},
                     KeyIdentity::LegacyDefault, 2000));
    t.push_back(key_real("theta", &P::theta, half_open(0.0, 1.5)));
    t.push_back(key_int("gravity_every", &P::gravity_every, 1));
    // Neighbour search
    t.push_back(key_real("skin_frac", &P::skin_frac, non_negative()));
    // Far-flung debris
    // 0 retires nothing: the code before the key, and the default until 2026-12-23 (so 0 is left out of ids
    // and the default 3 is hashed: cases from before keep their ids, new defaults are new cases).
    t.push_back(with(key_real("retire_beyond_Rt", &P::retire_beyond_Rt, non_negative()),
                     KeyIdentity::OmittedAtDefault, 0.0));
    // Pile preparation and spin set-up
    t.push_back(with(key_real("pile_collapse_mu_s", &P::pile_collapse_mu_s, non_negative()),
                     KeyIdentity::OmittedAtDefault)); // the builder's friction before the key
    // scene (the run's law) is what the builder did before the key, so it is left out of ids.
    t.push_back(
        with({"pile_collapse_law",
              [](SceneParams& p, const YAML::Node& n) {
                const std::string s = n.IsScalar() ? text_lower(n.Scalar()) : "";
                const auto& names = collapse_law_names();
                const auto it = std::find(names.begin(), names.end(), s);
                if (it == names.end()) {
                  const std::string near = n.IsScalar() ? text_suggest(s, names) : "";
                  throw ValueError{
                      fmt::format("expected one of {}, got {}", fmt::join(names, ", "), node_describe(n)) +
                      (near.empty() ? "" : " (did you mean '" + near + "'?)")};
                }
                p.pile_collapse_law = static_cast<CollapseLaw>(it - names.begin());
              },
              [](const SceneParams& p) { return nlohmann::json(collapse_law_name(p.pile_collapse_law)); },
              [](const SceneParams& p) { return collapse_law_name(p.pile_collapse_law); }},
             KeyIdentity::OmittedAtDefault));
    t.push_back(
        with(key_real("spin_relax_tdyn", &P::spin_relax_tdyn, non_negative()), KeyIdentity::SpinRelax));
    t.push_back(with(key_real("spin_relax_round_tdyn", &P::spin_relax_round_tdyn, positive()),
                     KeyIdentity::SpinRelax));
    // Stop rule
    t.push_back(key_real("t_end_tdyn", &P::t_end_tdyn, positive()));
    t.push_back(with(key_bool("expect_contact", &P::expect_contact), KeyIdentity::NotPhysics));
    t.push_back(key_bool("early_stop", &P::early_stop));
    t.push_back(key_real("early_stop_tol", &P::early_stop_tol, positive()));
    t.push_back(key_real("early_stop_check_tdyn", &P::early_stop_check_tdyn, positive()));
    t.push_back(with(key_real("outcome_every_tdyn", &P::outcome_every_tdyn, non_negative()),
                     KeyIdentity::NotPhysics));
    // Output
    t.push_back(with(key_int("snapshot_every", &P::snapshot_every, 0), KeyIdentity::NotPhysics));
    t.push_back(with(key_int("snapshot_frames", &P::snapshot_frames, 0), KeyIdentity::NotPhysics));
    t.push_back(with(key_string("pile_cache", &P::pile_cache), KeyIdentity::NotPhysics));
    // The preset's name only: its knobs are keys of their own.
    t.push_back(with({"preset",
                      [](SceneParams& p, const YAML::Node& n) {
                        const std::string name = node_string(n);
                        if (!name.empty()) preset_apply(p, name);
                        p.preset = name;
                      },
                      [](const SceneParams& p) { return nlohmann::json(p.preset); },
                      [](const SceneParams& p) { return yaml_quote(p.preset); }},
                     KeyIdentity::NotPhysics));
    for (auto& def : t) def.identity.default_value = def.to_json(SceneParams{});
    return t;
  }();
  return table;
}

const KeyDef* key_find(const std::string& name) {
  for (const auto& k : key_table())
    if (k.name == name) return &k;
  return nullptr;
}

void preset_apply(SceneParams& p, const std::string& name) {
  const Preset* preset = preset_find(name);
  if (!preset) throw ValueError{"unknown preset '" + name + "' (valid: " + preset_list() + ")"};
  for (const auto& [key, value] : preset->knobs) key_find(key)->set(p, YAML::Load(value));
}

// The closest key, if close enough to be a plausible typo (text_suggest).
std::string key_suggest(const std::string& key) {
  return text_suggest(key, scene_keys());
}

ConfigError key_unknown(const std::string& where, const std::string& key) {
  const std::string suggestion = key_suggest(key);
  return ConfigError(where + ": unknown key '" + excerpt(key) + "'" +
                     (suggestion.empty() ? "" : " (did you mean '" + suggestion + "'?)"));
}

} // namespace

// yaml-cpp recurses once per level of flow nesting ([[[...]]]) and reports a deep one as "bad file": the
// depth is checked first, so that the message says what is wrong. No scene or campaign needs more than 3
// levels.
constexpr int kMaxFlowDepth = 64;

// `where` is a file (its line is added) or, with in_file false, an option and key.
void flow_depth_check(const std::string& text, const std::string& where, bool in_file) {
  int depth = 0, line = 1;
  char quote = 0;
  bool comment = false;
  std::size_t line_start = 0;
  std::vector<std::size_t> indents; // the indentations of the open block levels
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      comment = false;
      line_start = i + 1;
      continue;
    }
    // Block nesting is by indentation (and "- " items): the open levels are the stack of indentations
    // deeper than the last; past kMaxFlowDepth, refused alike (yaml-cpp says "bad file" there too).
    // Blank and comment lines do not count.
    if (i == line_start && !quote && depth == 0) {
      std::size_t j = i;
      while (j < text.size() && text[j] == ' ') ++j;
      const std::size_t indent = j - i;
      int items = 0; // "- - - x": each dash opens a level
      while (j + 1 < text.size() && text[j] == '-' && (text[j + 1] == ' ' || text[j + 1] == '\n')) {
        ++items;
        j += 2;
        while (j < text.size() && text[j] == ' ') ++j;
      }
      if (items > 0 || (j < text.size() && text[j] != '\n' && text[j] != '#')) {
        while (!indents.empty() && indents.back() >= indent) indents.pop_back();
        indents.push_back(indent);
        if (static_cast<int>(indents.size()) + items > kMaxFlowDepth)
          throw ConfigError(fmt::format("{}{}: nesting deeper than {} levels (by indentation)", where,
                                        in_file ? fmt::format(":{}", line) : "", kMaxFlowDepth));
      }
    }
    if (comment) continue;
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'')
      quote = c;
    else if (c == '#' && (i == 0 || std::isspace(static_cast<unsigned char>(text[i - 1]))))
      comment = true;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxFlowDepth)
        throw ConfigError(fmt::format("{}{}: nesting deeper than {} levels of [ and {{", where,
                                      in_file ? fmt::format(":{}", line) : "", kMaxFlowDepth));
    } else if (c == ']' || c == '}')
      depth = std::max(0, depth - 1);
  }
}

YAML::Node yaml_load_one(const std::string& text, const std::string& source) {
  flow_depth_check(text, source, true);
  std::vector<YAML::Node> docs;
  try {
    docs = YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(fmt::format("{}:{}: YAML syntax error: {}", source, e.mark.line + 1, e.msg));
  }
  // yaml-cpp's Load would silently take the first of several documents and drop the rest.
  if (docs.size() > 1)
    throw ConfigError(fmt::format("{}:{}: a second YAML document ('---'): a file holds one document only",
                                  source, docs[1].Mark().line + 1));
  return docs.empty() ? YAML::Node() : docs[0];
}

namespace {

// One key=value to apply, with its place for messages.
struct Entry {
  std::string key;
  YAML::Node value;
  std::string where;
  std::filesystem::path base = {}; // relative file paths start here ("" = the working directory)
};

std::string mark_where(const std::string& source, const YAML::Mark& mark) {
  return mark.line >= 0 ? source + ":" + std::to_string(mark.line + 1) : source;
}

std::vector<Entry> entries_from_map(const YAML::Node& map, const std::string& source) {
  std::vector<Entry> entries;
  if (!map.IsDefined() || map.IsNull()) return entries; // an empty file is the defaults
  if (!map.IsMap())
    throw ConfigError(mark_where(source, map.Mark()) +
                      ": the top level must be a mapping of scene keys, got " + node_describe(map));
  std::map<std::string, int> first_line;
  for (const auto& kv : map) {
    const std::string where = mark_where(source, kv.first.Mark());
    if (!kv.first.IsScalar())
      throw ConfigError(where + ": keys must be plain names, got " + node_describe(kv.first));
    const std::string key = kv.first.Scalar();
    if (!key_find(key)) throw key_unknown(where, key);
    const auto [it, inserted] = first_line.emplace(key, kv.first.Mark().line + 1);
    if (!inserted)
      throw ConfigError(where + ": key '" + key + "' given twice (first on line " +
                        std::to_string(it->second) + ")");
    entries.push_back({key, kv.second, where, std::filesystem::path(source).parent_path()});
  }
  return entries;
}

std::vector<Entry> entries_from_overrides(const std::vector<std::string>& overrides) {
  std::vector<Entry> entries;
  for (const auto& o : overrides) {
    const std::string where = "--set " + excerpt(o);
    const auto eq = o.find('=');
    if (eq == std::string::npos) throw ConfigError(where + ": expected key=value");
    std::string key = o.substr(0, eq);
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    if (key.empty()) throw ConfigError(where + ": expected key=value, the key is empty");
    if (!key_find(key)) throw key_unknown(where, key);
    YAML::Node value;
    flow_depth_check(o.substr(eq + 1), where + ": key '" + key + "'", false);
    try {
      const auto docs = YAML::LoadAll(o.substr(eq + 1));
      // A second document (`b=0.5\n---\nb: 1`) would be dropped unseen.
      if (docs.size() > 1)
        throw ConfigError(where + ": key '" + key + "': the value holds " + std::to_string(docs.size()) +
                          " YAML documents; give one value");
      if (!docs.empty()) value = docs[0];
    } catch (const YAML::Exception& e) {
      throw ConfigError(where + ": key '" + key + "': YAML syntax error: " + e.msg);
    }
    entries.push_back({key, value, where});
  }
  return entries;
}

// The preset (the last one named) first, then every other key in order.
void entries_apply(SceneParams& p, const std::vector<Entry>& entries) {
  const Entry* preset = nullptr;
  for (const auto& e : entries)
    if (e.key == "preset") preset = &e;
  if (preset) scene_set(p, preset->key, preset->value, preset->where);
  for (const auto& e : entries)
    if (e.key != "preset") scene_set(p, e.key, e.value, e.where, e.base);
}

} // namespace

const std::vector<std::string>& scene_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const auto& def : key_table()) k.push_back(def.name);
    return k;
  }();
  return keys;
}

bool scene_key_takes_mapping(const std::string& key) {
  return key == "size_dist" || key == "pile_file";
}

const KeyIdentityInfo* scene_key_identity(const std::string& key) {
  const KeyDef* def = key_find(key);
  return def ? &def->identity : nullptr;
}

const std::vector<std::string>& scene_preset_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& preset : preset_table()) n.push_back(preset.name);
    return n;
  }();
  return names;
}

void scene_set(SceneParams& p, const std::string& key, const YAML::Node& value, const std::string& where,
               const std::filesystem::path& base) {
  const KeyDef* def = key_find(key);
  if (!def) throw key_unknown(where, key);
  // An explicit YAML tag (!!float 50, !!str 0) would decide the type over the key's own rule: refused. Plain
  // scalars carry "?", quoted ones "!".
  if (const std::string& tag = value.Tag(); !tag.empty() && tag != "?" && tag != "!")
    throw ConfigError(where + ": key '" + key + "': YAML tags are not accepted (" + tag.substr(0, 64) +
                      "): write the value plainly");
  try {
    if (def->set_in)
      def->set_in(p, value, base);
    else
      def->set(p, value);
    if (key != "pile_file" && key != "preset") p.keys_given.insert(key);
    if (p.pile_file.any()) pile_file_apply(p);
  } catch (const ValueError& e) {
    throw ConfigError(where + ": key '" + key + "': " + e.reason);
  }
}

void scene_apply(SceneParams& p, const YAML::Node& map, const std::string& source) {
  entries_apply(p, entries_from_map(map, source));
}

void scene_apply_overrides(SceneParams& p, const std::vector<std::string>& overrides) {
  entries_apply(p, entries_from_overrides(overrides));
}

SceneParams scene_load(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError(path + ": cannot read scene file: is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot read scene file: " + std::strerror(errno));
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node root = yaml_load_one(text.str(), path);
  std::vector<Entry> entries = entries_from_map(root, path);
  std::vector<Entry> more = entries_from_overrides(overrides);
  entries.insert(entries.end(), more.begin(), more.end());
  SceneParams p;
  entries_apply(p, entries);
  scene_validate(p);
  return p;
}

nlohmann::json scene_to_json(const SceneParams& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& def : key_table()) j[def.name] = def.to_json(p);
  return j;
}

SceneParams scene_from_result(const nlohmann::json& result, const std::string& source) {
  nlohmann::json scene = result.at("scene");
  scene_json_upgrade(scene, result.value("physics_version", kPhysicsVersion));
  return scene_from_json(scene, source);
}

namespace {

// A scene value from JSON as YAML would give it: scalars, and mappings of scalars (size_dist).
YAML::Node json_to_node(const nlohmann::json& value) {
  YAML::Node n;
  if (value.is_null())
    n = YAML::Node(YAML::NodeType::Null);
  else if (value.is_boolean())
    n = YAML::Node(value.get<bool>() ? "true" : "false");
  else if (value.is_number_unsigned())
    n = YAML::Node(std::to_string(value.get<std::uint64_t>()));
  else if (value.is_number_integer())
    n = YAML::Node(std::to_string(value.get<std::int64_t>()));
  else if (value.is_number_float())
    n = YAML::Node(number_shortest(value.get<double>()));
  else if (value.is_string()) {
    const std::string s = value.get<std::string>();
    n = YAML::Node(s);
    // Only "inf" may stand for a number; every other string stays a string (like a quoted YAML scalar).
    if (s != "inf" && s != "-inf") n.SetTag("!");
  } else if (value.is_object()) {
    n = YAML::Node(YAML::NodeType::Map);
    for (const auto& [k, v] : value.items()) {
      if (v.is_object() || v.is_array())
        throw ValueError{"expected a mapping of scalars, got " + value.dump()};
      n[k] = json_to_node(v);
    }
  } else
    throw ValueError{"expected a scalar, got " + value.dump()};
  return n;
}

} // namespace

SceneParams scene_from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw ConfigError(source + ": expected a JSON object of scene keys");
  std::vector<Entry> entries;
  for (const auto& [key, value] : j.items()) {
    YAML::Node n;
    try {
      n = json_to_node(value);
    } catch (const ValueError& e) {
      throw ConfigError(source + ": key '" + key + "': " + e.reason);
    }
    if (!key_find(key)) throw key_unknown(source, key);
    entries.push_back({key, n, source});
  }
  SceneParams p;
  entries_apply(p, entries);
  return p;
}

std::string scene_to_yaml(const SceneParams& p) {
  std::string out = "# rubble scene, every key resolved (schema: docs/scene.md)\n";
  for (const auto& def : key_table()) out += def.name + ": " + def.to_yaml(p) + "\n";
  return out;
}

} // namespace rubble
