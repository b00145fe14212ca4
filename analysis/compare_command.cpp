// `rubble compare` as a function: choose each side's runs from its database, check that each side is one
// setting, compare them (analysis/compare.hpp), write the reports and the figure.
#include "analysis/commands.hpp"
#include "analysis/compare.hpp"
#include "analysis/figures.hpp"
#include "solver/io/atomic_file.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/scene/scene_values.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <map>
#include <set>
#include <stdexcept>
#include <yaml-cpp/yaml.h>

namespace rubble::analysis {
namespace fs = std::filesystem;
using rubble::scene_value::excerpt;

namespace {

// A usage error: reported with exit_bad_input.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// "KEY=VALUE" -> KEY and the value to match. A scene key's value is read by the scene's own parser (as
// `--set` reads it: YAML, so JSON too; a bad value is the scene's error) and taken in its canonical form
// (kinds in lower case, numbers as numbers). A mapping key (size_dist) given a bare kind selects by kind;
// given a mapping, by the fields it names. A key the scene does not know (an older database's) is read as
// JSON.
std::pair<std::string, nlohmann::json> selection_parse(const std::string& text, const char* option) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw UsageError(fmt::format("{} '{}': expected KEY=VALUE, e.g. slip_reset_b=0", option, excerpt(text)));
  const std::string key = text.substr(0, eq), value = text.substr(eq + 1);
  if (rubble::scene_key_identity(key) == nullptr) {
    auto j = nlohmann::json::parse(value, nullptr, false);
    if (j.is_discarded()) j = value;
    return {key, j};
  }
  nlohmann::json canonical;
  try {
    SceneParams p;
    scene_apply_overrides(p, {text});
    canonical = scene_to_json(p).at(key);
  } catch (const std::exception& e) {
    std::string why = e.what(); // "--set KEY=VALUE: key 'KEY': ..." names the option it thinks it read
    if (const auto key_at = why.find(": key '"); why.starts_with("--set ") && key_at != std::string::npos)
      why.erase(0, key_at + 2);
    throw UsageError(fmt::format("{} {}: {}", option, excerpt(text), why));
  }
  if (!canonical.is_object()) return {key, canonical};
  const YAML::Node given = YAML::Load(value); // parsed above already, so well-formed
  if (!given.IsMap()) return {key, canonical.at("kind")};
  nlohmann::json fields = nlohmann::json::object();
  for (const auto& kv : given)
    if (const auto f = kv.first.as<std::string>(); canonical.contains(f)) fields[f] = canonical[f];
  return {key, fields};
}

// The selections as typed, each cut on its own (a long one must not hide the others' keys).
std::string selection_text(const std::vector<std::string>& select) {
  std::vector<std::string> parts;
  for (const auto& t : select) parts.push_back(excerpt(t));
  return fmt::format("{}", fmt::join(parts, " "));
}

bool json_same(const nlohmann::json& a, const nlohmann::json& b) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return std::abs(x - y) <= 1e-12 * std::max(std::abs(x), std::abs(y));
  }
  return a == b;
}

// Does a scene's value match a selection? A mapping value (size_dist) matches a selection that gives some of
// its fields ({"kind":"uniform"}) or its kind alone (uniform).
bool selection_matches(const nlohmann::json& value, const nlohmann::json& wanted) {
  if (value.is_object() && wanted.is_string()) return value.value("kind", "") == wanted.get<std::string>();
  if (value.is_object() && wanted.is_object())
    return std::all_of(wanted.items().begin(), wanted.items().end(), [&](const auto& kv) {
      return value.contains(kv.key()) && json_same(value[kv.key()], kv.value());
    });
  return json_same(value, wanted);
}

struct SideRuns {
  CompareSide side;
  std::vector<sweep::OutcomeRow> rows;
  std::map<std::string, nlohmann::json> setting; // the side's value of every setting key
};

SideRuns side_load(const std::string& db, const std::string& campaign, const std::vector<std::string>& select,
                   const char* option) {
  SideRuns s;
  s.side.db = db;
  s.side.campaign = campaign;
  auto store = sweep::Store::open(db, true);
  const auto names = store.campaign_names();
  if (std::find(names.begin(), names.end(), campaign) == names.end())
    throw UsageError(
        fmt::format("no campaign '{}' in {} (campaigns: {})", campaign, db, fmt::join(names, ", ")));
  const auto scenes = store.done_scenes(campaign);
  std::vector<std::pair<std::string, nlohmann::json>> wanted;
  std::map<std::string, std::string> given; // key -> its text, for "given twice"
  for (const auto& text : select) {
    auto [key, value] = selection_parse(text, option);
    if (const auto [it, fresh] = given.emplace(key, text); !fresh)
      throw UsageError(fmt::format("{}: key '{}' given twice ({}, {}): one value per side", option,
                                   excerpt(key), excerpt(it->second), excerpt(text)));
    const bool known =
        rubble::scene_key_identity(key) != nullptr ||
        std::any_of(scenes.begin(), scenes.end(), [&](const auto& kv) { return kv.second.contains(key); });
    if (!known)
      throw UsageError(fmt::format("{} {}: no finished case of campaign '{}' in {} has scene key '{}'",
                                   option, excerpt(text), campaign, db, excerpt(key)));
    s.side.selection[key] = value;
    wanted.emplace_back(key, value);
  }
  std::map<std::string, std::set<std::string>> values; // setting keys -> distinct values on this side
  for (auto& row : store.outcomes(campaign)) {
    const auto it = scenes.find(row.case_id);
    const bool match = std::all_of(wanted.begin(), wanted.end(), [&](const auto& kv) {
      return it != scenes.end() && it->second.contains(kv.first) &&
             selection_matches(it->second[kv.first], kv.second);
    });
    if (!match) continue;
    if (it != scenes.end())
      for (const auto& [k, v] : it->second.items())
        if (!sweep::scene_keys_not_setting().count(k)) {
          values[k].insert(v.dump());
          s.setting[k] = v;
        }
    s.rows.push_back(std::move(row));
  }
  // A selection nothing matches: say what there is to choose from.
  if (s.rows.empty() && !wanted.empty()) {
    std::vector<std::string> there;
    for (const auto& [key, _] : wanted) {
      std::set<std::string> seen;
      for (const auto& [id, scene] : scenes)
        if (scene.contains(key)) seen.insert(excerpt(scene[key].dump()));
      there.push_back(
          fmt::format("{}: {}", key, seen.empty() ? "none" : fmt::format("{}", fmt::join(seen, ", "))));
    }
    throw UsageError(
        fmt::format("{} {}: no finished case of campaign '{}' in {} has it; the values there are {}", option,
                    selection_text(select), campaign, db, fmt::join(there, "; ")));
  }
  std::vector<std::string> mixed;
  for (const auto& [k, v] : values)
    if (v.size() > 1) mixed.push_back(fmt::format("{} ({})", k, fmt::join(v, ", ")));
  if (!mixed.empty())
    throw UsageError(fmt::format("side {} (campaign '{}'{}) mixes settings: {}; choose one with {} KEY=VALUE",
                                 std::string(option) == "--a" ? "A" : "B", campaign,
                                 select.empty() ? "" : fmt::format(", {}", fmt::join(select, " ")),
                                 fmt::join(mixed, "; "), option));
  s.side.n_runs = s.rows.size();
  return s;
}

// Setting keys whose value differs between the sides: KEY -> [A, B] (null where a side lacks the key).
nlohmann::json differs_of(const SideRuns& a, const SideRuns& b) {
  nlohmann::json out = nlohmann::json::object();
  std::set<std::string> keys;
  for (const auto& [k, _] : a.setting) keys.insert(k);
  for (const auto& [k, _] : b.setting) keys.insert(k);
  for (const auto& k : keys) {
    const auto ia = a.setting.find(k), ib = b.setting.find(k);
    const nlohmann::json va = ia == a.setting.end() ? nlohmann::json(nullptr) : ia->second;
    const nlohmann::json vb = ib == b.setting.end() ? nlohmann::json(nullptr) : ib->second;
    if (!json_same(va, vb)) out[k] = nlohmann::json::array({va, vb});
  }
  return out;
}

} // namespace

int compare_command_run(const CompareOptions& opt, std::ostream& out, std::ostream& err) {
  SideRuns a, b;
  try {
    if (opt.campaigns.empty() || opt.campaigns.size() > 2)
      throw UsageError(
          fmt::format("give one --campaign (two of its settings, chosen with --a and --b) or two "
                      "(A and B); got {}",
                      opt.campaigns.size()));
    const std::string db_b = opt.db_b.empty() ? opt.db : opt.db_b;
    const std::string campaign_b = opt.campaigns.back();
    if (opt.campaigns.size() == 1 && db_b == opt.db && opt.select_a == opt.select_b)
      throw UsageError(fmt::format("one campaign ('{}') on both sides: choose two of its settings with --a "
                                   "KEY=VALUE and --b KEY=VALUE",
                                   campaign_b));
    a = side_load(opt.db, opt.campaigns.front(), opt.select_a, "--a");
    b = side_load(db_b, campaign_b, opt.select_b, "--b");
  } catch (const UsageError& e) {
    err << "error: " << e.what() << "\n";
    return exit_bad_input;
  }
  for (const auto* s : {&a, &b})
    if (s->rows.empty()) {
      err << fmt::format("error: no finished outcome of campaign '{}' in {}{}\n", s->side.campaign,
                         s->side.db,
                         s->side.selection.empty() ? "" : " with " + excerpt(s->side.selection.dump()));
      return exit_error;
    }
  Comparison c;
  try {
    BootstrapOptions bo;
    bo.resamples = opt.resamples;
    c = compare_compute(a.rows, b.rows, bo);
  } catch (const std::invalid_argument& e) {
    err << "error: " << e.what() << "\n";
    return exit_error;
  }
  const auto differs = differs_of(a, b);
  if (differs.empty())
    c.warnings.push_back(
        "the sides do not differ in any scene key: a null comparison (replicas vs themselves "
        "or reruns)");
  const fs::path dir = opt.out;
  fs::create_directories(dir);
  const auto md = compare_to_markdown(c, a.side, b.side, differs);
  file_write_atomic(dir / "compare.json", compare_to_json(c, a.side, b.side, differs).dump(2) + "\n");
  file_write_atomic(dir / "compare.md", md);
  file_write_atomic(dir / "compare.csv", compare_to_csv(c));
  out << md;
  out << fmt::format("wrote {}, {}, {}\n", (dir / "compare.json").string(), (dir / "compare.md").string(),
                     (dir / "compare.csv").string());
  PlotEnvironment env;
  if (const auto scripts = plots_dir_find()) env.scripts_dir = *scripts;
  std::string why;
  const std::string title =
      fmt::format("A: {}\nB: {}", compare_side_label(a.side), compare_side_label(b.side));
  if (!figure_draw(env, "plot_compare.py", dir / "compare.csv", dir / "compare.png", {"--title", title},
                   &why)) {
    err << fmt::format("error: figure compare not drawn: {}; data files are written\n", why);
    return exit_figures_missing;
  }
  out << fmt::format("figure compare: {} (data {})\n", (dir / "compare.png").string(),
                     (dir / "compare.csv").string());
  return 0;
}

} // namespace rubble::analysis
