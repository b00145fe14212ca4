#include "analysis/groups.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <numeric>
#include <tuple>

namespace rubble::analysis {
namespace {

constexpr double key_resolution = 1e-6;

long long key_round(double x) {
  return std::llround(x / key_resolution);
}

// P is kept as double so that inf (no spin) sorts after every finite period.
using KeyTuple = std::tuple<long long, long long, double>;

KeyTuple key_tuple(const GroupKey& k) {
  const double P = std::isinf(k.P_spin_h) ? k.P_spin_h : key_round(k.P_spin_h) * key_resolution;
  return {key_round(k.b), key_round(k.delta_deg), P};
}

} // namespace

bool group_key_equal(const GroupKey& a, const GroupKey& b) {
  return key_tuple(a) == key_tuple(b);
}

bool speed_equal(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

std::string group_key_label(const GroupKey& k) {
  const std::string P = std::isinf(k.P_spin_h) ? "inf" : fmt::format("{:g}h", k.P_spin_h);
  return fmt::format("b={:g} delta={:g} P={}", k.b, k.delta_deg, P);
}

std::string geometry_slug(double b, double delta_deg) {
  return fmt::format("b{:+.2f}_d{:g}", b, delta_deg);
}

bool group_is_head_on_equatorial(const GroupKey& k) {
  return std::abs(k.b) < key_resolution && std::abs(k.delta_deg - 90.0) < key_resolution;
}

std::vector<Group> groups_from_outcomes(const std::vector<sweep::OutcomeRow>& rows) {
  std::map<KeyTuple, Group> by_key;
  for (const auto& row : rows) {
    const GroupKey key{row.b, row.delta_deg, row.P_spin_h};
    auto& g = by_key[key_tuple(key)];
    if (g.rows.empty()) g.key = key;
    g.rows.push_back(row);
  }
  std::vector<Group> groups;
  for (auto& [_, g] : by_key) {
    std::stable_sort(g.rows.begin(), g.rows.end(),
                     [](const auto& a, const auto& b) { return a.v_imp_mps < b.v_imp_mps; });
    for (const auto& r : g.rows) {
      g.v_imp_mps.push_back(r.v_imp_mps);
      g.M_LR_over_M_tot.push_back(r.M_LR_over_M_tot);
    }
    groups.push_back(std::move(g));
  }
  return groups;
}

} // namespace rubble::analysis
