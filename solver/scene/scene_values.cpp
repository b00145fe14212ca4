#include "solver/scene/scene_values.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

namespace rubble::scene_value {
namespace {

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

} // namespace

std::string text_lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string excerpt(const std::string& s) {
  if (s.size() <= kEchoMax) return s;
  return fmt::format("{}... ({} bytes)", s.substr(0, kEchoMax - 8), s.size());
}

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

bool node_is_plain_scalar(const YAML::Node& n) {
  return n.IsScalar() && n.Tag() != "!";
}

std::string number_format(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{}", x);
}

std::string number_shortest(double x) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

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

std::string node_string(const YAML::Node& n) {
  if (n.IsNull()) return "";
  if (!n.IsScalar()) throw ValueError{"expected a string, got " + node_describe(n)};
  return n.Scalar();
}

bool node_is_auto(const YAML::Node& n) {
  return n.IsNull() || (node_is_plain_scalar(n) && text_lower(n.Scalar()) == "auto");
}

std::string text_suggest(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string low = text_lower(word);
  std::string best;
  if (low.size() > kEchoMax) return best; // no candidate is that long; the edit distance would be slow
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& name : candidates) {
    const std::string kl = text_lower(name);
    std::size_t d = text_distance(low, kl);
    const bool prefix = low.size() >= 3 && (kl.starts_with(low) || low.starts_with(kl));
    // A third of the shorter name may be wrong, at least one character, but never the whole key ('x' is not
    // a typo of 'b').
    const std::size_t limit = std::max<std::size_t>(1, std::min(low.size(), kl.size()) / 3);
    if ((d > limit || d >= low.size()) && !prefix) continue;
    if (prefix) d = std::min(d, limit); // a prefix counts as close as the loosest typo
    if (d < best_d) {
      best_d = d;
      best = name;
    }
  }
  return best;
}

} // namespace rubble::scene_value
