#include "solver/outcome/outcome.hpp"

#include "solver/outcome/outcome_bound.hpp"
#include "solver/outcome/outcome_clumps.hpp"
#include "solver/outcome/outcome_provenance.hpp"
#include "solver/outcome/outcome_shape.hpp"

#include <optional>

namespace rubble {
namespace {

// Mask of the heaviest clump among the particles in `mask`; nullopt if the mask is empty.
std::optional<std::vector<std::uint8_t>> clump_heaviest_mask(const std::vector<ParticlePair>& pairs,
                                                             const Particles& p,
                                                             const std::vector<std::uint8_t>& mask) {
  const Clumps clumps = clumps_label(pairs, p.mass, mask);
  const int best = clumps.heaviest();
  if (best < 0) return std::nullopt;
  std::vector<std::uint8_t> seed(p.size(), 0);
  for (std::size_t i = 0; i < p.size(); ++i) seed[i] = clumps.label[i] == best;
  return seed;
}

} // namespace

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

  // Largest remnant: heaviest clump plus everything bound to it; then the same procedure on what it left.
  // In a super-catastrophic outcome the second one can end up heavier (a small clump gathering much loose
  // bound material): the heavier of the two grown remnants is the LR.
  RemnantGrowth first = remnant_grow(p, *clump_heaviest_mask(pairs, p, left), left, opt.max_bound_iterations);
  for (std::size_t i = 0; i < n; ++i)
    if (first.member[i]) left[i] = 0;
  std::optional<RemnantGrowth> second;
  if (const auto seed = clump_heaviest_mask(pairs, p, left)) {
    second = remnant_grow(p, *seed, left, opt.max_bound_iterations);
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
