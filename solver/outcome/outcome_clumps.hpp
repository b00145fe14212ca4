// Clumps of touching particles (METHOD 6): contact pairs from a sparse uniform grid, components by
// union-find.
#pragma once

#include "solver/core/particles.hpp"

#include <cstdint>
#include <utility>
#include <vector>

namespace rubble {

using ParticlePair = std::pair<std::int32_t, std::int32_t>;

// Every pair (i < j) whose surface gap is below touch_tolerance * (r_i + r_j), i.e. whose centre distance
// is below (1 + touch_tolerance) * (r_i + r_j). O(N) expected: cells of side 2 (1 + tol) r_max, stored
// sparsely (sorted), so particles spread over a huge volume cost nothing extra. Pairs come in grid order
// (deterministic for a given input). Throws std::invalid_argument
// on non-finite positions or radii.
std::vector<ParticlePair> touching_pairs_find(const Vec3Array& pos, const std::vector<double>& radius,
                                              double touch_tolerance);

struct Clumps {
  std::vector<std::int32_t> label; // clump index per particle, -1 for particles outside the mask
  std::vector<double> mass;        // per clump, kg
  int count() const { return static_cast<int>(mass.size()); }
  // Heaviest clump; ties go to the clump holding the lowest particle index. -1 if there is none.
  int heaviest() const;
};

// Connected components of the particles with mask[i] != 0, linked by the pairs whose two ends are both in
// the mask. Clumps are numbered in order of their lowest particle index.
Clumps clumps_label(const std::vector<ParticlePair>& pairs, const std::vector<double>& mass,
                    const std::vector<std::uint8_t>& mask);

} // namespace rubble
