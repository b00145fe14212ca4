// Neighbour search: a hashed cell list feeding a Verlet pair list with a skin, rebuilt when any particle has
// moved more than half the skin since the last build (then no pair can have come into contact unseen).
//
// The cell grid is hashed (sorted cell keys, not a dense box), so far-flung debris costs nothing extra.
// Pairs are stored once (i < j) in CSR form; per-pair contact history lives alongside and is carried over
// on rebuild for pairs that stay in the list.
#pragma once

#include "solver/core/particles.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace rubble {

// Per-pair contact history (METHOD 2): tangential spring stretch, rolling and twisting spring angles.
// Only the arrays an active effect needs are allocated.
struct ContactHistory {
  Vec3Array tangential; // m
  // Per pair: the tangential stretch may be non-zero (set by a contact, cleared on release). Lets the kernel
  // skip reading the stretch of separated pairs; rebuilt from `tangential` if its size does not match.
  std::vector<std::uint8_t> tangential_live;
  Vec3Array rolling;            // rad
  std::vector<double> twisting; // rad
};

struct NeighbourList {
  double skin = 0.0;
  std::vector<std::int32_t> row_start; // size N + 1
  std::vector<std::int32_t> partner;   // j > i for pairs of row i, ascending
  ContactHistory history;
  bool keep_tangential = false, keep_rolling = false, keep_twisting = false;
  Vec3Array built_at; // positions at the last build
  std::int64_t builds = 0;

  std::size_t pairs() const { return partner.size(); }
};

// Builds the pair list (all pairs with surface gap < skin), carrying the history of surviving pairs.
// Particles flagged in `skip` (retired debris, solver/integrate/far_debris.hpp) are left out: empty rows,
// nobody's partner. An empty span skips nothing.
void neighbours_build(NeighbourList& nl, const Particles& p, std::span<const std::uint8_t> skip = {});

// The rebuild criterion: the list is stale once any particle has moved more than skin / 2 since the last
// build (nl.built_at), i.e. once its squared displacement exceeds this. The integrator's pass applies it.
inline double neighbours_stale_distance2(const NeighbourList& nl) {
  return 0.25 * nl.skin * nl.skin;
}

} // namespace rubble
