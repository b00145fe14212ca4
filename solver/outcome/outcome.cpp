#include "solver/outcome/outcome.hpp"

#include "solver/outcome/outcome_bound.hpp"
#include "solver/outcome/outcome_clumps.hpp"
#include "solver/outcome/outcome_provenance.hpp"
#include "solver/outcome/outcome_seeds.hpp"
#include "solver/outcome/outcome_shape.hpp"

#include <algorithm>
#include <optional>

namespace rubble {
namespace {

// Outcome::fragment and Outcome::fragments from the LR, the SLR and the clumps of what they left.
void fragments_fill(const Particles& p, const std::vector<std::uint8_t>& lr,
                    const std::vector<std::uint8_t>* slr, const Clumps& rest, Outcome& out) {
  const std::size_t n = p.size();
  std::vector<int> order(static_cast<std::size_t>(rest.count()));
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return rest.mass[a] > rest.mass[b]; });
  std::vector<std::int32_t> id_of_clump(order.size());
  for (std::size_t r = 0; r < order.size(); ++r) id_of_clump[order[r]] = static_cast<std::int32_t>(2 + r);
  out.fragment.assign(n, 0);
  int n_ids = slr ? 2 + rest.count() : 1;
  for (std::size_t i = 0; i < n; ++i)
    out.fragment[i] = lr[i]                                         ? 0
                      : (slr && (*slr)[i])                          ? 1
                      : i < rest.label.size() && rest.label[i] >= 0 ? id_of_clump[rest.label[i]]
                                                                    : 0;
  // Each fragment's members in one pass (ascending indices), then each fragment over its own members only.
  std::vector<std::vector<std::size_t>> members(static_cast<std::size_t>(n_ids));
  for (std::size_t i = 0; i < n; ++i) members[out.fragment[i]].push_back(i);
  for (const auto& idx : members) {
    if (idx.size() == 1) ++out.n_single_particles;
    if (idx.size() < 2) continue;
    Fragment g;
    for (const std::size_t i : idx) {
      g.mass_kg += p.mass[i];
      g.position += p.mass[i] * p.pos.get(i);
      g.velocity += p.mass[i] * p.vel.get(i);
    }
    g.n = static_cast<int>(idx.size());
    g.position /= g.mass_kg;
    g.velocity /= g.mass_kg;
    g.spin_period_h = remnant_rotation(p, idx).spin_period_h;
    out.fragments.push_back(g);
  }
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
  const Clumps rest = second ? clumps_label(pairs, p.mass, left) : Clumps{};
  out.n_fragments = 1 + (second ? 1 + rest.count() : 0);
  fragments_fill(p, first.member, second ? &second->member : nullptr, rest, out);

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
