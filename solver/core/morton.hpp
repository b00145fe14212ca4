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

using MortonEntry = std::pair<std::uint64_t, std::int32_t>; // (key, point index)

// The key of point i: the cube cut into 2^kMortonBits cells per axis.
inline std::uint64_t morton_key(const Vec3Array& pos, std::size_t i, const MortonCube& cube) {
  const double scale = static_cast<double>(1U << kMortonBits) / cube.size;
  const auto cell_max = static_cast<double>((1U << kMortonBits) - 1);
  const double p[3] = {pos.x[i], pos.y[i], pos.z[i]};
  std::uint64_t key = 0;
  for (int a = 0; a < 3; ++a) {
    const double c = std::clamp(std::floor((p[a] - cube.lo[a]) * scale), 0.0, cell_max);
    key |= morton_spread(static_cast<std::uint64_t>(c)) << (2 - a);
  }
  return key;
}

// (key, index) of every point, sorted by key with ties broken by index (deterministic).
inline std::vector<MortonEntry> morton_sorted(const Vec3Array& pos, const MortonCube& cube) {
  const std::size_t n = pos.size();
  std::vector<MortonEntry> sorted(n);
  for (std::size_t i = 0; i < n; ++i) sorted[i] = {morton_key(pos, i, cube), static_cast<std::int32_t>(i)};
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

// Sorts the points again, starting from `sorted`, the order of an earlier call for the same points (or
// anything else: then it sorts from scratch). Between two gravity evaluations particles move little, so the
// old order is nearly sorted and an insertion sort finishes in O(N); past a budget of moves it hands over to
// std::sort. The result is the same either way: (key, index) is a total order.
inline void morton_resort(const Vec3Array& pos, const MortonCube& cube, std::vector<MortonEntry>& sorted) {
  const std::size_t n = pos.size();
  bool permutation = sorted.size() == n;
  if (permutation) {
    std::vector<char> seen(n, 0);
    for (const auto& e : sorted) {
      const auto i = static_cast<std::size_t>(e.second);
      if (e.second < 0 || i >= n || seen[i]) {
        permutation = false;
        break;
      }
      seen[i] = 1;
    }
  }
  if (!permutation) {
    sorted = morton_sorted(pos, cube);
    return;
  }
  for (auto& e : sorted) e.first = morton_key(pos, static_cast<std::size_t>(e.second), cube);
  std::size_t budget = 8 * n + 64; // moves; a fresh sort costs ~N log2 N comparisons
  for (std::size_t k = 1; k < n; ++k) {
    const MortonEntry e = sorted[k];
    std::size_t j = k;
    while (j > 0 && e < sorted[j - 1]) {
      sorted[j] = sorted[j - 1];
      --j;
      if (--budget == 0) {
        sorted[j] = e;
        std::sort(sorted.begin(), sorted.end());
        return;
      }
    }
    sorted[j] = e;
  }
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
