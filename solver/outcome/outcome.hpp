// Outcome of one run (METHOD 6): largest remnant plus bound material, second remnant, fragments,
// LR spin and shape, projectile mass in the LR, provenance by original longitude and latitude.
// Definitions, exactly as implemented: docs/outcome.md.
#pragma once

#include "solver/core/particles.hpp"

#include <array>
#include <cstdint>
#include <vector>

namespace rubble {

struct OutcomeOptions {
  // Two particles belong to one clump when their surfaces are closer than touch_tolerance * (r_i + r_j).
  double touch_tolerance = 0.01;
  int max_bound_iterations = 100;
};

constexpr int kLongitudeBins = 12; // 30 deg each, -180..180
constexpr int kLatitudeBins = 6;   // |latitude|, equal target mass per bin

// Original longitude/latitude of every target particle in the target's frame at t = 0 (METHOD 5
// conventions), indexed by Particles::origin for target particles.
struct TargetOrigins {
  std::vector<double> longitude_deg; // -180..180, 0 faces the incoming projectile, grows toward +y
  std::vector<double> latitude_deg;  // -90..90, positive toward +z
};

// Origins from the target's initial positions relative to its centre of mass: longitude = atan2(y, x) minus
// the azimuth the projectile comes from (0: from +x, the METHOD 5 frame for every delta), wrapped to
// [-180, 180]; latitude = asin(z / |r|) (0 for a particle exactly at the centre).
TargetOrigins target_origins_compute(const Vec3Array& pos_relative_to_target_com,
                                     double approach_azimuth_rad = 0);

// One body of the final state: the LR (fragment 0), the SLR (1), then every other clump by falling mass.
struct Fragment {
  double mass_kg = 0.0;
  int n = 0;                    // particles
  Vec3 position = Vec3::Zero(); // centre of mass, m
  Vec3 velocity = Vec3::Zero(); // of the centre of mass, m/s
  double spin_period_h = 0.0;   // about its centre of mass (+inf: not rotating)
};

struct Outcome {
  double M_tot = 0.0;
  double M_LR = 0.0;
  double M_LR_over_M_tot = 0.0;
  double M_SLR = 0.0; // second-largest remnant (with its own bound material), kg; 0 if nothing is left
  double M_SLR_over_M_tot = 0.0;
  // Bodies left once the LR and then the SLR took their bound material: LR + SLR + every clump of the
  // remaining particles (single particles count).
  int n_fragments = 0;
  int n_LR = 0;                        // particles in the LR
  int n_SLR = 0;                       // particles in the SLR
  double M_proj_in_LR = 0.0;           // kg
  double LR_spin_period_h = 0.0;       // inf (serialised as null) if the LR does not rotate
  double LR_axis_ratio_b_over_a = 1.0; // from the LR's inertia tensor: semi-axes a >= b >= c
  double LR_axis_ratio_c_over_a = 1.0;
  int bound_iterations = 0;    // passes of the LR's bound-material iteration (the last one changed nothing)
  bool bound_converged = true; // false if the LR's or SLR's iteration hit max_bound_iterations
  std::vector<std::uint8_t> in_LR; // per particle (index into Particles)
  // Per particle: its fragment, 0 the LR (with its bound material), 1 the SLR, then the other clumps by
  // falling mass (ties: the clump holding the lower particle index first). Every particle has one.
  std::vector<std::int32_t> fragment;
  std::vector<Fragment> fragments; // the fragments of 2 or more particles, in fragment order
  int n_single_particles = 0;      // fragments of one particle (not listed)

  // Provenance: target mass per original bin, and the part of it that ended in the LR (kg).
  std::array<double, kLongitudeBins> lon_mass{}, lon_mass_in_LR{};
  std::array<double, kLatitudeBins> lat_mass{}, lat_mass_in_LR{};
  std::array<double, kLongitudeBins + 1> lon_bin_edges_deg{}; // -180, -150, ..., 180
  std::array<double, kLatitudeBins + 1> lat_bin_edges_deg{};  // |latitude| edges, 0..90
};

// Throws std::invalid_argument on non-finite positions or a target particle whose origin is not in `origins`.
Outcome outcome_compute(const Particles& p, const TargetOrigins& origins, const OutcomeOptions& opt = {});

} // namespace rubble
