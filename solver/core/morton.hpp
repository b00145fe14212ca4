// Morton (Z-order) keys: the tree's particle order (gravity_tree.cpp) and the benchmarks' Morton-sorted
// packs.
#pragma once

#include <cstdint>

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

} // namespace rubble
