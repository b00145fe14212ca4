// Growth of a remnant by gravitationally bound material (METHOD 6): two-body orbital energy of each particle
// relative to the remnant as a point mass, iterated until no particle joins or leaves.
#pragma once

#include "solver/core/particles.hpp"
#include "solver/core/physics.hpp"

#include <cstdint>
#include <vector>

namespace rubble {

constexpr double kGravitationalConstant = physics::G; // solver/core/physics.hpp

struct RemnantGrowth {
  std::vector<std::uint8_t> member; // per particle: 1 if in the remnant
  int iterations = 0;               // passes over the candidates, the last one being the one with no change
  bool converged = false;           // false if max_iterations passes still changed membership
};

// Starts from `seed` (which always stays) and tests every candidate particle not in the seed, per particle,
// against the current remnant without that particle: M' = M - m_i, and the centre of mass and velocity of
// the remnant without i. It is bound when E = 0.5 mu v^2 - G m M' / d <= 0 with mu = m M' / (m + M'),
// v = |v_i - V'|, d = |x_i - X'|. All candidates of one pass are judged against the same remnant (the one
// from the previous pass), so the result does not depend on particle order.
// `initial` (optional) adds particles to the first pass's remnant that, unlike the seed, may leave again.
RemnantGrowth remnant_grow(const Particles& p, const std::vector<std::uint8_t>& seed,
                           const std::vector<std::uint8_t>& candidate, int max_iterations,
                           const std::vector<std::uint8_t>* initial = nullptr);

} // namespace rubble
