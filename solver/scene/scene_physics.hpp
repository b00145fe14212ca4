// What a scene's keys imply before any pile exists: the nominal bodies and the time step. One rule, used by
// the solver (with the built pile's particle), by scene_estimate (the scheduler's cost model, the resource
// limits) and by the analysis (the study's bodies).
#pragma once

#include "solver/contact/material.hpp"
#include "solver/core/physics.hpp"
#include "solver/scene/scene_params.hpp"
#include "solver/scene/size_dist.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace rubble {

// The projectile's particle count with N_p = -1 resolved (N_t / 10, integer division).
inline int scene_projectile_count(const SceneParams& p) {
  return p.N_p == -1 ? p.N_t / 10 : p.N_p;
}

// The bodies a scene asks for (METHOD 1): the target of bulk radius R_t and density rho, cut into N_t equal
// particles of radius r = R_t (phi / N_t)^(1/3); the projectile of N_p such particles.
struct BodiesNominal {
  double M_t_kg = 0;        // 4/3 pi R_t^3 rho
  double m_particle_kg = 0; // M_t / N_t
  double r_particle_m = 0;  // R_t (phi / N_t)^(1/3), before the pile settles
  double M_p_kg = 0;        // N_p m
  double R_p_m = 0;         // R_t (N_p / N_t)^(1/3): equal particles in equal packs
};
// Inline (like physics.hpp): the analysis uses it without linking the solver.
inline BodiesNominal scene_bodies_nominal(const SceneParams& s) {
  BodiesNominal b;
  const int n_t = s.N_t, n_p = scene_projectile_count(s);
  // The pile builder's input: this exact expression, so piles (and their cache keys) stay the same.
  b.M_t_kg = s.density_kgm3 * 4.0 / 3.0 * std::numbers::pi * std::pow(s.R_t_m, 3);
  b.m_particle_kg = b.M_t_kg / n_t;
  b.r_particle_m = s.R_t_m * std::cbrt(s.packing_fraction / n_t);
  b.M_p_kg = b.m_particle_kg * n_p;
  b.R_p_m = s.R_t_m * std::cbrt(static_cast<double>(n_p) / n_t);
  return b;
}

// The run's time step and why (Spheral's habit: every limit names itself), for particles of mass m and
// radius r (METHOD 2): k_n = m (v_max / x_max)^2 unless set, tau = pi sqrt(mu / k_n) with mu = m / 2,
// dt = tau / steps_per_contact unless dt_s is set.
// The largest expected speed for k_n: v_max_mps as given, or with auto the study's rule max(v_imp, 10 m/s).
constexpr double kVmaxAutoFloor = 10.0; // m/s: the study's k_n served every impact up to this speed
inline double scene_v_max(const SceneParams& s) {
  return s.v_max_mps ? *s.v_max_mps : std::max(s.v_imp_mps, kVmaxAutoFloor);
}

// The scene's contact law (keys slip_reset_b, normal_clamp, spring_rotation).
inline ContactLaw scene_contact_law(const SceneParams& s) {
  return {
      .slip_reset_b = s.slip_reset_b, .normal_clamp = s.normal_clamp, .spring_rotation = s.spring_rotation};
}

// The contact law the piles are built under (key pile_collapse_law): the scene's unless one is named.
inline ContactLaw scene_collapse_law(const SceneParams& s) {
  switch (s.pile_collapse_law) {
  case CollapseLaw::Study:
    return ContactLaw{};
  case CollapseLaw::Coulomb:
    return ContactLaw::coulomb();
  case CollapseLaw::Scene:
    break;
  }
  return scene_contact_law(s);
}

// A run must last at least this long after first contact (expect_contact): the contact phase of a 9 m/s
// head-on impact alone takes ~0.05 t_dyn, so an end closer to contact leaves no collision to measure.
constexpr double kContactMarginTdyn = 0.1;

// Refuses (ConfigError naming both times, exit 2) a scene whose t_end falls before first contact at
// t_contact_s plus the margin, unless expect_contact is false. `which` says whose radii gave t_contact_s.
void contact_before_end_check(const SceneParams& s, double t_contact_s, const char* which);

struct StepChoice {
  double k_n = 0, tau = 0, dt = 0;
  // The tangential spring's half-period, pi sqrt(mu_t / k_t) with mu_t = (2/7) mu (a solid sphere's contact
  // point moves by translation and rotation: 1/m_t = 1/m + R^2/I = 7 / (2 m)): tau sqrt((2/7) / kt_over_kn),
  // equal to tau at the default kt_over_kn = 2/7, shorter above it. 0 without tangential friction.
  double tau_t = 0;
  double kt_over_kn = 0;
  std::string limited_by;
};
// With unequal particles (size_dist): k_n = m_max (v_max / (x_max_frac r_min))^2, the heaviest particle at
// the design overlap of the smallest (the study's rule read for the most energetic and the smallest grains),
// and tau from the lightest pair, mu = m_min / 2. Equal spheres: m_min = m_max = m, r_min = r.
StepChoice step_choose(const SceneParams& s, const GrainExtremes& g);
inline StepChoice step_choose(const SceneParams& s, double m, double r) {
  return step_choose(s, GrainExtremes{m, m, r, r});
}

// The particle extremes a scene asks for before its piles exist (the estimate, the checks): for equal
// spheres the nominal particle; with a size distribution the target's own draw (size_factors_draw with the
// scene's seed, the draw the builder makes), scaled as the builder scales it.
GrainExtremes scene_grains_nominal(const SceneParams& s);

// Refuses a step above tau / 5 or tau_t / 5 (a contact, or its tangential oscillation, over fewer than 5
// steps gains energy): ConfigError naming the keys, the tangential spring's when it is the shorter.
void step_check(const StepChoice& c);

} // namespace rubble
