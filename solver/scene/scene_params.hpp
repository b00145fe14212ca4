// The resolved parameters of one scene: every key of the scene YAML schema (docs/scene.md), with its
// default. Parsing and validation live in scene_config.hpp.
#pragma once

#include "solver/scene/size_dist.hpp"

#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <string>

namespace rubble {

enum class GravityMethod { Auto, Direct, Tree };
// The contact law of the collapse that builds the piles: the run's own (scene), or one named law whatever the
// run's, so that runs under two laws can collide the same piles (docs/materials.md).
enum class CollapseLaw { Scene, Study, Coulomb };

// One body taken from a file (scene key pile_file; solver/scene/pile_file.hpp) instead of built.
struct PileFileBody {
  PileFileBody() =
      default; // not an aggregate: GCC 12 warns of SceneParams{}'s strings otherwise (a false alarm)
  std::string path = ""; // absolute; "" = the body is built
  std::string xxh3 = ""; // 16 hex digits: XXH3-64 of the particles the file gives (what the case id hashes)
  // What the file gives, when it was read as the scene was parsed (n = 0 when the scene came with the hash,
  // as a written case scene does: the run reads the file and checks the hash).
  int n = 0;
  double bulk_radius_m = 0, bulk_density_kgm3 = 0, packing_fraction = 0;
  bool set() const { return !path.empty(); }
  bool operator==(const PileFileBody&) const = default;
};
struct PileFiles {
  PileFileBody target, projectile;
  bool any() const { return target.set() || projectile.set(); }
  bool operator==(const PileFiles&) const = default;
};

struct SceneParams {
  // Collision (METHOD 5)
  double b = 0.0;                                            // sin(theta) at first contact, [-1, 1]
  double delta_deg = 90.0;                                   // spin axis vs line of approach, [0, 180]
  double P_spin_h = std::numeric_limits<double>::infinity(); // target spin period; inf = no spin
  double v_imp_mps = 9.0;                                    // relative speed at first contact
  double start_distance_Rt = 4.0;                            // initial centre distance / R_t

  // Bodies (METHOD 1)
  int N_t = 1000;
  int N_p = -1;                  // -1: N_t / 10 (equal particles, M_p = 0.1 M_t)
  double R_t_m = 1000.0;         // target bulk radius requested
  double density_kgm3 = 2000.0;  // target bulk density
  double packing_fraction = 0.6; // sets the particle radius r = R (phi / N)^(1/3)
  SizeDist size_dist = {};       // particle radii of both bodies (size_dist.hpp); default equal spheres
  std::uint64_t seed = 1;        // target pile seed; the projectile uses seed + 1000003
  int replica = 0;               // > 0: the target pile turned by a random rotation from (seed, replica)
  // Bodies taken from files: the target's N_t, R_t_m, density_kgm3 and packing_fraction, the projectile's
  // N_p are then the file's (docs/scene.md, "Bodies from files").
  PileFiles pile_file = {};

  // Material (METHOD 2): the study's defaults
  double eps_n = 0.8;
  double eps_t = 1.0;
  double mu_s = 0.5;
  double mu_r = 0.0;
  double mu_t = 0.0;
  double beta = 0.5;
  double kt_over_kn = 2.0 / 7.0;
  std::optional<double> k_n; // kg/s^2; unset: m (v_max / x_max)^2
  // Largest expected speed, for k_n; unset (auto): max(v_imp_mps, 10 m/s), the study's rule (k_n for 10 m/s
  // serves every impact up to 10 m/s, faster ones get the stiffness of their own speed).
  std::optional<double> v_max_mps = 10.0;
  double x_max_frac = 0.01; // largest expected overlap / r, for k_n
  // The contact law (ContactLaw in material.hpp; docs/method.md): the study's by default.
  double slip_reset_b = 0.0;       // S after a slip: b mu_s |F_n| / k_t (0 the study's, 1 Cundall-Strack)
  bool normal_clamp = false;       // true: normal force never attractive (C_n calibrated for the clamp)
  bool spring_rotation = true;     // S turns with the pair's mean spin about n
  double steps_per_contact = 30.0; // dt = tau / steps_per_contact
  std::optional<double> dt_s;      // unset: from steps_per_contact

  // Gravity (METHOD 3)
  GravityMethod gravity = GravityMethod::Auto; // auto: direct below gravity_direct_below particles
  int gravity_direct_below =
      -1; // -1: the cost model's crossover for the dispatched target (gravity_cost.hpp)
  double theta = 0.5;
  int gravity_every = 50; // gravity recomputed every n contact steps (r-RESPA kicks); standard's interval

  // Neighbour search
  double skin_frac = 0.2; // Verlet skin / r

  // Far-flung debris (solver/integrate/far_debris.hpp): escaped particles beyond this many target radii from
  // the active mass leave the contact search and the pairwise gravity sum. 0 = never. On by default since
  // its bias was bounded on 16 piles (docs/measurements.md section 8: +0.4-0.8% in Q*_RD, dK -0.005).
  double retire_beyond_Rt = 3.0;

  // Pile preparation (solver/scene/pile_builder.hpp): static friction of the collapse that builds both piles.
  double pile_collapse_mu_s = 0.5;
  CollapseLaw pile_collapse_law = CollapseLaw::Scene; // and its contact law (scene_collapse_law)

  // Relax-while-spinning (solver/scene/spin_relax.hpp): a spinning target is first integrated alone for this
  // many t_dyn, its rotation restored to P_spin_h every spin_relax_round_tdyn, before the collision. 0 = the
  // settled pile is given rigid rotation at t = 0. No effect without spin.
  double spin_relax_tdyn = 0.0;
  double spin_relax_round_tdyn = 0.5;

  // Stop rule
  double t_end_tdyn = 3.0; // t_dyn = 1 / sqrt(G rho_t)
  // The run must reach first contact: t_end at least kContactMarginTdyn after it, else the scene is refused
  // (an outcome of bodies that never touched is no collision). false: the run need not reach a collision
  // (the target alone, scripts/spin_limit.py; a deliberately truncated run). Not physics: not in the case id.
  bool expect_contact = true;
  bool early_stop = false;       // stop once the outcome has converged (docs/scene.md states the criterion)
  double early_stop_tol = 0.002; // |Delta M_LR/M_tot| between checks
  double early_stop_check_tdyn = 0.1; // interval between outcome checks, in t_dyn
  // Outcome history: M_LR/M_tot every this many t_dyn from first contact, into result.json's
  // outcome.history (0 = off). Reads the state only, so the outcome does not depend on it.
  double outcome_every_tdyn = 0.0;

  // Output
  int snapshot_every = 0;      // steps between snapshots into snapshots.h5; 0 = snapshot_frames decides
  int snapshot_frames = 100;   // with snapshot_every = 0: about this many frames over t_end; 0 = none
  std::string pile_cache = ""; // directory of cached piles; "" = $RUBBLE_PILE_CACHE or ~/.cache/rubble/piles
  std::string preset = "";     // named knob set applied before the other keys (docs/scene.md)

  // The keys set by scene_set so far (not a scene key): a key given explicitly that a pile_file body
  // determines is refused when it differs from the file's value, one left unset takes the file's.
  std::set<std::string> keys_given = {};
};

} // namespace rubble
