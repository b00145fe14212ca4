// Rubble-pile builder: requested size, at rest, deterministic, cached, corrupted cache rebuilt.
#include "solver/gravity/gravity.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/scene/material.hpp"
#include "solver/scene/pile_builder.hpp"
#include "tests/solver/study_config.hpp"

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
  Simulation sim(p, study_step_config(p, {}, 10)); // the study's material
  const double t_dyn = 1.0 / std::sqrt(gravity::G * 2000.0);
  while (sim.time() < t_dyn) sim.block_advance();
  const PileMeasure after = pile_measure(sim.particles());
  // The criterion: RMS speed below 1% of the escape speed after one t_dyn.
  EXPECT_LT(after.rms_speed, 0.01 * pile.measure.escape_speed);
  // And it keeps its size (0.5%: settling moves particles by a fraction of an overlap).
  EXPECT_NEAR(after.bulk_radius, pile.measure.bulk_radius, 0.005 * pile.measure.bulk_radius);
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
  std::filesystem::remove_all(dir);
}

} // namespace
} // namespace rubble
