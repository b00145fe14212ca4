// Outcome analysis (METHOD 6) on hand-made configurations whose answer is known exactly.
#include "solver/outcome/outcome.hpp"
#include "solver/outcome/outcome_bound.hpp"
#include "solver/outcome/outcome_clumps.hpp"
#include "solver/outcome/outcome_seeds.hpp"
#include "solver/outcome/outcome_shape.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <ctime>
#include <gtest/gtest.h>
#include <numbers>
#include <numeric>
#include <random>
#include <set>

namespace rubble {
namespace {

constexpr double kG = kGravitationalConstant;
constexpr double kRadius = 40.0;                                               // m, study-like
constexpr double kMass = 2000.0 * 4.0 / 3.0 * std::numbers::pi * 40 * 40 * 40; // kg, one grain at 2000 kg/m^3
// Lattice spacing: surface gap 0.008 r, inside the default touch tolerance 0.01 (r_i + r_j) = 0.02 r.
constexpr double kSpacing = 2.0 * kRadius * 1.004;

void particle_add(Particles& p, const Vec3& x, const Vec3& v, double m = kMass, double r = kRadius,
                  Body body = Body::Target) {
  const std::size_t i = p.size();
  p.pos.push_back(x);
  p.vel.push_back(v);
  p.spin.push_back(Vec3::Zero());
  p.mass.push_back(m);
  p.radius.push_back(r);
  p.body.push_back(static_cast<std::int32_t>(body));
  // Target and projectile particles are numbered separately, as in their own piles: one more than the
  // last particle of the same body (found from the back, O(1) while bodies are added in blocks).
  std::int32_t origin = 0;
  for (std::size_t j = i; j-- > 0;)
    if (p.body[j] == static_cast<std::int32_t>(body)) {
      origin = p.origin[j] + 1;
      break;
    }
  p.origin.push_back(origin);
}

// Simple cubic lattice of touching grains inside a sphere of radius R about c, all moving with v.
// Returns the indices added.
std::vector<std::size_t> ball_add(Particles& p, const Vec3& c, double R, const Vec3& v) {
  std::vector<std::size_t> added;
  const int k = static_cast<int>(R / kSpacing) + 1;
  for (int i = -k; i <= k; ++i)
    for (int j = -k; j <= k; ++j)
      for (int l = -k; l <= k; ++l) {
        const Vec3 d = kSpacing * Vec3(i, j, l);
        if (d.norm() > R) continue;
        added.push_back(p.size());
        particle_add(p, c + d, v);
      }
  return added;
}

double mass_of(const Particles& p, const std::vector<std::size_t>& idx) {
  double m = 0.0;
  for (std::size_t i : idx) m += p.mass[i];
  return m;
}

// Origins for all target particles, from their current positions relative to the target's COM.
TargetOrigins origins_of(const Particles& p) {
  Vec3Array rel;
  Vec3 X = Vec3::Zero();
  double M = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == 0) {
      X += p.mass[i] * p.pos.get(i);
      M += p.mass[i];
    }
  X /= M;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.body[i] == 0) rel.push_back(p.pos.get(i) - X);
  return target_origins_compute(rel);
}

TEST(Clumps, GridPairsEqualBruteForce) {
  // Random radii and positions, plus far outliers that stretch the bounding box (the sparse grid must not
  // care).
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> pos(-600.0, 600.0), rad(20.0, 45.0);
  Particles p;
  for (int i = 0; i < 3000; ++i)
    particle_add(p, Vec3(pos(rng), pos(rng), pos(rng)), Vec3::Zero(), kMass, rad(rng));
  particle_add(p, Vec3(1e9, -3e9, 2e8), Vec3::Zero());
  particle_add(p, Vec3(1e9 + 70.0, -3e9, 2e8), Vec3::Zero());
  const double tol = 0.01;
  std::set<ParticlePair> brute;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = (p.pos.get(i) - p.pos.get(j)).norm();
      if (d - (p.radius[i] + p.radius[j]) < tol * (p.radius[i] + p.radius[j]))
        brute.emplace(static_cast<std::int32_t>(i), static_cast<std::int32_t>(j));
    }
  const auto pairs = touching_pairs_find(p.pos, p.radius, tol);
  const std::set<ParticlePair> grid(pairs.begin(), pairs.end());
  EXPECT_EQ(grid.size(), pairs.size()); // no pair found twice
  EXPECT_EQ(grid, brute);
  EXPECT_GT(brute.size(), 1000u); // the configuration really has contacts to find
  EXPECT_TRUE(grid.count({3000, 3001}));
}

TEST(Clumps, TouchToleranceIsTheThreshold) {
  // Two grains flying apart fast (never bound), with a surface gap just inside / outside the tolerance.
  for (const double f : {0.99, 1.01}) {
    Particles p;
    const double gap = f * 0.01 * 2.0 * kRadius;
    particle_add(p, Vec3::Zero(), Vec3(-10, 0, 0));
    particle_add(p, Vec3(2 * kRadius + gap, 0, 0), Vec3(10, 0, 0));
    const Outcome o = outcome_compute(p, origins_of(p));
    EXPECT_EQ(o.n_fragments, f < 1 ? 1 : 2) << f;
    EXPECT_EQ(o.n_LR, f < 1 ? 2 : 1) << f;
  }
}

TEST(Outcome, TwoSeparateClumpsFarApartUnbound) {
  Particles p;
  const auto a = ball_add(p, Vec3::Zero(), 6 * kRadius, Vec3::Zero());
  // Smaller clump 1000 km away, receding at 5 m/s: escape speed there is ~1e-4 m/s.
  const auto b = ball_add(p, Vec3(1e6, 2e5, 0), 4 * kRadius, Vec3(5, 0, 0));
  // Two of A's grains are projectile material.
  p.body[a[0]] = p.body[a[1]] = static_cast<std::int32_t>(Body::Projectile);
  p.origin[a[0]] = 0;
  p.origin[a[1]] = 1;
  for (std::size_t i = 0, t = 0; i < p.size(); ++i)
    if (p.body[i] == 0) p.origin[i] = static_cast<std::int32_t>(t++);
  ASSERT_GT(a.size(), b.size());

  const Outcome o = outcome_compute(p, origins_of(p));
  EXPECT_EQ(o.n_LR, static_cast<int>(a.size()));
  for (std::size_t i : a) EXPECT_TRUE(o.in_LR[i]);
  for (std::size_t i : b) EXPECT_FALSE(o.in_LR[i]);
  EXPECT_DOUBLE_EQ(o.M_LR, mass_of(p, a));
  EXPECT_DOUBLE_EQ(o.M_SLR, mass_of(p, b));
  EXPECT_EQ(o.n_SLR, static_cast<int>(b.size()));
  EXPECT_EQ(o.n_fragments, 2);
  EXPECT_DOUBLE_EQ(o.M_proj_in_LR, 2 * kMass);
  EXPECT_DOUBLE_EQ(o.M_LR_over_M_tot, o.M_LR / p.total_mass());
  EXPECT_EQ(o.bound_iterations, 1); // nothing to join: the first pass already changes nothing
  EXPECT_TRUE(o.bound_converged);
}

TEST(Outcome, EveryParticleHasAFragmentAndTheListAddsUp) {
  // The LR ball, the SLR ball, a receding pair and three lone grains far apart: fragments 0 (LR), 1 (SLR), 2
  // (the pair), 3-5 (singles). The listed ones (2 or more particles) carry their mass, centre of mass and
  // velocity; with the singles they make n_fragments and the total mass.
  Particles p;
  const auto a = ball_add(p, Vec3::Zero(), 6 * kRadius, Vec3::Zero());
  const auto b = ball_add(p, Vec3(1e6, 0, 0), 4 * kRadius, Vec3(5, 0, 0));
  particle_add(p, Vec3(0, 1e6, 0), Vec3(0, 3, 0));
  particle_add(p, Vec3(0, 1e6 + 2 * kRadius, 0), Vec3(0, 3, 0)); // touching the one before: a pair
  for (int k = 0; k < 3; ++k) particle_add(p, Vec3(0, 0, 1e6 * (k + 1)), Vec3(0, 0, 4));
  for (std::size_t i = 0; i < p.size(); ++i) p.origin[i] = static_cast<std::int32_t>(i);
  const Outcome o = outcome_compute(p, origins_of(p));
  ASSERT_EQ(o.fragment.size(), p.size());
  for (std::size_t i : a) EXPECT_EQ(o.fragment[i], 0);
  for (std::size_t i : b) EXPECT_EQ(o.fragment[i], 1);
  const std::size_t pair = a.size() + b.size();
  EXPECT_EQ(o.fragment[pair], 2);
  EXPECT_EQ(o.fragment[pair + 1], 2);
  EXPECT_EQ(o.n_fragments, 6);
  EXPECT_EQ(o.n_single_particles, 3);
  ASSERT_EQ(o.fragments.size(), 3u);
  EXPECT_DOUBLE_EQ(o.fragments[0].mass_kg, o.M_LR);
  EXPECT_DOUBLE_EQ(o.fragments[1].mass_kg, o.M_SLR);
  EXPECT_EQ(o.fragments[2].n, 2);
  EXPECT_NEAR(o.fragments[2].position.y(), 1e6 + kRadius, 1e-6);
  EXPECT_NEAR(o.fragments[2].velocity.y(), 3.0, 1e-12);
  EXPECT_NEAR(o.fragments[1].velocity.x(), 5.0, 1e-12);
  double listed = 0;
  for (const auto& f : o.fragments) listed += f.mass_kg;
  EXPECT_NEAR(listed + 3 * kMass, p.total_mass(), 1e-9 * p.total_mass());
}

TEST(Outcome, FastShellIsNotInTheRemnant) {
  Particles p;
  const auto core = ball_add(p, Vec3::Zero(), 8 * kRadius, Vec3::Zero());
  const double M = mass_of(p, core);
  // 200 non-touching grains on a sphere of radius 3 R, moving radially out at 10x the escape speed
  // (0.28 m/s). Neighbours >= 3 r apart then separate at >= 0.12 m/s, while the two-grain escape speed at
  // 3 r is 0.035 m/s (40 m grains have a surface escape speed of ~5 cm/s), so no two shell grains are bound.
  const double Rs = 24 * kRadius;
  const double v = 10.0 * std::sqrt(2.0 * kG * (M + kMass) / Rs);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss;
  std::vector<std::size_t> shell;
  while (shell.size() < 200) {
    const Vec3 u = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
    bool clear = true; // keep shell grains apart so each one is its own fragment
    for (std::size_t j : shell) clear = clear && (p.pos.get(j) - Rs * u).norm() > 3 * kRadius;
    if (!clear) continue;
    shell.push_back(p.size());
    particle_add(p, Rs * u, v * u);
  }
  const Outcome o = outcome_compute(p, origins_of(p));
  for (std::size_t i : shell) EXPECT_FALSE(o.in_LR[i]);
  EXPECT_EQ(o.n_LR, static_cast<int>(core.size()));
  EXPECT_DOUBLE_EQ(o.M_LR, M);
  EXPECT_DOUBLE_EQ(o.M_SLR, kMass); // the shell grains diverge: none is bound to another
  EXPECT_EQ(o.n_fragments, 1 + 200);
}

TEST(Outcome, SlowBoundSatelliteJoinsTheRemnant) {
  Particles p;
  const auto core = ball_add(p, Vec3::Zero(), 8 * kRadius, Vec3::Zero());
  const double M = mass_of(p, core);
  // Circular two-body orbit at 4 R, far from touching: E = -G m M / (2 d) < 0.
  const double d = 32 * kRadius;
  const Vec3 x(d / std::sqrt(2.0), 0, d / std::sqrt(2.0));
  particle_add(p, x, Vec3(0, std::sqrt(kG * (M + kMass) / d), 0));
  const Outcome o = outcome_compute(p, origins_of(p));
  EXPECT_TRUE(o.in_LR.back());
  EXPECT_EQ(o.n_LR, static_cast<int>(core.size()) + 1);
  EXPECT_DOUBLE_EQ(o.M_LR, M + kMass);
  EXPECT_EQ(o.M_SLR, 0.0);
  EXPECT_EQ(o.n_fragments, 1);
  EXPECT_EQ(o.bound_iterations, 2); // pass 1: the satellite joins; pass 2: no change
}

TEST(Outcome, EscapeSpeedSeparatesBoundFromUnbound) {
  // The two-body escape speed from the remnant's COM: v_esc^2 = 2 G (M + m) / d. 1% either side decides.
  for (const double f : {0.99, 1.01}) {
    Particles p;
    const auto core = ball_add(p, Vec3::Zero(), 8 * kRadius, Vec3::Zero());
    const double M = mass_of(p, core);
    const Vec3 X = [&] {
      Vec3 s = Vec3::Zero();
      for (std::size_t i : core) s += p.mass[i] * p.pos.get(i);
      return Vec3(s / M);
    }();
    const Vec3 x(0, 20 * kRadius, 0);
    const double v_esc = std::sqrt(2.0 * kG * (M + kMass) / (x - X).norm());
    particle_add(p, x, f * v_esc * Vec3(0.6, 0.8, 0)); // direction does not matter for E
    const Outcome o = outcome_compute(p, origins_of(p));
    EXPECT_EQ(static_cast<bool>(o.in_LR.back()), f < 1.0) << f;
    EXPECT_EQ(o.n_fragments, f < 1.0 ? 1 : 2) << f;
  }
}

TEST(Outcome, BoundIterationJoinsAndLeaves) {
  // Seed: one heavy grain S (mass M) at rest. A (0.9 M) at distance D with u^2 = 3.4 G M / D is bound to S
  // (needs u^2 < 3.8 G M / D). C, a light grain at rest 10 D behind S, is bound to S alone but not to S + A:
  // relative to their COM it moves at 0.47 u, E/m = G M / D (0.38 - 0.18) > 0. So pass 1: A and C join,
  // pass 2: C leaves, pass 3: no change.
  const double M = 1e12, D = 1000.0;
  const double u = std::sqrt(3.4 * kG * M / D);
  Particles p;
  particle_add(p, Vec3::Zero(), Vec3::Zero(), M, 50.0);
  particle_add(p, Vec3(D, 0, 0), Vec3(0, u, 0), 0.9 * M, 50.0);
  particle_add(p, Vec3(-10 * D, 0, 0), Vec3::Zero(), 1e3, 1.0);
  const Outcome o = outcome_compute(p, origins_of(p));
  EXPECT_TRUE(o.in_LR[0]);
  EXPECT_TRUE(o.in_LR[1]);
  EXPECT_FALSE(o.in_LR[2]);
  EXPECT_EQ(o.bound_iterations, 3);
  EXPECT_TRUE(o.bound_converged);
  EXPECT_DOUBLE_EQ(o.M_LR, 1.9 * M);
  EXPECT_DOUBLE_EQ(o.M_SLR, 1e3);
  EXPECT_EQ(o.n_fragments, 2);
}

TEST(Outcome, IterationLimitIsReported) {
  // Same scene with one pass allowed: the iteration has not finished.
  const double M = 1e12, D = 1000.0;
  Particles p;
  particle_add(p, Vec3::Zero(), Vec3::Zero(), M, 50.0);
  particle_add(p, Vec3(D, 0, 0), Vec3(0, std::sqrt(3.4 * kG * M / D), 0), 0.9 * M, 50.0);
  particle_add(p, Vec3(-10 * D, 0, 0), Vec3::Zero(), 1e3, 1.0);
  OutcomeOptions opt;
  opt.max_bound_iterations = 1;
  const Outcome o = outcome_compute(p, origins_of(p), opt);
  EXPECT_EQ(o.bound_iterations, 1);
  EXPECT_FALSE(o.bound_converged);
}

TEST(Outcome, ProvenanceConservesMass) {
  // A target ball hit by a projectile ball: some target grains are flung away, the rest is one clump.
  Particles p;
  ball_add(p, Vec3::Zero(), 8 * kRadius, Vec3::Zero());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (std::size_t i = 0; i < p.size(); ++i)
    if (uni(rng) < 0.3) p.vel.set(i, 3.0 * p.pos.get(i).normalized()); // cleared below if interior
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.pos.get(i).norm() < 6 * kRadius) p.vel.set(i, Vec3::Zero());
  // Move the fast surface grains out of contact so they are free material.
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.vel.get(i).norm() > 0) p.pos.set(i, 4.0 * p.pos.get(i));
  const TargetOrigins origins = [&] {
    Particles initial = p;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.vel.get(i).norm() > 0) initial.pos.set(i, 0.25 * p.pos.get(i));
    return origins_of(initial);
  }();
  const auto proj = ball_add(p, Vec3(0, 0, -4 * kRadius), 3 * kRadius, Vec3::Zero());
  for (std::size_t k = 0; k < proj.size(); ++k) {
    p.body[proj[k]] = 1;
    p.origin[proj[k]] = static_cast<std::int32_t>(k);
  }
  const Outcome o = outcome_compute(p, origins);
  double M_t = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) M_t += p.body[i] == 0 ? p.mass[i] : 0.0;
  double lon = 0, lon_lr = 0, lat = 0, lat_lr = 0;
  for (double m : o.lon_mass) lon += m;
  for (double m : o.lon_mass_in_LR) lon_lr += m;
  for (double m : o.lat_mass) lat += m;
  for (double m : o.lat_mass_in_LR) lat_lr += m;
  // Sums of ~1e3 equal terms: agreement to 1e-12 relative is rounding only.
  EXPECT_NEAR(lon, M_t, 1e-12 * M_t);
  EXPECT_NEAR(lat, M_t, 1e-12 * M_t);
  EXPECT_NEAR(lon_lr, o.M_LR - o.M_proj_in_LR, 1e-12 * M_t);
  EXPECT_NEAR(lat_lr, o.M_LR - o.M_proj_in_LR, 1e-12 * M_t);
  EXPECT_LT(o.M_LR - o.M_proj_in_LR, M_t); // some target material did leave
  EXPECT_GT(o.M_proj_in_LR, 0.0);
  for (int k = 0; k < kLongitudeBins; ++k) EXPECT_LE(o.lon_mass_in_LR[k], o.lon_mass[k]);
  EXPECT_EQ(o.lon_bin_edges_deg.front(), -180.0);
  EXPECT_EQ(o.lon_bin_edges_deg[1], -150.0);
  EXPECT_EQ(o.lon_bin_edges_deg.back(), 180.0);
}

TEST(Outcome, LongitudeBinsFollowTheirEdges) {
  // Grains of distinct masses at given original longitudes; the first (heaviest) one is the LR alone.
  const std::vector<double> lon{0.0, -180.0, -150.0, -150.000001, 29.999, 30.0, 179.9, 180.0};
  const std::vector<int> bin{6, 0, 1, 0, 6, 7, 11, 11};
  Particles p;
  TargetOrigins origins;
  for (std::size_t k = 0; k < lon.size(); ++k) {
    particle_add(p, Vec3(1e5 * static_cast<double>(k), 0, 0), Vec3(static_cast<double>(k), 0, 0),
                 kMass * (10.0 - static_cast<double>(k)));
    origins.longitude_deg.push_back(lon[k]);
    origins.latitude_deg.push_back(0.0);
  }
  const Outcome o = outcome_compute(p, origins);
  std::array<double, kLongitudeBins> expected{};
  for (std::size_t k = 0; k < lon.size(); ++k) expected[bin[k]] += p.mass[k];
  for (int k = 0; k < kLongitudeBins; ++k) {
    EXPECT_DOUBLE_EQ(o.lon_mass[k], expected[k]) << k;
    EXPECT_DOUBLE_EQ(o.lon_mass_in_LR[k], k == 6 ? p.mass[0] : 0.0) << k;
  }
}

TEST(Outcome, LatitudeBinsHoldEqualMassWithinOneParticle) {
  // A random ball of grains with unequal masses (0.5..1.5 m): every bin must hold M_t / 6 within the
  // largest grain mass, and the edges must be consistent with the binning.
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> uni(-1.0, 1.0), mass(0.5 * kMass, 1.5 * kMass);
  Particles p;
  const double R = 1000.0;
  while (p.size() < 5000) {
    const Vec3 x(uni(rng), uni(rng), uni(rng));
    if (x.norm() <= 1.0) particle_add(p, R * x, Vec3::Zero(), mass(rng), 1.0);
  }
  const TargetOrigins origins = origins_of(p);
  const Outcome o = outcome_compute(p, origins);
  const double M_t = p.total_mass();
  const double m_max = *std::max_element(p.mass.begin(), p.mass.end());
  EXPECT_EQ(o.lat_bin_edges_deg.front(), 0.0);
  EXPECT_EQ(o.lat_bin_edges_deg.back(), 90.0);
  std::array<double, kLatitudeBins> by_edges{};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double a = std::abs(origins.latitude_deg[p.origin[i]]);
    for (int k = 0; k < kLatitudeBins; ++k)
      if (a >= o.lat_bin_edges_deg[k] && a < o.lat_bin_edges_deg[k + 1]) by_edges[k] += p.mass[i];
  }
  for (int k = 0; k < kLatitudeBins; ++k) {
    EXPECT_LE(std::abs(o.lat_mass[k] - M_t / kLatitudeBins), m_max) << k;
    EXPECT_LT(o.lat_bin_edges_deg[k], o.lat_bin_edges_deg[k + 1]) << k;
    // No ties in random |latitude|: the edges reproduce the bins to rounding.
    EXPECT_NEAR(by_edges[k], o.lat_mass[k], 1e-12 * M_t) << k;
  }
  // For a uniform ball the equal-mass edges follow sin(edge) = k/6 in the cumulative mass of |z|/r:
  // the volume fraction with |sin(lat)| < s is s. Sampling noise with 5000 grains ~1% -> 2 deg is generous.
  for (int k = 1; k < kLatitudeBins; ++k)
    EXPECT_NEAR(o.lat_bin_edges_deg[k], std::asin(k / 6.0) * 180.0 / std::numbers::pi, 2.0) << k;
}

TEST(TargetOrigins, Conventions) {
  Vec3Array x;
  x.push_back(Vec3(2, 0, 0));  // faces the projectile coming from +x
  x.push_back(Vec3(0, 3, 0));  // +y: longitude +90
  x.push_back(Vec3(0, -3, 0)); // -90
  x.push_back(Vec3(-1, 0, 0)); // back side: +-180
  x.push_back(Vec3(0, 0, 5));  // north pole
  x.push_back(Vec3(1, 0, -1)); // 45 deg south
  x.push_back(Vec3(0, 0, 0));  // centre
  const TargetOrigins o = target_origins_compute(x);
  constexpr double eps = 1e-12; // degrees, rounding of atan2/asin
  EXPECT_NEAR(o.longitude_deg[0], 0.0, eps);
  EXPECT_NEAR(o.longitude_deg[1], 90.0, eps);
  EXPECT_NEAR(o.longitude_deg[2], -90.0, eps);
  EXPECT_NEAR(std::abs(o.longitude_deg[3]), 180.0, eps);
  EXPECT_NEAR(o.latitude_deg[0], 0.0, eps);
  EXPECT_NEAR(o.latitude_deg[4], 90.0, eps);
  EXPECT_NEAR(o.latitude_deg[5], -45.0, eps);
  EXPECT_EQ(o.latitude_deg[6], 0.0);
  // Projectile from +y: that side becomes longitude 0, +x becomes -90, and -y wraps to +-180.
  const TargetOrigins r = target_origins_compute(x, std::numbers::pi / 2);
  EXPECT_NEAR(r.longitude_deg[1], 0.0, eps);
  EXPECT_NEAR(r.longitude_deg[0], -90.0, eps);
  EXPECT_NEAR(std::abs(r.longitude_deg[2]), 180.0, eps);
  EXPECT_NEAR(r.longitude_deg[3], 90.0, eps);
}

TEST(Rotation, RigidlyRotatingBallHasItsPeriod) {
  Particles p;
  const Vec3 c(3e3, -2e3, 500.0), V0(0.3, -1.2, 0.05);
  const auto ball = ball_add(p, c, 10 * kRadius, Vec3::Zero());
  const double P_h = 4.5;
  const Vec3 omega = (2.0 * std::numbers::pi / (P_h * 3600.0)) * Vec3(1, -2, 3).normalized();
  for (std::size_t i : ball) {
    p.vel.set(i, V0 + omega.cross(p.pos.get(i) - c));
    p.spin.set(i, omega); // grains of a rigid body turn with it
  }
  const Outcome o = outcome_compute(p, origins_of(p));
  ASSERT_EQ(o.n_LR, static_cast<int>(ball.size()));
  // L = I omega holds exactly for a rigid body; only rounding of ~1e3-term sums remains.
  EXPECT_NEAR(o.LR_spin_period_h, P_h, 1e-9 * P_h);
  const RemnantRotation rot = remnant_rotation(p, o.in_LR);
  EXPECT_NEAR((rot.omega - omega).norm(), 0.0, 1e-9 * omega.norm());
}

TEST(Rotation, BallAtRestDoesNotRotate) {
  Particles p;
  ball_add(p, Vec3::Zero(), 6 * kRadius, Vec3(1, 2, 3));
  const Outcome o = outcome_compute(p, origins_of(p));
  EXPECT_TRUE(std::isinf(o.LR_spin_period_h));
  // A lattice ball is isotropic: cubic symmetry makes the inertia tensor a multiple of the identity.
  EXPECT_NEAR(o.LR_axis_ratio_b_over_a, 1.0, 1e-9);
  EXPECT_NEAR(o.LR_axis_ratio_c_over_a, 1.0, 1e-9);
}

TEST(Rotation, AxisRatiosOfARandomEllipsoid) {
  // 5000 grains uniformly at random inside an ellipsoid with semi-axes 2, 1.5, 1 km, turned by a random
  // rotation, all at rest (so all bound). Tolerance 3%: the sample variance of <x^2> over a uniform
  // ellipsoid gives a relative error 1.07 / sqrt(N) = 1.5% per squared axis, so ~1.1% on each ratio; the
  // grains' own (2/5) m r^2 (r from a 0.6 packing, 71 m) raises every squared axis by 0.005 km^2, a 0.2%
  // bias on c/a. 3% is ~2.5 sigma plus the bias, with the seed fixed.
  const double a = 2000.0, b = 1500.0, c = 1000.0;
  const int N = 5000;
  const double r = std::cbrt(0.6 * a * b * c / N);
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const Eigen::Matrix3d Q =
      Eigen::Quaterniond(Eigen::Vector4d(uni(rng), uni(rng), uni(rng), uni(rng)).normalized())
          .toRotationMatrix();
  Particles p;
  while (static_cast<int>(p.size()) < N) {
    const Vec3 u(uni(rng), uni(rng), uni(rng));
    if (u.squaredNorm() <= 1.0)
      particle_add(p, Q * Vec3(a * u.x(), b * u.y(), c * u.z()), Vec3::Zero(), kMass, r);
  }
  const Outcome o = outcome_compute(p, origins_of(p));
  ASSERT_EQ(o.n_LR, N);
  EXPECT_NEAR(o.LR_axis_ratio_b_over_a, b / a, 0.03 * b / a);
  EXPECT_NEAR(o.LR_axis_ratio_c_over_a, c / a, 0.03 * c / a);
}

// Process CPU time: robust to other jobs sharing the machine, unlike wall time.
double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

// A study-sized end state: a lattice ball of ~N_ball grains, every 10th grain flung out to 3x its radius
// with a radial speed, small random velocities on the rest.
Particles end_state_make(int n_ball, std::uint64_t seed) {
  Particles p;
  ball_add(p, Vec3::Zero(), kSpacing * std::cbrt(0.75 * n_ball / std::numbers::pi), Vec3::Zero());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (i % 10 == 0) {
      p.pos.set(i, 3.0 * p.pos.get(i));
      p.vel.set(i, 1e-3 * p.pos.get(i));
    } else {
      p.vel.set(i, 0.05 * Vec3(uni(rng), uni(rng), uni(rng)));
    }
  }
  return p;
}

TEST(Outcome, StudySizeIsFastEnoughForEarlyStopChecks) {
#ifndef NDEBUG
  GTEST_SKIP() << "timing is only meaningful in an optimised build";
#endif
  // 11000 grains, called every ~0.1 t_dyn by the early-stop rule: the brief asks for well under 50 ms.
  // Measured ~25e6 instructions per call (callgrind), i.e. ~10 ms; the 50 ms bound leaves room for a
  // loaded machine while still catching a super-linear step (an O(N^2) pair search is ~6e7 pair tests).
  const Particles p = end_state_make(11000, 4);
  const TargetOrigins origins = origins_of(p);
  outcome_compute(p, origins); // warm the allocator
  const int reps = 5;
  const double t0 = cpu_seconds();
  int n_LR = 0;
  for (int k = 0; k < reps; ++k) n_LR = outcome_compute(p, origins).n_LR;
  const double per_call = (cpu_seconds() - t0) / reps;
  RecordProperty("outcome_cpu_ms_N11000", std::to_string(1e3 * per_call));
  EXPECT_LT(per_call, 0.05);
  EXPECT_GT(n_LR, 9000); // the ball plus its bound ejecta
}

TEST(Outcome, LinearTimeOnALargeScene) {
#ifndef NDEBUG
  GTEST_SKIP() << "timing is only meaningful in an optimised build";
#endif
  // 1e5 grains, the brief's upper size. The pair search and every bound pass are O(N); an O(N^2) step
  // would need ~5e9 pair tests (> 20 s of CPU). Measured ~0.2-0.5 s; the bound is 5 s of CPU time.
  const Particles p = end_state_make(100000, 9);
  const TargetOrigins origins = origins_of(p);
  const double t0 = cpu_seconds();
  const Outcome o = outcome_compute(p, origins);
  const double s = cpu_seconds() - t0;
  RecordProperty("outcome_cpu_seconds_N1e5", std::to_string(s));
  EXPECT_LT(s, 5.0);
  EXPECT_GT(o.n_LR, 80000);
  EXPECT_TRUE(o.bound_converged);
}

} // namespace
} // namespace rubble

namespace rubble {
namespace {

TEST(OutcomeOrder, HeavierGrownRemnantIsTheLR) {
  // Clump A: 3 touching particles, alone. Clump B: 2 touching particles with 5 loose particles at rest nearby
  // (bound to it: at rest, so E = -G m M / d < 0); A flies off at 1 m/s, far above any escape speed here
  // (~1e-5 m/s). A is the heaviest clump, but B grown is heavier: B is the LR.
  Particles p;
  const double r = 1.0, m = 1e6;
  std::vector<Vec3> xs = {
      {-1e6, 0, 0}, {-1e6 + 2 * r, 0, 0}, {-1e6 + 4 * r, 0, 0}, {1e6, 0, 0}, {1e6 + 2 * r, 0, 0}};
  for (int k = 0; k < 5; ++k) xs.push_back({1e6 + 10.0 * r * (k + 1), 20.0 * r, 0});
  p.resize(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    p.pos.set(i, xs[i]);
    if (i < 3) p.vel.set(i, {-1.0, 0, 0});
    p.mass[i] = m;
    p.radius[i] = r;
    p.body[i] = static_cast<std::int32_t>(Body::Projectile); // no provenance needed
    p.origin[i] = static_cast<std::int32_t>(i);
  }
  const Outcome o = outcome_compute(p, TargetOrigins{});
  EXPECT_EQ(o.n_LR, 7); // exact: membership is discrete
  EXPECT_EQ(o.n_SLR, 3);
  EXPECT_DOUBLE_EQ(o.M_LR, 7 * m);
  EXPECT_DOUBLE_EQ(o.M_SLR, 3 * m);
  EXPECT_EQ(o.in_LR[0], 0);
  EXPECT_EQ(o.in_LR[3], 1);
  EXPECT_EQ(o.n_fragments, 2);
}

} // namespace
} // namespace rubble

namespace rubble {
namespace {

// Largest-remnant seed (docs/outcome.md, "Largest remnant"): a loose bound swarm whose largest clumps are
// tied pairs. Portable generator (splitmix64), so the configuration is the same on every platform.
class SplitMix {
public:
  explicit SplitMix(std::uint64_t seed) : state_(seed) {}
  double uniform() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }
  Vec3 direction() {
    const double z = 2.0 * uniform() - 1.0, phi = 2.0 * std::numbers::pi * uniform();
    const double s = std::sqrt(1.0 - z * z);
    return {s * std::cos(phi), s * std::sin(phi), z};
  }

private:
  std::uint64_t state_;
};

// n_loose non-touching grains (centres >= 2.5 r apart) uniformly in a ball of radius 12 r, random velocities
// up to 0.7 times the swarm's escape speed; then up to n_pairs of them get a touching partner moving with
// them.
Particles swarm_make(std::uint64_t seed, int n_loose = 40, int n_pairs = 12) {
  SplitMix rng(seed);
  const double r = 1.0, m = 1e6, Rs = 12.0 * r;
  Particles p;
  auto add = [&](const Vec3& x, const Vec3& v) {
    p.pos.push_back(x);
    p.vel.push_back(v);
    p.spin.push_back(Vec3::Zero());
    p.mass.push_back(m);
    p.radius.push_back(r);
    p.body.push_back(static_cast<std::int32_t>(Body::Projectile)); // no provenance needed
    p.origin.push_back(static_cast<std::int32_t>(p.origin.size()));
  };
  auto clear_of = [&](const Vec3& x, double d_min, std::size_t skip) {
    for (std::size_t j = 0; j < p.size(); ++j)
      if (j != skip && (p.pos.get(j) - x).norm() <= d_min) return false;
    return true;
  };
  for (int tries = 0; static_cast<int>(p.size()) < n_loose && tries < 100000; ++tries) {
    const double radial = Rs * std::cbrt(rng.uniform()); // one draw per statement: a fixed order
    const Vec3 x = radial * rng.direction();
    if (clear_of(x, 2.5 * r, p.size())) add(x, Vec3::Zero());
  }
  const double v_esc = std::sqrt(2.0 * kG * m * n_loose / Rs);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double speed = 0.7 * v_esc * std::cbrt(rng.uniform());
    p.vel.set(i, speed * rng.direction());
  }
  const std::size_t loose = p.size();
  for (int k = 0; k < n_pairs; ++k) {
    const std::size_t i = static_cast<std::size_t>(rng.uniform() * static_cast<double>(loose));
    const Vec3 x = p.pos.get(i) + 2.01 * r * rng.direction();
    if (clear_of(x, 2.1 * r, i)) add(x, p.vel.get(i));
  }
  return p;
}

// Physics version 1's rule, for comparison: seed = the heaviest clump (ties: lowest index), grown; the same
// on the rest; the heavier of the two. Returns the LR's particle count.
int lr_count_by_lowest_index_seed(const Particles& p) {
  const auto pairs = touching_pairs_find(p.pos, p.radius, 0.01);
  std::vector<std::uint8_t> left(p.size(), 1), seed(p.size());
  auto grow = [&] {
    const Clumps c = clumps_label(pairs, p.mass, left);
    for (std::size_t i = 0; i < p.size(); ++i) seed[i] = c.label[i] == c.heaviest();
    const RemnantGrowth g = remnant_grow(p, seed, left, 100);
    int count = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (g.member[i]) {
        left[i] = 0;
        ++count;
      }
    return count;
  };
  const int first = grow();
  return std::max(first, grow());
}

Particles particles_permuted(const Particles& p, const std::vector<std::size_t>& perm) {
  Particles q;
  q.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t j = perm[i];
    q.pos.set(i, p.pos.get(j));
    q.vel.set(i, p.vel.get(j));
    q.spin.set(i, p.spin.get(j));
    q.mass[i] = p.mass[j];
    q.radius[i] = p.radius[j];
    q.body[i] = p.body[j];
    q.origin[i] = p.origin[j];
  }
  return q;
}

TEST(OutcomeSeed, LooseSwarmIsOneRemnantWhicheverPairIsFirst) {
  // 40 loose grains plus 11 touching partners: pairs and one triple (two partners on one grain) are the
  // largest clumps. The whole swarm is bound (grown from the core seed or most pairs, everything joins), but
  // the triple, the old rule's seed, grows to 4 grains only, and what it takes leaves the rest too thin for
  // the second remnant: the old rule gives 4 of 51.
  const Particles p = swarm_make(3);
  ASSERT_EQ(p.size(), 51u);
  const Clumps clumps = clumps_label(touching_pairs_find(p.pos, p.radius, 0.01), p.mass,
                                     std::vector<std::uint8_t>(p.size(), 1));
  ASSERT_DOUBLE_EQ(clumps.mass[clumps.heaviest()], 3 * p.mass[0]); // a triple is the largest clump
  EXPECT_EQ(lr_count_by_lowest_index_seed(p), 4);
  const Outcome o = outcome_compute(p, TargetOrigins{});
  EXPECT_EQ(o.n_LR, 51);
  EXPECT_DOUBLE_EQ(o.M_LR_over_M_tot, 1.0);
  EXPECT_EQ(o.n_fragments, 1);
}

TEST(OutcomeSeed, RemnantIsInvariantUnderPermutation) {
  // The defect of the lowest-index rule: the same end state in another particle order gave another LR. Over
  // 40 swarms and 6 random orders each, the LR holds the same particles; the old rule's count changes with
  // the order for some of them (so the test can tell the rules apart).
  std::mt19937_64 rng(17);
  int old_rule_changed = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    const Particles p = swarm_make(seed);
    const Outcome o = outcome_compute(p, TargetOrigins{});
    const int old_count = lr_count_by_lowest_index_seed(p);
    bool old_changed = false;
    for (int k = 0; k < 6; ++k) {
      std::vector<std::size_t> perm(p.size());
      std::iota(perm.begin(), perm.end(), std::size_t{0});
      std::shuffle(perm.begin(), perm.end(), rng);
      const Particles q = particles_permuted(p, perm);
      const Outcome oq = outcome_compute(q, TargetOrigins{});
      ASSERT_EQ(oq.n_LR, o.n_LR) << "swarm " << seed << " order " << k;
      EXPECT_EQ(oq.M_LR, o.M_LR) << "swarm " << seed;
      EXPECT_EQ(oq.n_SLR, o.n_SLR) << "swarm " << seed;
      for (std::size_t i = 0; i < q.size(); ++i) ASSERT_EQ(oq.in_LR[i], o.in_LR[perm[i]]) << seed << " " << i;
      old_changed = old_changed || lr_count_by_lowest_index_seed(q) != old_count;
    }
    old_rule_changed += old_changed;
  }
  EXPECT_GT(old_rule_changed, 0);
}

TEST(OutcomeSeed, DispersedStateGrowsAtMostTheCapFromTheDensestGrains) {
  // 30 single grains crowded at rest (3 r apart) and 100 lone grains far apart and flying apart: every
  // particle is its own clump, all tied. Only kSeedCandidatesMax are grown, the ones in the crowd; the crowd
  // is the LR.
  Particles p;
  for (int k = 0; k < 100; ++k) particle_add(p, Vec3(1e5 * (k + 1), 0, 0), Vec3(k + 1.0, 0, 0));
  std::vector<std::size_t> crowd;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 6; ++j) {
      crowd.push_back(p.size());
      particle_add(p, Vec3(3 * kRadius * i, 3 * kRadius * j, 0), Vec3::Zero());
    }
  const std::vector<std::uint8_t> all(p.size(), 1);
  const Clumps clumps = clumps_label(touching_pairs_find(p.pos, p.radius, 0.01), p.mass, all);
  ASSERT_EQ(clumps.count(), 130);
  std::vector<double> phi;
  const std::vector<int> candidates = remnant_seed_candidates(p, clumps, all, phi);
  ASSERT_EQ(static_cast<int>(candidates.size()), kSeedCandidatesMax);
  for (const int c : candidates) EXPECT_GE(c, 100) << "a lone grain was chosen as a seed";
  const Outcome o = outcome_compute(p, origins_of(p));
  EXPECT_EQ(o.n_LR, 30);
  for (std::size_t i : crowd) EXPECT_TRUE(o.in_LR[i]);
}

} // namespace
} // namespace rubble
