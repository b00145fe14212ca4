// Checks of a whole scene before anything runs: cross-key rules and warnings, the cost and memory estimate,
// the resource limits (docs/scene.md).
#include "solver/contact/material.hpp"
#include "solver/core/physics.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/scene/scene_physics.hpp"
#include "solver/scene/scene_setup.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <unistd.h>

namespace rubble {
namespace {

// Peak resident memory per particle (docs/stability.md, "Memory per particle"): `/usr/bin/time -v rubble
// build-pile | solve --set N_t=N --threads 1` at N_t 1000, 4000, 16000: the run grows by 1039 then 1145 B per
// particle (22844, 26192, 40956 KiB; 2 threads +376 KiB), the pile build by 486 then 781 B (19956, 21380,
// 30536 KiB), over a fixed 16856 KiB. 1.5x the largest, for the allocator and larger sizes; the fixed part
// does not matter against a limit in GB.
constexpr double kBytesPerParticle = 1728;

} // namespace

SceneEstimate scene_estimate(const SceneParams& p) {
  SceneEstimate e;
  const double n_t = p.N_t;
  e.particles = n_t + scene_projectile_count(p);
  const BodiesNominal bodies = scene_bodies_nominal(p);
  e.m_particle_kg = bodies.m_particle_kg;
  e.r_particle_m = bodies.r_particle_m;
  e.grains = scene_grains_nominal(p);
  const StepChoice step = step_choose(p, e.grains); // the solver's rule
  e.k_n = step.k_n;
  e.tau_s = step.tau;
  e.dt_s = step.dt;
  e.t_end_s = p.t_end_tdyn * physics::t_dyn(p.density_kgm3);
  e.steps = std::ceil(e.t_end_s / e.dt_s);
  if (p.spin_relax_tdyn > 0.0 && std::isfinite(p.P_spin_h))
    e.relax_particle_steps = n_t * std::ceil(p.spin_relax_tdyn * physics::t_dyn(p.density_kgm3) / e.dt_s);
  e.memory_bytes = e.particles * kBytesPerParticle;
  return e;
}

double memory_physical_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

void scene_limits_check(const SceneParams& p, const ResourceLimits& limits) {
  const SceneEstimate e = scene_estimate(p);
  const double max_memory =
      limits.max_memory_bytes > 0 ? limits.max_memory_bytes : 0.5 * memory_physical_bytes();
  if (max_memory > 0 && e.memory_bytes > max_memory)
    throw ConfigError(fmt::format(
        "scene: key 'N_t': {} particles need about {:.3g} GB ({:.0f} bytes per particle), above the limit of "
        "{:.3g} GB (half of this machine's memory unless --max-memory-gb is given)",
        e.particles, e.memory_bytes / 1e9, kBytesPerParticle, max_memory / 1e9));
  // A head-on contact at v_imp overlaps v sqrt(mu / k_n) (linear spring, mu = m / 2); past the solver's 50%
  // failure level the run would stop at first contact.
  // With unequal particles the heaviest pair against the smallest radius: the worst case.
  const double overlap_frac = p.v_imp_mps * std::sqrt(0.5 * e.grains.m_max / e.k_n) / e.grains.r_min;
  if (!(overlap_frac <= 0.5))
    throw ConfigError(fmt::format(
        "scene: key 'v_imp_mps': a contact at v_imp_mps = {:.4g} would overlap {:.3g} of the particle radius "
        "(the run fails at 0.5): raise v_max_mps to {:.4g} or set it to auto (k_n then holds overlaps near "
        "x_max_frac), or set a stiffer k_n",
        p.v_imp_mps, overlap_frac, p.v_imp_mps));
  if (!(e.steps <= limits.max_steps)) {
    const std::string key = p.dt_s ? "dt_s" : p.k_n ? "k_n" : "t_end_tdyn";
    throw ConfigError(fmt::format(
        "scene: key '{}': the run would take {:.3g} steps (t_end {:.4g} s / dt {:.4g} s), above the limit "
        "of {:.3g} (--max-steps): lower t_end_tdyn, or raise dt_s / lower k_n / steps_per_contact",
        key, e.steps, e.t_end_s, e.dt_s, limits.max_steps));
  }
}

namespace {

// Why the nominal bodies do not collide in time at p's speed ("" when they do).
std::string nominal_collision_problem(const SceneParams& p) {
  const BodiesNominal b = scene_bodies_nominal(p);
  const double gm = physics::G * (b.M_t_kg + b.M_p_kg);
  try {
    const Approach a =
        approach_compute(gm, p.R_t_m + b.R_p_m, p.v_imp_mps, p.b, p.delta_deg, p.start_distance_Rt * p.R_t_m);
    contact_before_end_check(p, a.time_to_contact, "nominal radii");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

} // namespace

double scene_slowest_speed(const SceneParams& p, std::string* why) {
  if (!p.expect_contact) return 0;
  SceneParams q = p;
  double lo = 0, hi = std::max(p.v_imp_mps, 1e-3);
  q.v_imp_mps = hi;
  for (int guard = 0; guard < 60 && !nominal_collision_problem(q).empty(); ++guard) q.v_imp_mps = hi *= 2;
  // Bisection on a check that rises with the speed: 1 mm/s of 1e3 m/s in 30 halvings.
  while (hi - lo > 5e-4) {
    q.v_imp_mps = 0.5 * (lo + hi);
    (nominal_collision_problem(q).empty() ? hi : lo) = q.v_imp_mps;
  }
  const double v = std::ceil(hi * 1000.0) / 1000.0;
  if (why) {
    q.v_imp_mps = std::max(lo, 1e-6);
    *why = nominal_collision_problem(q);
  }
  return v;
}

std::vector<std::string> scene_validate(const SceneParams& p) {
  std::vector<std::string> warnings;
  const int n_p = scene_projectile_count(p);
  if (n_p < 1)
    throw ConfigError(fmt::format("scene: N_p = -1 means N_t / 10, which is 0 for N_t = {}; set N_p", p.N_t));
  // Equal particles in equal packs: R_p / R_t = (N_p / N_t)^(1/3). The projectile must start outside contact.
  const double contact_Rt = 1.0 + std::cbrt(static_cast<double>(n_p) / p.N_t);
  if (p.start_distance_Rt <= contact_Rt)
    throw ConfigError(
        fmt::format("scene: start_distance_Rt = {} is inside first contact ({:.4g} R_t for N_p/N_t "
                    "= {}/{}); it must be larger",
                    p.start_distance_Rt, contact_Rt, n_p, p.N_t));
  // Each value may be in range and their combination still meaningless (1e-300 m bodies, 1e308 m/s):
  // the derived quantities must be finite and usable, or the run would die at step 0.
  const SceneEstimate e = scene_estimate(p);
  const double M_t = e.m_particle_kg * p.N_t;
  if (!std::isfinite(M_t))
    throw ConfigError(fmt::format("scene: key 'R_t_m': the target mass 4/3 pi R_t^3 rho (R_t_m = {}, "
                                  "density_kgm3 = {}) is not finite in double precision",
                                  p.R_t_m, p.density_kgm3));
  if (!std::isfinite(M_t * p.v_imp_mps * p.v_imp_mps))
    throw ConfigError(
        fmt::format("scene: key 'v_imp_mps': the kinetic energy at v_imp_mps = {} of a {:.3g} kg "
                    "target is not finite in double precision",
                    p.v_imp_mps, M_t));
  if (!(e.m_particle_kg >= std::numeric_limits<double>::min()) ||
      !(e.r_particle_m >= std::numeric_limits<double>::min()) || !std::isfinite(e.k_n) || !(e.k_n > 0) ||
      !(e.tau_s > 0) || !std::isfinite(e.tau_s))
    throw ConfigError(fmt::format(
        "scene: key 'R_t_m': a particle of mass {:.3g} kg and radius {:.3g} m with k_n {:.3g} kg/s^2 "
        "(contact "
        "duration {:.3g} s) is outside double precision (R_t_m = {}, density_kgm3 = {}, N_t = {})",
        e.m_particle_kg, e.r_particle_m, e.k_n, e.tau_s, p.R_t_m, p.density_kgm3, p.N_t));
  // Inside ~2 R_t the two-body escape test is not to be trusted: the active mass is far from a point there.
  if (p.retire_beyond_Rt > 0.0 && p.retire_beyond_Rt < 2.0)
    throw ConfigError(
        fmt::format("scene: key 'retire_beyond_Rt': {} is too close to the remnant for the escape "
                    "test; use 0 (never retire) or >= 2",
                    p.retire_beyond_Rt));
  if (p.spin_relax_tdyn > 0.0 && p.spin_relax_round_tdyn > p.spin_relax_tdyn)
    throw ConfigError(
        fmt::format("scene: key 'spin_relax_round_tdyn': {} is longer than spin_relax_tdyn = {} "
                    "(the spin would never be restored before the collision)",
                    p.spin_relax_round_tdyn, p.spin_relax_tdyn));
  // First contact on the two-body orbit of the nominal bodies (the built piles' radii differ by a few %: the
  // solver checks again with them).
  if (p.expect_contact) {
    const BodiesNominal b = scene_bodies_nominal(p);
    const double gm = physics::G * (b.M_t_kg + b.M_p_kg);
    try {
      const Approach a = approach_compute(gm, p.R_t_m + b.R_p_m, p.v_imp_mps, p.b, p.delta_deg,
                                          p.start_distance_Rt * p.R_t_m);
      contact_before_end_check(p, a.time_to_contact, "nominal radii");
    } catch (const std::invalid_argument&) {
      // A bound orbit that never reaches the start distance: the solver names it at set-up.
    }
  }
  if (p.early_stop && p.early_stop_check_tdyn >= p.t_end_tdyn)
    throw ConfigError(fmt::format("scene: early_stop_check_tdyn = {} must be below t_end_tdyn = {} (no check "
                                  "would happen before the end)",
                                  p.early_stop_check_tdyn, p.t_end_tdyn));

  // Break-up period of a strengthless uniform sphere (solver/core/physics.hpp).
  const double P_crit_h = physics::period_h_from_omega(physics::omega_crit_uniform(p.density_kgm3));
  if (p.P_spin_h < P_crit_h)
    warnings.push_back(
        fmt::format("P_spin_h = {} is below the break-up period {:.3g} h at {} kg/m^3: the target "
                    "sheds mass before the impact",
                    p.P_spin_h, P_crit_h, p.density_kgm3));
  if (p.dt_s)
    warnings.push_back("dt_s is set: steps_per_contact is ignored (the solver checks dt against tau)");
  else if (p.steps_per_contact < 10)
    warnings.push_back(fmt::format("steps_per_contact = {} resolves a contact with fewer than 10 steps",
                                   p.steps_per_contact));
  if (p.mu_t > 0 && !material_twisting(p.mu_s, p.mu_t))
    warnings.push_back("mu_t > 0 has no effect with mu_s = 0 (the twisting limit is proportional to mu_s)");
  const long long n_total = static_cast<long long>(p.N_t) + n_p;
  if (p.gravity == GravityMethod::Direct && n_total > 20000)
    warnings.push_back(fmt::format("gravity = direct with {} particles costs O(N^2) per step", n_total));
  return warnings;
}

} // namespace rubble
