// Spin and shape of a remnant (METHOD 6): rotation from L = I omega, axis ratios from the uniform ellipsoid
// with the same inertia tensor.
#pragma once

#include "solver/core/particles.hpp"

#include <cstdint>
#include <vector>

namespace rubble {

struct RemnantRotation {
  Vec3 omega = Vec3::Zero();  // rad/s, I^-1 L about the centre of mass
  double spin_period_h = 0.0; // 2 pi / |omega| in hours; +inf when |omega| < kSpinRateZero
  double b_over_a = 1.0;      // semi-axes a >= b >= c of the equivalent uniform ellipsoid
  double c_over_a = 1.0;
};

// Below this spin rate (period ~1.7e8 h) the remnant is reported as not rotating.
constexpr double kSpinRateZero = 1e-12; // rad/s

// Inertia tensor about the centre of mass: each particle a uniform sphere, (2/5) m r^2 on the diagonal plus
// the parallel-axis term m (|d|^2 1 - d d^T). L is the orbital part m d x (v - V) plus the particles' own
// spins (2/5) m r^2 w. Members: particles with member[i] != 0 (at least one).
RemnantRotation remnant_rotation(const Particles& p, const std::vector<std::uint8_t>& member);
// The same over the members' indices (ascending: the sums run in the same order as the mask version's), in
// time proportional to their number: many small bodies cost one pass over the particles, not one each.
RemnantRotation remnant_rotation(const Particles& p, const std::vector<std::size_t>& members);

} // namespace rubble
