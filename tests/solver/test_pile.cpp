// Rubble-pile builder: requested size, at rest, deterministic, cached, corrupted cache rebuilt.
#include "solver/contact/material.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/gravity/gravity.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/io/hdf5_io.hpp"
#include "solver/scene/pile_builder.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/solve.hpp"
#include "tests/solver/study_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <numbers>

namespace rubble {
namespace {

// The study's body scaled down: R = 1000 m, 2000 kg/m^3, N = 300 (fast enough for the default suite).
PileRequest small_request(std::uint64_t seed = 7) {
  const int n = 300;
  const double R = 1000.0, M = 2000.0 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  return {n, M / n, R * std::cbrt(0.6 / n), R, seed, 0};
}

const Pile& small_pile() {
  static const Pile pile = pile_build(small_request());
  return pile;
}

TEST(Pile, BulkRadiusAndDensityAsRequested) {
  const Pile& p = small_pile();
  // The builder rescales the collapsed pack to the requested bulk radius; the settle stage afterwards moves
  // particles by ~overlaps only, so 2% (the tolerance) is generous.
  EXPECT_NEAR(p.measure.bulk_radius, 1000.0, 20.0);
  EXPECT_NEAR(p.measure.bulk_density, 2000.0, 0.06 * 2000.0); // density ~ R^-3: 3 x 2%
  // A random pack of frictional spheres: between random loose (~0.55) and random close (~0.64) packing; a
  // small pile's surface lowers the measured value, so 0.45 bounds it below.
  EXPECT_GT(p.measure.packing_fraction, 0.45);
  EXPECT_LT(p.measure.packing_fraction, 0.70);
  // Centre of mass at the origin and at rest.
  Vec3 com = Vec3::Zero();
  for (std::size_t i = 0; i < p.particles.size(); ++i) com += p.particles.pos.get(i);
  EXPECT_LT(com.norm() / p.particles.size(), 1e-9 * 1000.0);
  EXPECT_EQ(p.measure.rms_speed, 0.0);
}

TEST(Pile, StaysAtRestForOneDynamicalTime) {
  const Pile& pile = small_pile();
  const Particles& p = pile.particles;
  // The study's material under the Coulomb law (Cundall-Strack): friction holds the pile where it is.
  Simulation sim(p, study_step_config(p, {.law = ContactLaw::coulomb()}, 10));
  const double t_dyn = 1.0 / std::sqrt(gravity::G * 2000.0);
  while (sim.time() < t_dyn) sim.block_advance();
  const PileMeasure after = pile_measure(sim.particles());
  // The criterion: RMS speed below 1% of the escape speed after one t_dyn.
  EXPECT_LT(after.rms_speed, 0.01 * pile.measure.escape_speed);
  // And it keeps its size (0.5%: settling moves particles by a fraction of an overlap).
  EXPECT_NEAR(after.bulk_radius, pile.measure.bulk_radius, 0.005 * pile.measure.bulk_radius);
}

// Radius after one t_dyn of the built pile alone, under the study's material with the given friction and law.
double radius_after_one_tdyn(const Pile& pile, double mu_s, const ContactLaw& law) {
  Simulation sim(pile.particles, study_step_config(pile.particles, {.mu_s = mu_s, .law = law}, 10));
  const double t_dyn = 1.0 / std::sqrt(gravity::G * 2000.0);
  while (sim.time() < t_dyn) sim.block_advance();
  EXPECT_LT(pile_measure(sim.particles()).rms_speed, 0.03 * pile.measure.escape_speed) << mu_s;
  return pile_measure(sim.particles()).bulk_radius;
}

TEST(Pile, UnderTheStudysLawStaticFrictionHoldsOnlyPartly) {
  // Measured (docs/measurements.md 5a): under the study's law, a slip drops the spring to zero and with
  // eps_t = 1 nothing else resists sliding, so the pile, built and settled with a tangential dashpot, creeps
  // and compacts toward the frictionless pack: in one t_dyn its radius shrinks 1.3% (frictionless: 1.9%,
  // Coulomb: 0.05%) at RMS speeds of ~2% of v_esc, slowing after. The test pins that order: static friction
  // holds part of the pile (it shrinks less than 0.8 x the frictionless one) and no more than friction that
  // never lets go (more than 5 x the Coulomb one). RMS speeds stay below 3% of v_esc in all three.
  const Pile& pile = small_pile();
  const double r0 = pile.measure.bulk_radius;
  const double coulomb = r0 - radius_after_one_tdyn(pile, 0.5, ContactLaw::coulomb());
  const double study = r0 - radius_after_one_tdyn(pile, 0.5, ContactLaw{});
  const double frictionless = r0 - radius_after_one_tdyn(pile, 0.0, ContactLaw{});
  EXPECT_LT(study, 0.8 * frictionless) << study << " vs frictionless " << frictionless;
  EXPECT_GT(study, 5.0 * coulomb) << study << " vs Coulomb " << coulomb;
}

TEST(Pile, DeterministicFromSeed) {
  const Pile again = pile_build(small_request());
  ASSERT_EQ(again.particles.size(), small_pile().particles.size());
  for (std::size_t i = 0; i < again.particles.size(); ++i) {
    ASSERT_EQ(again.particles.pos.x[i], small_pile().particles.pos.x[i]) << i; // bit-identical
    ASSERT_EQ(again.particles.pos.z[i], small_pile().particles.pos.z[i]) << i;
  }
  EXPECT_NE(pile_key(small_request(8)), pile_key(small_request(7)));
}

TEST(Pile, KeyNamesTheSimdTarget) {
  // Another target sums in another order (and AVX2/AVX-512 fuse multiply-adds): another pile, another key.
  const std::string here = pile_key(small_request());
  const auto cpu = simd::targets_of_cpu();
  for (const std::string& t : simd::targets_available()) {
    std::string lower = t; // RUBBLE_SIMD=avx2 names AVX2 (N3-W6)
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    simd::target_force(lower);
    EXPECT_EQ(simd::target_name(), t);
    EXPECT_EQ(simd::targets_of_cpu(), cpu); // what RUBBLE_SIMD may name, even while one is forced
    const std::string k = pile_key(small_request());
    simd::target_force("");
    if (t == simd::target_name())
      EXPECT_EQ(k, here) << t;
    else
      EXPECT_NE(k, here) << t;
  }
}

TEST(Pile, AFrictionlessCollapsePacksDenser) {
  // Friction holds a collapsing pack open (random loose packing); without it the grains slide into a denser
  // random pack. Measured at N = 300, seed 7: 0.599 with the default 0.5, 0.651 without (bound: 0.02, under
  // half the difference). The key differs; the default's is unchanged.
  PileRequest q = small_request();
  q.collapse_friction = 0.0;
  const Pile dense = pile_build(q);
  EXPECT_GT(dense.measure.packing_fraction, small_pile().measure.packing_fraction + 0.02);
  EXPECT_NE(pile_key(q), pile_key(small_request()));
  PileRequest d = small_request();
  d.collapse_friction = kCollapseFriction;
  EXPECT_EQ(pile_key(d), pile_key(small_request()));
}

TEST(Pile, CollapseLawNamedApartFromTheRunsLaw) {
  // pile_collapse_law lets runs under two contact laws collide the same piles: a Coulomb run told to build
  // under the study's law obtains the study run's cached piles (the same key, the same particles), while
  // the default builds under the run's own law, another pile.
  const auto dir = std::filesystem::temp_directory_path() / "rubble-test-pile-collapse-law";
  std::filesystem::remove_all(dir);
  const auto scene = [&](const std::vector<std::string>& extra) {
    SceneParams p;
    std::vector<std::string> sets = {"N_t=40", "N_p=4", "pile_cache=" + dir.string()};
    sets.insert(sets.end(), extra.begin(), extra.end());
    scene_apply_overrides(p, sets);
    return p;
  };
  const std::vector<std::string> coulomb = {"slip_reset_b=1", "normal_clamp=true", "spring_rotation=false"};
  std::vector<std::string> coulomb_on_study = coulomb;
  coulomb_on_study.push_back("pile_collapse_law=study");
  const ScenePiles study = scene_piles_obtain(scene({}), 1);
  const ScenePiles shared = scene_piles_obtain(scene(coulomb_on_study), 1);
  const ScenePiles own = scene_piles_obtain(scene(coulomb), 1);
  EXPECT_EQ(shared.target.key, study.target.key);
  EXPECT_EQ(shared.projectile.key, study.projectile.key);
  EXPECT_TRUE(shared.target.from_cache);
  EXPECT_EQ(shared.target.particles.pos.x, study.target.particles.pos.x);
  EXPECT_NE(own.target.key, study.target.key);
  // Naming the run's own law is the default's pile.
  std::vector<std::string> coulomb_named = coulomb;
  coulomb_named.push_back("pile_collapse_law=coulomb");
  EXPECT_EQ(scene_piles_obtain(scene(coulomb_named), 1).target.key, own.target.key);
  std::filesystem::remove_all(dir);
}

TEST(Pile, CachedAndCorruptCacheRebuilt) {
  const auto dir = std::filesystem::temp_directory_path() / "rubble-test-pile-cache";
  std::filesystem::remove_all(dir);
  PileRequest q = small_request();
  q.n = 40;
  q.particle_mass *= 300.0 / 40.0;
  q.particle_radius = 1000.0 * std::cbrt(0.6 / 40);
  const Pile built = pile_obtain(q, dir);
  EXPECT_FALSE(built.from_cache);
  ASSERT_TRUE(std::filesystem::exists(built.cache_file));
  const Pile cached = pile_obtain(q, dir);
  EXPECT_TRUE(cached.from_cache);
  for (std::size_t i = 0; i < built.particles.size(); ++i)
    EXPECT_EQ(cached.particles.pos.y[i], built.particles.pos.y[i]);

  // Truncate the cache file: detected, rebuilt (not used), and the rebuilt pile is the same pile.
  const auto size = std::filesystem::file_size(built.cache_file);
  std::filesystem::resize_file(built.cache_file, size / 2);
  const Pile rebuilt = pile_obtain(q, dir);
  EXPECT_FALSE(rebuilt.from_cache);
  for (std::size_t i = 0; i < built.particles.size(); ++i)
    EXPECT_EQ(rebuilt.particles.pos.y[i], built.particles.pos.y[i]);
  EXPECT_TRUE(pile_obtain(q, dir).from_cache);

  // The same particles under rewritten attributes (issue 26, NW6: a checksum covers the datasets, not the
  // attributes): another SIMD target, or a key that is not the inputs', is not this pile: rebuilt.
  for (const auto& [name, value] :
       {std::pair<std::string, H5AttrValue>{"simd_target", std::string("NOSUCH9")},
        std::pair<std::string, H5AttrValue>{"key_inputs", std::string("{}")},
        std::pair<std::string, H5AttrValue>{"seed", std::int64_t{999}}}) {
    H5Attributes attrs;
    const Particles p = particles_read_h5(built.cache_file, &attrs);
    attrs[name] = value;
    particles_write_h5(built.cache_file, p, attrs);
    EXPECT_FALSE(pile_obtain(q, dir).from_cache) << name;
    EXPECT_TRUE(pile_obtain(q, dir).from_cache) << name; // the rebuilt file is whole again
  }
  std::filesystem::remove_all(dir);
}

} // namespace
} // namespace rubble
