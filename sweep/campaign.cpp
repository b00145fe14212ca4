#include "sweep/campaign.hpp"

#include "solver/scene/replica.hpp"
#include "sweep/search.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fmt/format.h>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <xxhash.h>
#include <yaml-cpp/yaml.h>

namespace rubble::sweep {
namespace {

const std::set<std::string> kTopKeys{"name", "description", "defaults", "grid", "set"};

std::string where(const std::string& source, const YAML::Node& node) {
  return fmt::format("{}:{}", source, node.Mark().line + 1);
}

YAML::Node yaml_parse(const std::string& text, const std::string& source) {
  return yaml_load_one(text, source);
}

// The values of one grid key: a scalar or a non-empty list of scalars, each checked by scene_set (a key
// that takes mappings, size_dist, also a mapping or a list of them).
std::vector<YAML::Node> grid_values(const std::string& key, const YAML::Node& node,
                                    const std::string& source) {
  std::vector<YAML::Node> values;
  const bool mappings = scene_key_takes_mapping(key);
  if (node.IsScalar() || (mappings && node.IsMap()))
    values.push_back(node);
  else if (node.IsSequence()) {
    if (node.size() == 0)
      throw ConfigError(fmt::format("{}: key '{}': empty list", where(source, node), key));
    for (const auto& v : node) values.push_back(v);
  } else {
    throw ConfigError(
        fmt::format("{}: key '{}': expected a value or a list of values", where(source, node), key));
  }
  for (const auto& v : values) {
    if (!v.IsScalar() && !(mappings && v.IsMap()))
      throw ConfigError(fmt::format("{}: key '{}': list items must be plain values", where(source, v), key));
    SceneParams probe;
    // type and range check, message names file:line:key; a file a value names (pile_file) is read
    scene_set(probe, key, v, where(source, v), std::filesystem::path(source).parent_path());
  }
  return values;
}

void key_check(const std::string& key, const YAML::Node& key_node, const std::string& source) {
  const auto& keys = scene_keys();
  if (std::find(keys.begin(), keys.end(), key) == keys.end())
    throw ConfigError(
        fmt::format("{}: unknown scene key '{}' in grid (see docs/scene.md)", where(source, key_node), key));
}

// Campaign-level keys allowed in `defaults` and grid blocks besides the scene keys.
const std::set<std::string> kReplicaKeys{"replicas", "replica_mode"};

void replica_key_apply(ReplicaSpec& r, const std::string& key, const YAML::Node& v,
                       const std::string& source) {
  if (!v.IsScalar())
    throw ConfigError(fmt::format("{}: key '{}': expected a single value", where(source, v), key));
  if (key == "replicas") {
    int n = 0;
    try {
      n = v.as<int>();
    } catch (const YAML::Exception&) {
      throw ConfigError(fmt::format("{}: key 'replicas': expected an integer >= 1, got '{}'",
                                    where(source, v), v.Scalar()));
    }
    if (n < 1 || n > 10000)
      throw ConfigError(
          fmt::format("{}: key 'replicas': must be in [1, 10000], got {}", where(source, v), n));
    r.count = n;
  } else {
    const auto mode = v.Scalar();
    if (mode != "rotation" && mode != "pile")
      throw ConfigError(
          fmt::format("{}: key 'replica_mode': expected rotation or pile, got '{}'", where(source, v), mode));
    r.new_piles = mode == "pile";
  }
}

double search_number(const YAML::Node& n, const std::string& key, const std::string& source) {
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    throw ConfigError(fmt::format("{}: key 'search.{}': expected a number", where(source, n), key));
  }
}

SearchSpec search_parse(const YAML::Node& node, const std::string& source) {
  if (!node.IsMap())
    throw ConfigError(
        fmt::format("{}: key 'search': expected a mapping {{target, v_imp_mps: [lo, hi], rel_tol, max_runs}}",
                    where(source, node)));
  SearchSpec s;
  bool range = false;
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    const auto& v = kv.second;
    if (key == "target") {
      s.target = search_number(v, key, source);
      if (!(s.target > 0 && s.target < 1))
        throw ConfigError(fmt::format("{}: key 'search.target': must be in (0, 1)", where(source, v)));
    } else if (key == "v_imp_mps") {
      if (!v.IsSequence() || v.size() != 2)
        throw ConfigError(fmt::format("{}: key 'search.v_imp_mps': expected [lo, hi]", where(source, v)));
      s.v_lo_mps = search_number(v[0], key, source);
      s.v_hi_mps = search_number(v[1], key, source);
      if (!(s.v_lo_mps > 0 && s.v_hi_mps > s.v_lo_mps && std::isfinite(s.v_hi_mps)))
        throw ConfigError(fmt::format("{}: key 'search.v_imp_mps': need 0 < lo < hi, got [{}, {}]",
                                      where(source, v), s.v_lo_mps, s.v_hi_mps));
      range = true;
    } else if (key == "rel_tol") {
      s.rel_tol = search_number(v, key, source);
      if (!(s.rel_tol > 0 && s.rel_tol < 1))
        throw ConfigError(fmt::format("{}: key 'search.rel_tol': must be in (0, 1)", where(source, v)));
    } else if (key == "max_runs") {
      const double m = search_number(v, key, source);
      if (!(m >= 2 && m <= 100000 && m == std::floor(m)))
        throw ConfigError(fmt::format("{}: key 'search.max_runs': an integer >= 2", where(source, v)));
      s.max_runs = static_cast<int>(m);
    } else {
      throw ConfigError(
          fmt::format("{}: unknown key 'search.{}' (allowed: target, v_imp_mps, rel_tol, max_runs)",
                      where(source, kv.first), key));
    }
  }
  if (!range)
    throw ConfigError(fmt::format("{}: key 'search.v_imp_mps': required ([lo, hi])", where(source, node)));
  return s;
}

std::string group_label(const SceneParams& p) {
  return fmt::format("b={:g} delta={:g} P={}", p.b, p.delta_deg,
                     std::isinf(p.P_spin_h) ? std::string("inf") : fmt::format("{:g}h", p.P_spin_h));
}

} // namespace

SceneParams replica_params(const SceneParams& point, int k, const ReplicaSpec& spec) {
  SceneParams p = point;
  if (k <= 0) return p;
  p.replica = k;
  // A new pile: a seed far from the base's neighbours (seeds 1, 2, 3 are a user's natural choice).
  // Below 2^53: JSON readers that hold numbers as doubles (python, the results table) keep it exact.
  if (spec.new_piles)
    p.seed = splitmix64(point.seed ^ (0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(k))) >> 11;
  return p;
}

nlohmann::json Case::scene() const {
  return scene_to_json(params);
}

Case case_make(const SceneParams& params, const std::string& origin) {
  Case k;
  k.params = params;
  k.id = case_id_compute(k.scene());
  k.cost = case_cost(params);
  k.origin = origin;
  return k;
}

std::string case_id_compute(const nlohmann::json& scene) {
  return scene_case_id(scene);
}

double case_cost(const SceneParams& p) {
  const SceneEstimate e = scene_estimate(p); // the solver's step rule (solver/scene/scene_physics.hpp)
  return e.particles * e.steps + e.relax_particle_steps;
}

std::string case_yaml(const Case& c) {
  return scene_to_yaml(c.params);
}

Campaign campaign_parse(const std::string& text, const std::string& source, const CampaignLimits& limits,
                        const std::vector<std::string>& extra_set) {
  Campaign c;
  c.source = source;
  c.text = text;
  const YAML::Node root = yaml_parse(text, source);
  if (!root.IsMap())
    throw ConfigError(fmt::format("{}:1: a campaign file is a mapping (name, grid, ...)", source));
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>();
    if (!kTopKeys.count(key))
      throw ConfigError(fmt::format("{}: unknown key '{}' (allowed: name, description, defaults, grid, set)",
                                    where(source, kv.first), key));
  }
  if (!root["name"] || !root["name"].IsScalar() || root["name"].Scalar().empty())
    throw ConfigError(fmt::format("{}:1: key 'name': required (a non-empty string)", source));
  c.name = root["name"].Scalar();
  if (root["description"]) c.description = root["description"].as<std::string>("");

  SceneParams base;
  ReplicaSpec base_replicas;
  std::string replica_where; // where `defaults`, `set` or --set sets the scene key `replica`, if one does
  if (const auto defaults = root["defaults"]) {
    if (!defaults.IsMap())
      throw ConfigError(fmt::format("{}: key 'defaults': expected a mapping", where(source, defaults)));
    YAML::Node scene_keys_only(YAML::NodeType::Map);
    for (const auto& kv : defaults) {
      const auto key = kv.first.as<std::string>();
      if (kReplicaKeys.count(key))
        replica_key_apply(base_replicas, key, kv.second, source);
      else
        scene_keys_only.force_insert(kv.first, kv.second);
      if (key == "replica") replica_where = where(source, kv.first);
    }
    scene_apply(base, scene_keys_only, source);
  }
  c.defaults = base;

  // `set`: key=value applied to every case after the file's own keys (what `rubble run --set` adds).
  std::vector<std::string> set_list;
  if (const auto set = root["set"]) {
    if (!set.IsSequence())
      throw ConfigError(fmt::format("{}: key 'set': expected a list of key=value", where(source, set)));
    for (const auto& item : set) {
      if (!item.IsScalar())
        throw ConfigError(fmt::format("{}: key 'set': each item is one key=value", where(source, item)));
      set_list.push_back(item.Scalar());
    }
    try {
      SceneParams probe = base;
      scene_apply_overrides(probe, set_list);
    } catch (const ConfigError& e) {
      throw ConfigError(fmt::format("{}: key 'set': {}", where(source, set), e.what()));
    }
  }
  if (!extra_set.empty()) {
    SceneParams probe = base;
    scene_apply_overrides(probe, extra_set); // errors name the --set item
    set_list.insert(set_list.end(), extra_set.begin(), extra_set.end());
  }
  // Where a `set:` item or a --set gives the scene key `replica` (checked against `replicas` below, as the
  // key in a block or in `defaults` is).
  const auto sets_replica = [](const std::string& item) {
    std::string key = item.substr(0, item.find('='));
    key.erase(0, key.find_first_not_of(" \t"));
    key.erase(key.find_last_not_of(" \t") + 1);
    return key == "replica";
  };
  if (replica_where.empty() && root["set"])
    for (const auto& item : root["set"])
      if (sets_replica(item.Scalar()))
        replica_where = fmt::format("{}: key 'set' item '{}'", where(source, item), item.Scalar());
  for (const auto& o : extra_set)
    if (replica_where.empty() && sets_replica(o)) replica_where = "--set " + o;
  const bool set_speed = std::any_of(set_list.begin(), set_list.end(), [](const std::string& o) {
    return o.substr(0, o.find('=')).find("v_imp_mps") != std::string::npos;
  });

  const auto grid = root["grid"];
  if (!grid) throw ConfigError(fmt::format("{}:1: key 'grid': required (a list of blocks)", source));
  if (!grid.IsSequence())
    throw ConfigError(fmt::format("{}: key 'grid': expected a list of blocks", where(source, grid)));
  if (grid.size() == 0)
    throw ConfigError(fmt::format("{}: key 'grid': empty grid (no cases)", where(source, grid)));

  std::set<std::string> seen;
  double grid_count = 0; // as a double: a product of list sizes may not fit an integer
  for (const auto& block : grid) {
    const std::string origin = where(source, block);
    if (!block.IsMap() || block.size() == 0)
      throw ConfigError(
          fmt::format("{}: key 'grid': each block is a non-empty mapping of scene keys", origin));
    std::vector<std::string> keys;
    std::vector<std::vector<YAML::Node>> values;
    ReplicaSpec replicas = base_replicas;
    std::optional<SearchSpec> search;
    for (const auto& kv : block) {
      const auto key = kv.first.as<std::string>();
      if (kReplicaKeys.count(key)) {
        replica_key_apply(replicas, key, kv.second, source);
        continue;
      }
      if (key == "search") {
        search = search_parse(kv.second, source);
        continue;
      }
      key_check(key, kv.first, source);
      keys.push_back(key);
      values.push_back(grid_values(key, kv.second, source));
    }
    // `replicas` gives each case its replica index: a `replica` beside it would be overwritten unseen.
    if (replicas.count >= 2) {
      const auto at = std::find(keys.begin(), keys.end(), "replica");
      const std::string set_at = at != keys.end() ? origin : replica_where;
      if (!set_at.empty())
        throw ConfigError(
            fmt::format("{}: key 'replica' beside 'replicas: {}' (block {}): replicas sets each "
                        "case's replica, 0 to {}; give one of them",
                        set_at, replicas.count, origin, replicas.count - 1));
    }
    const bool has_speed = std::find(keys.begin(), keys.end(), "v_imp_mps") != keys.end() || set_speed;
    if (search && has_speed)
      throw ConfigError(fmt::format("{}: a block with 'search' proposes its own speeds: remove 'v_imp_mps' "
                                    "(from the block or from set / --set)",
                                    origin));
    if (search && search->max_runs < 2 * replicas.count)
      throw ConfigError(fmt::format("{}: key 'search.max_runs' ({}) must allow two speeds of {} replicas",
                                    origin, search->max_runs, replicas.count));
    double block_count = 1;
    for (const auto& v : values) block_count *= static_cast<double>(v.size());
    grid_count += block_count;
    if (grid_count > limits.max_cases)
      throw ConfigError(
          fmt::format("{}: key 'grid': the grid expands to at least {:.6g} cases, above the limit "
                      "of {:.6g} (rubble run --max-cases)",
                      origin, grid_count, limits.max_cases));
    // Cartesian product, odometer order: the last key varies fastest.
    std::vector<std::size_t> index(keys.size(), 0);
    while (true) {
      Case k;
      k.params = base;
      for (std::size_t i = 0; i < keys.size(); ++i)
        scene_set(k.params, keys[i], values[i][index[i]], where(source, values[i][index[i]]),
                  std::filesystem::path(source).parent_path());
      scene_apply_overrides(k.params, set_list);
      // A search block never runs the default speed: it is checked at its range's lower end.
      if (search) k.params.v_imp_mps = search->v_lo_mps;
      try {
        scene_validate(k.params);
        scene_limits_check(k.params, limits.resources);
      } catch (const ConfigError& e) {
        if (search)
          throw ConfigError(fmt::format("{}: key 'search.v_imp_mps': the range's lower end {} m/s gives an "
                                        "invalid scene: {}",
                                        origin, search->v_lo_mps, e.what()));
        throw ConfigError(fmt::format("{}: grid block gives an invalid scene: {}", origin, e.what()));
      }
      if (search) {
        // A search fits where M_LR/M_tot crosses its target: a run that ends before the bodies touch has no
        // outcome to fit, so the check that refuses such speeds must stay on.
        if (!k.params.expect_contact)
          throw ConfigError(
              fmt::format("{}: a block with 'search' needs expect_contact: true (a search speed "
                          "whose run ends before first contact is no collision to fit)",
                          origin));
        // The slowest speed of the range touches last: if it reaches contact in time, every speed does, so
        // the search never proposes a run that ends before the bodies touch.
        SceneParams slowest = k.params;
        slowest.v_imp_mps = search->v_lo_mps;
        try {
          scene_validate(slowest);
        } catch (const ConfigError& e) {
          throw ConfigError(fmt::format("{}: key 'search.v_imp_mps': the range's lower end {} m/s gives an "
                                        "invalid scene: {}",
                                        origin, search->v_lo_mps, e.what()));
        }
        // Below the escape speed (which scene_validate leaves to the solver's built piles) or too slow to
        // touch before t_end: refused here, and the walk below the range stops at this floor.
        std::string why;
        SearchSpec spec = *search;
        spec.v_floor_mps = scene_slowest_speed(slowest, &why);
        // The walk's margin applies to the range too: built piles' radii can undercut the nominal floor.
        const double floor = std::ceil(spec.v_floor_mps * kFloorMargin * 1000) / 1000;
        if (search->v_lo_mps < floor)
          throw ConfigError(fmt::format(
              "{}: key 'search.v_imp_mps': the range's lower end {} m/s is below {} m/s: the "
              "slowest speed at which this scene collides in time is {} m/s ({}), plus 3% for the "
              "built piles' radii; start the range at {} m/s or above",
              origin, search->v_lo_mps, floor, spec.v_floor_mps, why, floor));
        SearchGroup g{k.params, replicas, spec, origin, group_label(k.params)};
        // Other keys the block varies (N_t of a ladder, ...) tell its groups apart in `rubble status`.
        for (std::size_t i = 0; i < keys.size(); ++i)
          if (values[i].size() > 1 && keys[i] != "b" && keys[i] != "delta_deg" && keys[i] != "P_spin_h")
            g.label += fmt::format(" {}={}", keys[i], values[i][index[i]].Scalar());
        g.base.v_imp_mps = search->v_lo_mps; // placeholder: each case sets its speed
        const bool known = std::any_of(c.searches.begin(), c.searches.end(), [&](const SearchGroup& o) {
          return scene_canonical(scene_to_json(o.base)) == scene_canonical(scene_to_json(g.base));
        });
        if (!known) c.searches.push_back(std::move(g));
      } else {
        for (int r = 0; r < replicas.count; ++r) {
          Case kr = case_make(replica_params(k.params, r, replicas), origin);
          if (seen.insert(kr.id).second) c.cases.push_back(std::move(kr));
        }
      }
      std::size_t i = keys.size();
      while (i > 0 && ++index[i - 1] == values[i - 1].size()) index[--i] = 0;
      if (i == 0) break;
    }
  }
  return c;
}

Campaign campaign_load(const std::filesystem::path& path, const CampaignLimits& limits,
                       const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError(fmt::format("{}: cannot read the campaign file", path.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  return campaign_with_overrides(ss.str(), path.string(), limits, overrides);
}

Campaign campaign_with_overrides(const std::string& text, const std::string& source,
                                 const CampaignLimits& limits, const std::vector<std::string>& overrides) {
  Campaign c = campaign_parse(text, source, limits, overrides);
  if (overrides.empty()) return c;
  // The variant is a campaign of its own (so the file's campaign keeps its cases), named after what it sets,
  // and stored as the file re-emitted with that name and the overrides in its `set` key (comments dropped):
  // re-parsing the stored text gives the same cases.
  YAML::Node root = yaml_parse(text, source);
  YAML::Node set(YAML::NodeType::Sequence);
  if (root["set"])
    for (const auto& item : root["set"]) set.push_back(item.Scalar());
  std::string suffix;
  for (const auto& o : overrides) {
    set.push_back(o);
    suffix += (suffix.empty() ? "" : ",") + o;
  }
  c.name += "@" + suffix;
  root["name"] = c.name;
  root["set"] = set;
  YAML::Emitter out;
  out << root;
  c.text = std::string(out.c_str()) + "\n";
  return c;
}

} // namespace rubble::sweep
