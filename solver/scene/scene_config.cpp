#include "solver/scene/scene_config.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <unistd.h>

namespace rubble {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kG = 6.674e-11; // m^3 kg^-1 s^-2 (METHOD)

// The numerical-knob presets, measured by the accuracy study (docs/accuracy.md): fast (5.7x cheaper than
// the reference, bias 0.016 +- 0.035 in M_LR/M_tot at N_t 500), standard (the study's numerics), paper
// (stricter tree and gravity updates at 1.4x the cost; no difference from standard is resolvable at
// N_t 500). Each preset sets all four knobs, so the result does not depend on what was set before it.
// Values are YAML scalars, checked by the same code as a scene file.
struct Preset {
  const char* name;
  std::vector<std::pair<const char*, const char*>> knobs;
};
const std::vector<Preset>& preset_table() {
  static const std::vector<Preset> table = {
      {"fast",
       {{"steps_per_contact", "15"}, {"theta", "0.7"}, {"gravity_every", "20"}, {"early_stop", "true"}}},
      {"standard",
       {{"steps_per_contact", "30"}, {"theta", "0.5"}, {"gravity_every", "10"}, {"early_stop", "false"}}},
      {"paper",
       {{"steps_per_contact", "30"}, {"theta", "0.3"}, {"gravity_every", "5"}, {"early_stop", "false"}}},
  };
  return table;
}

// A bad value: the reason only; scene_set adds "where: key 'KEY': ".
struct ValueError {
  std::string reason;
};

std::string text_lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// At most this much of a bad value is echoed in a message (a 2 MB value must not become a 2 MB message).
constexpr std::size_t kEchoMax = 64;
std::string excerpt(const std::string& s) {
  if (s.size() <= kEchoMax) return s;
  return fmt::format("{}... ({} bytes)", s.substr(0, kEchoMax - 8), s.size());
}

// How a value is shown in "got ..." messages.
std::string node_describe(const YAML::Node& n) {
  switch (n.Type()) {
  case YAML::NodeType::Null:
    return "null";
  case YAML::NodeType::Sequence:
    return "a sequence";
  case YAML::NodeType::Map:
    return "a mapping";
  case YAML::NodeType::Scalar:
    return (n.Tag() == "!" ? "the quoted string '" : "'") + excerpt(n.Scalar()) + "'";
  default:
    return "an undefined value";
  }
}

// Quoted scalars ("9") are strings in YAML; accepting them as numbers would hide typos in generated files.
bool node_is_plain_scalar(const YAML::Node& n) {
  return n.IsScalar() && n.Tag() != "!";
}

std::string number_format(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{}", x);
}

// Shortest text that parses back to the same double (std::to_chars guarantees the round trip).
std::string number_shortest(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

// An interval of allowed values; lo/hi may be infinite.
struct Interval {
  double lo = -kInf;
  bool lo_closed = false;
  double hi = kInf;
  bool hi_closed = false;

  bool contains(double x) const { return (lo_closed ? x >= lo : x > lo) && (hi_closed ? x <= hi : x < hi); }
  std::string text() const {
    if (hi == kInf && !hi_closed) return (lo_closed ? ">= " : "> ") + number_format(lo);
    return fmt::format("in {}{}, {}{}", lo_closed ? '[' : '(', number_format(lo), number_format(hi),
                       hi_closed ? ']' : ')');
  }
};
Interval positive() {
  return {0.0, false, kInf, false};
}
Interval non_negative() {
  return {0.0, true, kInf, false};
}
Interval closed(double lo, double hi) {
  return {lo, true, hi, true};
}
Interval half_open(double lo, double hi) {
  return {lo, false, hi, true};
} // (lo, hi]

// Parse a plain scalar as a double. inf spellings: inf, .inf, infinity (any case, optional sign).
double node_real(const YAML::Node& n, bool allow_inf) {
  if (!node_is_plain_scalar(n)) throw ValueError{"expected a number, got " + node_describe(n)};
  std::string s = n.Scalar();
  bool negative = false;
  std::string body = s;
  if (!body.empty() && (body[0] == '+' || body[0] == '-')) {
    negative = body[0] == '-';
    body.erase(0, 1);
  }
  const std::string low = text_lower(body);
  if (low == "inf" || low == ".inf" || low == "infinity") {
    if (!allow_inf) throw ValueError{"must be finite, got '" + excerpt(s) + "'"};
    return negative ? -kInf : kInf;
  }
  if (low == "nan" || low == ".nan") throw ValueError{"must be a number, got '" + excerpt(s) + "'"};
  if (body.empty() || !(std::isdigit(static_cast<unsigned char>(body[0])) || body[0] == '.'))
    throw ValueError{"expected a number, got '" + excerpt(s) + "'"};
  double x = 0.0;
  const char* first = body.data();
  const char* last = body.data() + body.size();
  const auto r = std::from_chars(first, last, x);
  // from_chars also reads "infinity" or "nan(...)": anything it accepts here that is not finite is refused.
  if (r.ptr != last || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range))
    throw ValueError{"expected a number, got '" + excerpt(s) + "'"};
  if (r.ec == std::errc::result_out_of_range || !std::isfinite(x))
    throw ValueError{"number out of range, got '" + excerpt(s) + "'"};
  return negative ? -x : x;
}

long long node_integer(const YAML::Node& n) {
  if (!node_is_plain_scalar(n)) throw ValueError{"expected an integer, got " + node_describe(n)};
  const std::string s = n.Scalar();
  const std::string body = (!s.empty() && s[0] == '+') ? s.substr(1) : s;
  if (body.empty() || !(std::isdigit(static_cast<unsigned char>(body[0])) || (body[0] == '-' && s[0] != '+')))
    throw ValueError{"expected an integer, got '" + excerpt(s) + "'"};
  long long v = 0;
  const auto r = std::from_chars(body.data(), body.data() + body.size(), v);
  if (r.ptr != body.data() + body.size() || r.ec == std::errc::invalid_argument)
    throw ValueError{"expected an integer, got '" + excerpt(s) + "'"};
  if (r.ec == std::errc::result_out_of_range)
    throw ValueError{"integer out of range, got '" + excerpt(s) + "'"};
  return v;
}

std::uint64_t node_unsigned(const YAML::Node& n) {
  if (!node_is_plain_scalar(n)) throw ValueError{"expected a non-negative integer, got " + node_describe(n)};
  const std::string s = n.Scalar();
  const std::string body = (!s.empty() && s[0] == '+') ? s.substr(1) : s;
  if (body.empty() || !std::isdigit(static_cast<unsigned char>(body[0])))
    throw ValueError{"expected a non-negative integer, got '" + excerpt(s) + "'"};
  std::uint64_t v = 0;
  const auto r = std::from_chars(body.data(), body.data() + body.size(), v);
  if (r.ptr != body.data() + body.size() || r.ec == std::errc::invalid_argument)
    throw ValueError{"expected a non-negative integer, got '" + excerpt(s) + "'"};
  if (r.ec == std::errc::result_out_of_range)
    throw ValueError{"integer out of range (max 2^64-1), got '" + excerpt(s) + "'"};
  return v;
}

bool node_bool(const YAML::Node& n) {
  if (node_is_plain_scalar(n)) {
    const std::string low = text_lower(n.Scalar());
    if (low == "true") return true;
    if (low == "false") return false;
  }
  throw ValueError{"expected true or false, got " + node_describe(n)};
}

// Strings take any scalar (quoted or not); null means "".
std::string node_string(const YAML::Node& n) {
  if (n.IsNull()) return "";
  if (!n.IsScalar()) throw ValueError{"expected a string, got " + node_describe(n)};
  return n.Scalar();
}

bool node_is_auto(const YAML::Node& n) {
  return n.IsNull() || (node_is_plain_scalar(n) && text_lower(n.Scalar()) == "auto");
}

// One key of the schema: how to set it from YAML and how to write it to JSON and YAML.
struct KeyDef {
  std::string name;
  std::function<void(SceneParams&, const YAML::Node&)> set;
  std::function<nlohmann::json(const SceneParams&)> to_json;
  std::function<std::string(const SceneParams&)> to_yaml;
};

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

// JSON string syntax is valid YAML double-quoted syntax, so it serves as the YAML escaper.
std::string yaml_quote(const std::string& s) {
  return nlohmann::json(s).dump();
}

KeyDef key_string(const char* name, std::string SceneParams::*m) {
  return {name, [=](SceneParams& p, const YAML::Node& n) { p.*m = node_string(n); },
          [=](const SceneParams& p) { return nlohmann::json(p.*m); },
          [=](const SceneParams& p) { return yaml_quote(p.*m); }};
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
    t.push_back(key_real("b", &P::b, closed(-1.0, 1.0)));
    t.push_back(key_real("delta_deg", &P::delta_deg, closed(0.0, 180.0)));
    t.push_back(key_real("P_spin_h", &P::P_spin_h, positive(), /*allow_inf=*/true));
    t.push_back(key_real("v_imp_mps", &P::v_imp_mps, positive()));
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
    t.push_back({"seed", [](SceneParams& p, const YAML::Node& n) { p.seed = node_unsigned(n); },
                 [](const SceneParams& p) { return nlohmann::json(p.seed); },
                 [](const SceneParams& p) { return std::to_string(p.seed); }});
    t.push_back(key_int("replica", &P::replica, 0));
    // Material
    t.push_back(key_real("eps_n", &P::eps_n, half_open(0.0, 1.0)));
    t.push_back(key_real("eps_t", &P::eps_t, half_open(0.0, 1.0)));
    t.push_back(key_real("mu_s", &P::mu_s, non_negative()));
    t.push_back(key_real("mu_r", &P::mu_r, non_negative()));
    t.push_back(key_real("mu_t", &P::mu_t, non_negative()));
    t.push_back(key_real("beta", &P::beta, half_open(0.0, 1.0)));
    t.push_back(key_real("kt_over_kn", &P::kt_over_kn, closed(0.0, 1.0)));
    t.push_back(key_optional_real("k_n", &P::k_n, positive()));
    t.push_back(key_real("v_max_mps", &P::v_max_mps, positive()));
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
    t.push_back(key_int("gravity_direct_below", &P::gravity_direct_below, 0));
    t.push_back(key_real("theta", &P::theta, half_open(0.0, 1.5)));
    t.push_back(key_int("gravity_every", &P::gravity_every, 1));
    // Neighbour search
    t.push_back(key_real("skin_frac", &P::skin_frac, non_negative()));
    // Stop rule
    t.push_back(key_real("t_end_tdyn", &P::t_end_tdyn, positive()));
    t.push_back(key_bool("early_stop", &P::early_stop));
    t.push_back(key_real("early_stop_tol", &P::early_stop_tol, positive()));
    t.push_back(key_real("early_stop_check_tdyn", &P::early_stop_check_tdyn, positive()));
    // Output
    t.push_back(key_int("snapshot_every", &P::snapshot_every, 0));
    t.push_back(key_int("snapshot_frames", &P::snapshot_frames, 0));
    t.push_back(key_string("pile_cache", &P::pile_cache));
    t.push_back({"preset",
                 [](SceneParams& p, const YAML::Node& n) {
                   const std::string name = node_string(n);
                   if (!name.empty()) preset_apply(p, name);
                   p.preset = name;
                 },
                 [](const SceneParams& p) { return nlohmann::json(p.preset); },
                 [](const SceneParams& p) { return yaml_quote(p.preset); }});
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

std::size_t text_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// The closest key, if close enough to be a plausible typo: a small edit distance (case-insensitive) or a
// prefix of at least 3 characters (v_imp -> v_imp_mps).
std::string key_suggest(const std::string& key) {
  const std::string low = text_lower(key);
  std::string best;
  if (low.size() > kEchoMax) return best; // no key is that long; the edit distance would be slow
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& k : key_table()) {
    const std::string kl = text_lower(k.name);
    std::size_t d = text_distance(low, kl);
    const bool prefix = low.size() >= 3 && (kl.starts_with(low) || low.starts_with(kl));
    // A third of the shorter name may be wrong, at least one character, but never the whole key ('x' is not
    // a typo of 'b').
    const std::size_t limit = std::max<std::size_t>(1, std::min(low.size(), kl.size()) / 3);
    if ((d > limit || d >= low.size()) && !prefix) continue;
    if (prefix) d = std::min(d, limit); // a prefix counts as close as the loosest typo
    if (d < best_d) {
      best_d = d;
      best = k.name;
    }
  }
  return best;
}

ConfigError key_unknown(const std::string& where, const std::string& key) {
  const std::string suggestion = key_suggest(key);
  return ConfigError(where + ": unknown key '" + excerpt(key) + "'" +
                     (suggestion.empty() ? "" : " (did you mean '" + suggestion + "'?)"));
}

} // namespace

YAML::Node yaml_load_one(const std::string& text, const std::string& source) {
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
    entries.push_back({key, kv.second, where});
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
    try {
      value = YAML::Load(o.substr(eq + 1));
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
    if (e.key != "preset") scene_set(p, e.key, e.value, e.where);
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

const std::vector<std::string>& scene_preset_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const auto& preset : preset_table()) n.push_back(preset.name);
    return n;
  }();
  return names;
}

void scene_set(SceneParams& p, const std::string& key, const YAML::Node& value, const std::string& where) {
  const KeyDef* def = key_find(key);
  if (!def) throw key_unknown(where, key);
  try {
    def->set(p, value);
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

// Peak resident memory per particle (docs/stability.md, "Memory per particle"): `/usr/bin/time -v rubble
// build-pile | solve --set N_t=N --threads 1` at N_t 1000, 4000, 16000: the run grows by 1039 then 1145 B per
// particle (22844, 26192, 40956 KiB; 2 threads +376 KiB), the pile build by 486 then 781 B (19956, 21380,
// 30536 KiB), over a fixed 16856 KiB. 1.5x the largest, for the allocator and larger sizes; the fixed part
// does not matter against a limit in GB.
constexpr double kBytesPerParticle = 1728;

SceneEstimate scene_estimate(const SceneParams& p) {
  SceneEstimate e;
  const double n_t = p.N_t;
  e.particles = n_t + scene_projectile_count(p);
  const double M_t = 4.0 / 3.0 * std::numbers::pi * std::pow(p.R_t_m, 3) * p.density_kgm3;
  e.m_particle_kg = M_t / n_t;
  e.r_particle_m = p.R_t_m * std::cbrt(p.packing_fraction / n_t);
  const double x = p.x_max_frac * e.r_particle_m;
  e.k_n = p.k_n ? *p.k_n : e.m_particle_kg * (p.v_max_mps / x) * (p.v_max_mps / x);
  e.tau_s = std::numbers::pi * std::sqrt(0.5 * e.m_particle_kg / e.k_n);
  e.dt_s = p.dt_s ? *p.dt_s : e.tau_s / p.steps_per_contact;
  e.t_end_s = p.t_end_tdyn / std::sqrt(kG * p.density_kgm3);
  e.steps = std::ceil(e.t_end_s / e.dt_s);
  e.memory_bytes = e.particles * kBytesPerParticle;
  return e;
}

double memory_physical_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

void scene_limits_check(const SceneParams& p, const ResourceLimits& limits) {
  const SceneEstimate e = scene_estimate(p);
  const double max_memory =
      limits.max_memory_bytes > 0 ? limits.max_memory_bytes : 0.5 * memory_physical_bytes();
  if (max_memory > 0 && e.memory_bytes > max_memory)
    throw ConfigError(fmt::format(
        "scene: key 'N_t': {} particles need about {:.3g} GB ({:.0f} bytes per particle), above the limit of "
        "{:.3g} GB (half of this machine's memory unless --max-memory-gb is given)",
        e.particles, e.memory_bytes / 1e9, kBytesPerParticle, max_memory / 1e9));
  // A head-on contact at v_imp overlaps v sqrt(mu / k_n) (linear spring, mu = m / 2); past the solver's 50%
  // failure level the run would stop at first contact.
  const double overlap_frac = p.v_imp_mps * std::sqrt(0.5 * e.m_particle_kg / e.k_n) / e.r_particle_m;
  if (!(overlap_frac <= 0.5))
    throw ConfigError(fmt::format(
        "scene: key 'v_imp_mps': a contact at v_imp_mps = {:.4g} would overlap {:.3g} of the particle radius "
        "(the run fails at 0.5): raise v_max_mps to {:.4g} (k_n then holds overlaps near x_max_frac) or set "
        "a "
        "stiffer k_n",
        p.v_imp_mps, overlap_frac, p.v_imp_mps));
  if (!(e.steps <= limits.max_steps)) {
    const std::string key = p.dt_s ? "dt_s" : p.k_n ? "k_n" : "t_end_tdyn";
    throw ConfigError(fmt::format(
        "scene: key '{}': the run would take {:.3g} steps (t_end {:.4g} s / dt {:.4g} s), above the limit "
        "of {:.3g} (--max-steps): lower t_end_tdyn, or raise dt_s / lower k_n / steps_per_contact",
        key, e.steps, e.t_end_s, e.dt_s, limits.max_steps));
  }
}

int scene_projectile_count(const SceneParams& p) {
  return p.N_p == -1 ? p.N_t / 10 : p.N_p;
}

std::vector<std::string> scene_validate(const SceneParams& p) {
  std::vector<std::string> warnings;
  const int n_p = scene_projectile_count(p);
  if (n_p < 1)
    throw ConfigError(fmt::format("scene: N_p = -1 means N_t / 10, which is 0 for N_t = {}; set N_p", p.N_t));
  // Equal particles in equal packs: R_p / R_t = (N_p / N_t)^(1/3). The projectile must start outside contact.
  const double contact_Rt = 1.0 + std::cbrt(static_cast<double>(n_p) / p.N_t);
  if (p.start_distance_Rt <= contact_Rt)
    throw ConfigError(
        fmt::format("scene: start_distance_Rt = {} is inside first contact ({:.4g} R_t for N_p/N_t "
                    "= {}/{}); it must be larger",
                    p.start_distance_Rt, contact_Rt, n_p, p.N_t));
  // Each value may be in range and their combination still meaningless (1e-300 m bodies, 1e308 m/s):
  // the derived quantities must be finite and usable, or the run would die at step 0.
  const SceneEstimate e = scene_estimate(p);
  const double M_t = e.m_particle_kg * p.N_t;
  if (!std::isfinite(M_t))
    throw ConfigError(fmt::format("scene: key 'R_t_m': the target mass 4/3 pi R_t^3 rho (R_t_m = {}, "
                                  "density_kgm3 = {}) is not finite in double precision",
                                  p.R_t_m, p.density_kgm3));
  if (!std::isfinite(M_t * p.v_imp_mps * p.v_imp_mps))
    throw ConfigError(
        fmt::format("scene: key 'v_imp_mps': the kinetic energy at v_imp_mps = {} of a {:.3g} kg "
                    "target is not finite in double precision",
                    p.v_imp_mps, M_t));
  if (!(e.m_particle_kg >= std::numeric_limits<double>::min()) ||
      !(e.r_particle_m >= std::numeric_limits<double>::min()) || !std::isfinite(e.k_n) || !(e.k_n > 0) ||
      !(e.tau_s > 0) || !std::isfinite(e.tau_s))
    throw ConfigError(fmt::format(
        "scene: key 'R_t_m': a particle of mass {:.3g} kg and radius {:.3g} m with k_n {:.3g} kg/s^2 "
        "(contact "
        "duration {:.3g} s) is outside double precision (R_t_m = {}, density_kgm3 = {}, N_t = {})",
        e.m_particle_kg, e.r_particle_m, e.k_n, e.tau_s, p.R_t_m, p.density_kgm3, p.N_t));
  if (p.early_stop && p.early_stop_check_tdyn >= p.t_end_tdyn)
    throw ConfigError(fmt::format("scene: early_stop_check_tdyn = {} must be below t_end_tdyn = {} (no check "
                                  "would happen before the end)",
                                  p.early_stop_check_tdyn, p.t_end_tdyn));

  // Break-up period of a strengthless uniform sphere: omega_crit = sqrt(G M / R^3) = sqrt(4 pi G rho / 3).
  const double omega_crit = std::sqrt(4.0 * std::numbers::pi * kG * p.density_kgm3 / 3.0);
  const double P_crit_h = 2.0 * std::numbers::pi / omega_crit / 3600.0;
  if (p.P_spin_h < P_crit_h)
    warnings.push_back(
        fmt::format("P_spin_h = {} is below the break-up period {:.3g} h at {} kg/m^3: the target "
                    "sheds mass before the impact",
                    p.P_spin_h, P_crit_h, p.density_kgm3));
  if (p.dt_s)
    warnings.push_back("dt_s is set: steps_per_contact is ignored (the solver checks dt against tau)");
  else if (p.steps_per_contact < 10)
    warnings.push_back(fmt::format("steps_per_contact = {} resolves a contact with fewer than 10 steps",
                                   p.steps_per_contact));
  if (p.mu_t > 0 && p.mu_s == 0)
    warnings.push_back("mu_t > 0 has no effect with mu_s = 0 (the twisting limit is proportional to mu_s)");
  const long long n_total = static_cast<long long>(p.N_t) + n_p;
  if (p.gravity == GravityMethod::Direct && n_total > 20000)
    warnings.push_back(fmt::format("gravity = direct with {} particles costs O(N^2) per step", n_total));
  return warnings;
}

nlohmann::json scene_to_json(const SceneParams& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& def : key_table()) j[def.name] = def.to_json(p);
  return j;
}

SceneParams scene_from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw ConfigError(source + ": expected a JSON object of scene keys");
  std::vector<Entry> entries;
  for (const auto& [key, value] : j.items()) {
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
    } else
      throw ConfigError(source + ": key '" + key + "': expected a scalar, got " + value.dump());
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
