// Replicas (docs/sweep.md): statistically independent targets for one grid point without a new collapse.
// Replica k > 0 turns the cached target pile by a uniformly random rotation about its centre of mass, drawn
// from a seed derived from the scene's seed and k; replica 0 is the pile as built.
#pragma once

#include "solver/scene/pile_builder.hpp"

#include <Eigen/Dense>
#include <cstdint>

namespace rubble {

// SplitMix64: a well-mixed 64-bit value from any input (portable, unlike <random>'s distributions).
std::uint64_t splitmix64(std::uint64_t x);

// The rotation seed of replica k of a scene with pile seed `seed` (k >= 1).
std::uint64_t replica_rotation_seed(std::uint64_t seed, int replica);

// A rotation drawn uniformly from SO(3) (Shoemake's unit quaternion) by `rotation_seed`; bit-identical on
// every platform (integer mixing, no library distribution).
Eigen::Matrix3d rotation_uniform(std::uint64_t rotation_seed);

// The target of replica k: identity for k = 0, else rotation_uniform(replica_rotation_seed(seed, k)).
Eigen::Matrix3d replica_rotation(std::uint64_t seed, int replica);

// Turns every particle position about the origin (the pile's centre of mass); a pile at rest stays at rest,
// and its measure (bulk radius, density, packing) is unchanged.
void pile_rotate(Pile& pile, const Eigen::Matrix3d& rotation);

} // namespace rubble
