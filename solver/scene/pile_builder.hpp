// Rubble-pile builder (METHOD 1): spheres (equal, or radii from a size distribution) placed at random in a
// cloud, collapsed under their own gravity with highly inelastic, frictional contacts until at rest, then
// settled at the study's stiffness. Deterministic from the seed; cached as HDF5 keyed by a hash of the build
// parameters (pile_obtain).
#pragma once

#include "solver/contact/material.hpp"
#include "solver/core/particles.hpp"
#include "solver/scene/size_dist.hpp"

#include <cstdint>
#include <filesystem>
#include <string>

namespace rubble {

// Bump when a change to the builder changes the piles it makes (part of the cache key, with the dispatched
// SIMD target: pile_key).
constexpr int kBuilderVersion = 2;

// The collapse's default static friction (METHOD 1: "friction on").
constexpr double kCollapseFriction = 0.5;

struct PileRequest {
  int n = 0;
  double particle_mass = 0.0;   // kg; with a size distribution, the mean mass
  double particle_radius = 0.0; // m, before rescaling to bulk_radius; with a size distribution, the radius
                                // of the mean-volume particle (particle i: r x_i / cbrt(<x^3>), mass ~ r^3)
  double bulk_radius = 0.0;     // m; > 0: rescale lengths so the measured bulk radius is exactly this
  std::uint64_t seed = 1;
  int threads = 0; // 0 = OpenMP default (not part of the key: piles are cached per thread count)
  // Static friction of the collapse and settle stages (the run's material applies only from t = 0). Lower
  // packs denser and stronger (scene key pile_collapse_mu_s; docs/measurements.md 4d).
  double collapse_friction = kCollapseFriction;
  // The contact law of the collapse and settle stages: the scene's (scene_contact_law). Part of the key only
  // when it is not the Coulomb law, so the piles built before the law was a choice stay in the cache.
  ContactLaw collapse_law = {};
  // The particles' radii (scene key size_dist; size_dist.hpp), drawn from the seed. Part of the key only when
  // not equal spheres, so every pile built before the key stays in the cache.
  SizeDist size_dist = {};
};

struct PileMeasure {
  double bulk_radius = 0.0;      // radius of the uniform sphere with the pile's mass and moment of inertia
  double bulk_density = 0.0;     // kg/m^3
  double packing_fraction = 0.0; // particle volume / bulk volume
  double rms_speed = 0.0;        // m/s
  double escape_speed = 0.0;     // sqrt(2 G M / R_bulk), m/s
};

struct Pile {
  Particles particles; // centre of mass at the origin, at rest; body = 0, origin = index
  PileMeasure measure;
  std::string key; // hex hash of the build parameters
  std::int64_t build_steps = 0;
  double build_seconds = 0.0;
  bool from_cache = false;
  bool from_file = false; // taken from a file (scene key pile_file, pile_file.hpp): cache_file is that file
  std::filesystem::path cache_file;
};

PileMeasure pile_measure(const Particles& p);

// Builds a pile (no cache).
Pile pile_build(const PileRequest& request);

// Returns the cached pile for the request, building and caching it if absent. A cache file that fails to read
// (corrupt, truncated, wrong checksum) is reported on stderr, rebuilt and replaced, never used.
Pile pile_obtain(const PileRequest& request, const std::filesystem::path& cache_dir);

std::string pile_key(const PileRequest& request);

// Default cache directory: $RUBBLE_PILE_CACHE, else $XDG_CACHE_HOME/rubble/piles, else ~/.cache/rubble/piles,
// else (no home) /tmp/rubble-piles-<uid>, created 0700 and refused (std::runtime_error) unless it is a folder
// of this user closed to others.
std::filesystem::path pile_cache_default();

} // namespace rubble
