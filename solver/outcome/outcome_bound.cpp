#include "solver/outcome/outcome_bound.hpp"

#include <stdexcept>

namespace rubble {

RemnantGrowth remnant_grow(const Particles& p, const std::vector<std::uint8_t>& seed,
                           const std::vector<std::uint8_t>& candidate, int max_iterations,
                           const std::vector<std::uint8_t>* initial) {
  const std::size_t n = p.size();
  if (seed.size() != n || candidate.size() != n || (initial && initial->size() != n))
    throw std::invalid_argument("remnant_grow: masks and particles differ in size");
  RemnantGrowth g;
  g.member = seed;
  if (initial)
    for (std::size_t i = 0; i < n; ++i)
      if ((*initial)[i] && candidate[i]) g.member[i] = 1;

  // Indices of the particles whose membership can change.
  std::vector<std::size_t> tested;
  for (std::size_t i = 0; i < n; ++i)
    if (candidate[i] && !seed[i]) tested.push_back(i);

  std::vector<std::uint8_t> next;
  while (g.iterations < max_iterations) {
    ++g.iterations;
    // Mass, mass-weighted position and momentum of the current remnant.
    double M = 0.0;
    Vec3 MX = Vec3::Zero(), MV = Vec3::Zero();
    for (std::size_t i = 0; i < n; ++i) {
      if (!g.member[i]) continue;
      M += p.mass[i];
      MX += p.mass[i] * p.pos.get(i);
      MV += p.mass[i] * p.vel.get(i);
    }
    next = g.member;
    int changed = 0;
    for (const std::size_t i : tested) {
      const double m = p.mass[i];
      const Vec3 x = p.pos.get(i), v = p.vel.get(i);
      // The remnant without particle i, so that joining and leaving are judged by the same rule.
      double M_rest = M;
      Vec3 MX_rest = MX, MV_rest = MV;
      if (g.member[i]) {
        M_rest -= m;
        MX_rest -= m * x;
        MV_rest -= m * v;
      }
      bool bound = false;
      if (M_rest > 0.0) {
        const double d = (x - MX_rest / M_rest).norm();
        const double v2 = (v - MV_rest / M_rest).squaredNorm();
        // E <= 0 divided by mu > 0: 0.5 v^2 <= G (m + M') / d, written without dividing by d.
        bound = 0.5 * v2 * d <= kGravitationalConstant * (m + M_rest);
      }
      if (bound != static_cast<bool>(g.member[i])) {
        next[i] = bound ? 1 : 0;
        ++changed;
      }
    }
    g.member.swap(next);
    if (changed == 0) {
      g.converged = true;
      break;
    }
  }
  return g;
}

} // namespace rubble
