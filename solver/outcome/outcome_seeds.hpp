// Where a remnant is grown from. METHOD 6 grows the largest remnant from "the largest clump of touching
// particles", which is ambiguous when that clump is not unique or is a tiny part of a loose bound swarm.
// Here: every clump heavier than half the heaviest (at most a fixed number, those in the densest
// surroundings) and, when the heaviest clump is smaller than a core seed, the core of the densest
// surroundings; each is grown by the bound test, the heaviest grown remnant is kept. docs/outcome.md,
// "Largest remnant".
#pragma once

#include "solver/core/particles.hpp"
#include "solver/outcome/outcome_bound.hpp"
#include "solver/outcome/outcome_clumps.hpp"

#include <cstdint>
#include <optional>
#include <vector>

namespace rubble {

// A clump is a seed candidate when its mass exceeds kSeedMassFraction times the heaviest clump's.
constexpr double kSeedMassFraction = 0.5;
// At most this many clump candidates are grown; with more, the heaviest are kept and among equally heavy ones
// those whose densest member has the deepest local potential (below). Bounds the cost of a dispersed end
// state (every particle its own clump).
constexpr int kSeedCandidatesMax = 16;
// Local potential of particle i: sum of m_j / d_ij over the particles with d_ij < kSeedDensityReach (r_i +
// r_j) (3 diameters for equal grains), a measure of how crowded its surroundings are.
constexpr double kSeedDensityReach = 3.0;
// Core seed: the particle with the deepest local potential (it stays) and its kCoreNeighbours nearest
// particles (they start in the remnant and may leave). Grown as one more candidate when the heaviest clump
// holds fewer than kCoreNeighbours + 1 particles.
constexpr int kCoreNeighbours = 10;

// Local potential (above) of every particle in `mask`; 0 outside it.
std::vector<double> local_potential(const Particles& p, const std::vector<std::uint8_t>& mask);

// Clump seed candidates (labels into `clumps`, ascending). `phi`: local_potential of the mask, computed by
// the call when needed and empty.
std::vector<int> remnant_seed_candidates(const Particles& p, const Clumps& clumps,
                                         const std::vector<std::uint8_t>& mask, std::vector<double>& phi);

// The remnant grown (remnant_grow, candidates = `mask`) from every seed candidate, the core seed included
// when it applies; the heaviest is kept, ties by the smaller mass-weighted rms radius about its centre of
// mass, then the candidate considered first (clumps before the core, by label). nullopt if the mask is empty.
// Depends on particle order only through the last bits of sums and exact ties of local potentials or
// distances.
std::optional<RemnantGrowth> remnant_grow_best(const Particles& p, const std::vector<ParticlePair>& pairs,
                                               const std::vector<std::uint8_t>& mask, int max_iterations);

} // namespace rubble
