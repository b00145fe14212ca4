// Scene values from YAML scalars (internal to solver/scene/scene_*.cpp): the scalar parsers with their
// messages, the allowed ranges, and the "did you mean" suggestion. The key table (scene_keys.cpp) builds on
// these; nothing here knows a scene key.
#pragma once

#include <cstdint>
#include <fmt/format.h>
#include <limits>
#include <string>
#include <vector>
#include <yaml-cpp/yaml.h>

namespace rubble::scene_value {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

// A bad value: the reason only; scene_set adds "where: key 'KEY': ".
struct ValueError {
  std::string reason;
};

std::string text_lower(std::string s);

// At most this much of a bad value is echoed in a message (a 2 MB value must not become a 2 MB message).
inline constexpr std::size_t kEchoMax = 64;
std::string excerpt(const std::string& s);

// How a value is shown in "got ..." messages.
std::string node_describe(const YAML::Node& n);
// Quoted scalars ("9") are strings in YAML; accepting them as numbers would hide typos in generated files.
bool node_is_plain_scalar(const YAML::Node& n);

std::string number_format(double x);
// Shortest text that parses back to the same double (std::to_chars guarantees the round trip).
std::string number_shortest(double x);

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
inline Interval positive() {
  return {0.0, false, kInf, false};
}
inline Interval non_negative() {
  return {0.0, true, kInf, false};
}
inline Interval closed(double lo, double hi) {
  return {lo, true, hi, true};
}
inline Interval half_open(double lo, double hi) {
  return {lo, false, hi, true};
} // (lo, hi]

// Parse a plain scalar as a double. inf spellings: inf, .inf, infinity (any case, optional sign).
double node_real(const YAML::Node& n, bool allow_inf);
long long node_integer(const YAML::Node& n);
std::uint64_t node_unsigned(const YAML::Node& n);
bool node_bool(const YAML::Node& n);
// Strings take any scalar (quoted or not); null means "".
std::string node_string(const YAML::Node& n);
// null or "auto" (any case).
bool node_is_auto(const YAML::Node& n);

// The closest of `candidates`, if close enough to be a plausible typo: a small edit distance
// (case-insensitive) or a prefix of at least 3 characters (v_imp -> v_imp_mps); "" when none is.
std::string text_suggest(const std::string& word, const std::vector<std::string>& candidates);

} // namespace rubble::scene_value
