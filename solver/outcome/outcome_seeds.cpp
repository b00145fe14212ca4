#include "solver/outcome/outcome_seeds.hpp"

#include <algorithm>
#include <numeric>
#include <utility>

namespace rubble {
namespace {

// Mass and mass-weighted mean squared distance from the centre of mass: the order of the grown remnants
// (heavier first, then more compact).
struct RemnantRank {
  double mass = 0.0;
  double rms2 = 0.0;
  bool better_than(const RemnantRank& o) const {
    if (mass != o.mass) return mass > o.mass;
    return rms2 < o.rms2;
  }
};

RemnantRank remnant_rank(const Particles& p, const std::vector<std::uint8_t>& member) {
  RemnantRank r;
  Vec3 MX = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!member[i]) continue;
    r.mass += p.mass[i];
    MX += p.mass[i] * p.pos.get(i);
  }
  if (r.mass <= 0.0) return r;
  const Vec3 X = MX / r.mass;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (member[i]) r.rms2 += p.mass[i] * (p.pos.get(i) - X).squaredNorm();
  r.rms2 /= r.mass;
  return r;
}

// Core seed of the mask: the anchor (deepest local potential; ties: nearer the mask's centre of mass, then
// the lower index) as the seed, and the anchor with its kCoreNeighbours nearest particles as the first
// remnant.
std::pair<std::vector<std::uint8_t>, std::vector<std::uint8_t>>
core_seed(const Particles& p, const std::vector<std::uint8_t>& mask, const std::vector<double>& phi) {
  const std::size_t n = p.size();
  double M = 0.0;
  Vec3 MX = Vec3::Zero();
  std::vector<std::size_t> members;
  for (std::size_t i = 0; i < n; ++i)
    if (mask[i]) {
      members.push_back(i);
      M += p.mass[i];
      MX += p.mass[i] * p.pos.get(i);
    }
  const Vec3 X = MX / M;
  std::size_t anchor = members.front();
  double anchor_d2 = (p.pos.get(anchor) - X).squaredNorm();
  for (const std::size_t i : members) {
    const double d2 = (p.pos.get(i) - X).squaredNorm();
    if (phi[i] > phi[anchor] || (phi[i] == phi[anchor] && d2 < anchor_d2)) {
      anchor = i;
      anchor_d2 = d2;
    }
  }
  std::vector<std::pair<double, std::size_t>> by_distance;
  by_distance.reserve(members.size());
  for (const std::size_t i : members)
    by_distance.emplace_back((p.pos.get(i) - p.pos.get(anchor)).squaredNorm(), i);
  const std::size_t k = std::min<std::size_t>(by_distance.size(), kCoreNeighbours + 1);
  std::nth_element(by_distance.begin(), by_distance.begin() + (k - 1), by_distance.end());
  std::vector<std::uint8_t> seed(n, 0), initial(n, 0);
  seed[anchor] = 1;
  for (std::size_t q = 0; q < k; ++q) initial[by_distance[q].second] = 1;
  initial[anchor] = 1;
  return {std::move(seed), std::move(initial)};
}

} // namespace

std::vector<double> local_potential(const Particles& p, const std::vector<std::uint8_t>& mask) {
  // The pair search runs on the masked particles only (for the second remnant, what the first one left).
  std::vector<std::size_t> index;
  Vec3Array pos;
  std::vector<double> radius;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (mask[i]) {
      index.push_back(i);
      pos.push_back(p.pos.get(i));
      radius.push_back(p.radius[i]);
    }
  std::vector<double> phi(p.size(), 0.0);
  for (const auto& [a, b] : touching_pairs_find(pos, radius, kSeedDensityReach - 1.0)) {
    const std::size_t i = index[a], j = index[b];
    const double d = (p.pos.get(i) - p.pos.get(j)).norm();
    if (d <= 0.0) continue;
    phi[i] += p.mass[j] / d;
    phi[j] += p.mass[i] / d;
  }
  return phi;
}

std::vector<int> remnant_seed_candidates(const Particles& p, const Clumps& clumps,
                                         const std::vector<std::uint8_t>& mask, std::vector<double>& phi) {
  std::vector<int> candidates;
  const int best = clumps.heaviest();
  if (best < 0) return candidates;
  const double threshold = kSeedMassFraction * clumps.mass[best];
  for (int c = 0; c < clumps.count(); ++c)
    if (c == best || clumps.mass[c] > threshold) candidates.push_back(c);
  if (static_cast<int>(candidates.size()) <= kSeedCandidatesMax) return candidates;

  // Too many (a dispersed end state): keep the heaviest, among equally heavy ones those in the most crowded
  // surroundings (per clump, its member of deepest local potential; exact ties: that member's index).
  if (phi.empty()) phi = local_potential(p, mask);
  const std::size_t n = p.size();
  std::vector<std::pair<double, std::size_t>> depth(clumps.count(), {-1.0, n});
  for (std::size_t i = 0; i < n; ++i) {
    const int c = clumps.label[i];
    if (c < 0) continue;
    auto& d = depth[c];
    if (phi[i] > d.first || (phi[i] == d.first && i < d.second)) d = {phi[i], i};
  }
  auto first = [&](int a, int b) {
    if (clumps.mass[a] != clumps.mass[b]) return clumps.mass[a] > clumps.mass[b];
    if (depth[a].first != depth[b].first) return depth[a].first > depth[b].first;
    return depth[a].second < depth[b].second;
  };
  std::nth_element(candidates.begin(), candidates.begin() + (kSeedCandidatesMax - 1), candidates.end(),
                   first);
  candidates.resize(kSeedCandidatesMax);
  std::sort(candidates.begin(), candidates.end());
  return candidates;
}

std::optional<RemnantGrowth> remnant_grow_best(const Particles& p, const std::vector<ParticlePair>& pairs,
                                               const std::vector<std::uint8_t>& mask, int max_iterations) {
  const Clumps clumps = clumps_label(pairs, p.mass, mask);
  std::vector<double> phi;
  const std::vector<int> candidates = remnant_seed_candidates(p, clumps, mask, phi);
  std::optional<RemnantGrowth> best;
  RemnantRank best_rank;
  auto consider = [&](RemnantGrowth g) {
    const RemnantRank rank = remnant_rank(p, g.member);
    if (!best || rank.better_than(best_rank)) {
      best_rank = rank;
      best = std::move(g);
    }
  };
  std::vector<std::uint8_t> seed(p.size(), 0);
  for (const int c : candidates) {
    for (std::size_t i = 0; i < p.size(); ++i) seed[i] = clumps.label[i] == c;
    consider(remnant_grow(p, seed, mask, max_iterations));
  }
  if (candidates.empty()) return best;
  const int heaviest = clumps.heaviest();
  int heaviest_count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) heaviest_count += clumps.label[i] == heaviest;
  if (heaviest_count <= kCoreNeighbours) {
    if (phi.empty()) phi = local_potential(p, mask);
    const auto [core, initial] = core_seed(p, mask, phi);
    consider(remnant_grow(p, core, mask, max_iterations, &initial));
  }
  return best;
}

} // namespace rubble
