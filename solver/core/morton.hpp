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

// Bits per axis of a Morton key: three interleave into 63 bits.
constexpr int kMortonBits = 21;

// The points' bounding cube: its low corner and its side, padded by 1e-9 so that every point falls inside
// (1 when all points coincide).
struct MortonCube {
  double lo[3] = {0.0, 0.0, 0.0};
  double size = 1.0;
};

inline MortonCube morton_cube(const Vec3Array& pos) {
  MortonCube c;
  if (pos.size() == 0) return c;
  const std::vector<double>* comp[3] = {&pos.x, &pos.y, &pos.z};
  double side = 0.0;
  for (int a = 0; a < 3; ++a) {
    const auto [mn, mx] = std::minmax_element(comp[a]->begin(), comp[a]->end());
    c.lo[a] = *mn;
    side = std::max(side, *mx - *mn);
  }
  c.size = side > 0.0 ? side * (1.0 + 1e-9) : 1.0;
  return c;
}

// (key, index) of every point, keys over the cube cut into 2^kMortonBits cells per axis, sorted by key with
// ties broken by index (deterministic).
inline std::vector<std::pair<std::uint64_t, std::int32_t>> morton_sorted(const Vec3Array& pos,
                                                                         const MortonCube& cube) {
  const std::size_t n = pos.size();
  const std::vector<double>* comp[3] = {&pos.x, &pos.y, &pos.z};
  const double scale = static_cast<double>(1U << kMortonBits) / cube.size;
  const auto cell_max = static_cast<double>((1U << kMortonBits) - 1);
  std::vector<std::pair<std::uint64_t, std::int32_t>> sorted(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) {
      const double c = std::clamp(std::floor(((*comp[a])[i] - cube.lo[a]) * scale), 0.0, cell_max);
      key |= morton_spread(static_cast<std::uint64_t>(c)) << (2 - a);
    }
    sorted[i] = {key, static_cast<std::int32_t>(i)};
  }
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

// The indices of pos along a Z-order curve over its bounding cube: particles close in space end up close in
// memory.
inline std::vector<std::int32_t> morton_order(const Vec3Array& pos) {
  const auto sorted = morton_sorted(pos, morton_cube(pos));
  std::vector<std::int32_t> order(sorted.size());
  for (std::size_t k = 0; k < sorted.size(); ++k) order[k] = sorted[k].second;
  return order;
}

} // namespace rubble
