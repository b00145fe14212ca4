// Morton (Z-order) keys: the tree's particle order (gravity_tree.cpp), the order particles enter a run in
// (scene_setup.cpp) and the benchmarks' Morton-sorted packs.
#pragma once

#include "solver/core/particles.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace rubble {

// Spread the low 21 bits of v so that bit k lands at bit 3k (three such words interleave into a 63-bit key).
inline std::uint64_t morton_spread(std::uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

// The indices of pos along a Z-order curve over its bounding cube cut into 2^21 cells per axis, ties broken
// by index (deterministic): particles close in space end up close in memory.
inline std::vector<std::int32_t> morton_order(const Vec3Array& pos) {
  const std::size_t n = pos.size();
  if (n == 0) return {};
  const std::vector<double>* comp[3] = {&pos.x, &pos.y, &pos.z};
  double lo[3], size = 0.0;
  for (int a = 0; a < 3; ++a) {
    const auto [mn, mx] = std::minmax_element(comp[a]->begin(), comp[a]->end());
    lo[a] = *mn;
    size = std::max(size, *mx - *mn);
  }
  constexpr double kCells = 1 << 21;
  const double scale = size > 0.0 ? kCells / (size * (1.0 + 1e-9)) : 0.0;
  std::vector<std::pair<std::uint64_t, std::int32_t>> sorted(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const double c = std::clamp(std::floor(((*comp[a])[i] - lo[a]) * scale), 0.0, kCells - 1);
      key |= morton_spread(static_cast<std::uint64_t>(c)) << (2 - a);
    }
    sorted[i] = {key, static_cast<std::int32_t>(i)};
  }
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::int32_t> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = sorted[k].second;
  return order;
}

} // namespace rubble
