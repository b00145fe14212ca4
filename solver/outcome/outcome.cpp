#include "solver/outcome/outcome.hpp"

#include "solver/outcome/outcome_bound.hpp"
#include "solver/outcome/outcome_clumps.hpp"
#include "solver/outcome/outcome_provenance.hpp"
#include "solver/outcome/outcome_seeds.hpp"
#include "solver/outcome/outcome_shape.hpp"

#include <optional>

namespace rubble {

Outcome outcome_compute(const Particles& p, const TargetOrigins& origins, const OutcomeOptions& opt) {
  const std::size_t n = p.size();
  Outcome out;
  out.M_tot = p.total_mass();
  out.in_LR.assign(n, 0);
  if (n == 0) {
    outcome_provenance_fill(p, origins, out);
    return out;
  }

  // Contacts are found once; the SLR and fragment counts reuse them on the particles that are left.
  const std::vector<ParticlePair> pairs = touching_pairs_find(p.pos, p.radius, opt.touch_tolerance);
  std::vector<std::uint8_t> left(n, 1);

  // Largest remnant: the heaviest of the remnants grown by the bound test from the seed candidates (every
  // clump heavier than half the heaviest, outcome_seeds.hpp); then the same procedure on what it left. The
  // second one can still end up heavier (its seeds are the clumps left over): the heavier of the two is the
  // LR.
  RemnantGrowth first = *remnant_grow_best(p, pairs, left, opt.max_bound_iterations);
  for (std::size_t i = 0; i < n; ++i)
    if (first.member[i]) left[i] = 0;
  std::optional<RemnantGrowth> second;
  if (auto grown = remnant_grow_best(p, pairs, left, opt.max_bound_iterations)) {
    second = std::move(grown);
    for (std::size_t i = 0; i < n; ++i)
      if (second->member[i]) left[i] = 0;
  }
  auto mass_of = [&](const RemnantGrowth& g) {
    double m = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      if (g.member[i]) m += p.mass[i];
    return m;
  };
  if (second && mass_of(*second) > mass_of(first)) std::swap(first, *second);

  out.in_LR = first.member;
  out.bound_iterations = first.iterations;
  out.bound_converged = first.converged && (!second || second->converged);
  for (std::size_t i = 0; i < n; ++i) {
    if (first.member[i]) {
      ++out.n_LR;
      out.M_LR += p.mass[i];
      if (p.body[i] == static_cast<std::int32_t>(Body::Projectile)) out.M_proj_in_LR += p.mass[i];
    } else if (second && second->member[i]) {
      ++out.n_SLR;
      out.M_SLR += p.mass[i];
    }
  }
  out.n_fragments = 1 + (second ? 1 + clumps_label(pairs, p.mass, left).count() : 0);

  if (out.M_tot > 0.0) {
    out.M_LR_over_M_tot = out.M_LR / out.M_tot;
    out.M_SLR_over_M_tot = out.M_SLR / out.M_tot;
  }
  if (out.M_LR > 0.0) {
    const RemnantRotation rot = remnant_rotation(p, out.in_LR);
    out.LR_spin_period_h = rot.spin_period_h;
    out.LR_axis_ratio_b_over_a = rot.b_over_a;
    out.LR_axis_ratio_c_over_a = rot.c_over_a;
  }
  outcome_provenance_fill(p, origins, out);
  return out;
}

} // namespace rubble
