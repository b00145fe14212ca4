// Contact material constants derived once per run (METHOD 2).
#pragma once

#include <cmath>
#include <numbers>

namespace rubble {

// Damping coefficient giving restitution eps for a spring k between bodies of reduced mass mu, for the
// linear oscillator (METHOD 2): C = -2 ln(eps) sqrt(k mu / (pi^2 + ln^2 eps)); eps = 1 gives C = 0.
inline double damping_from_restitution(double eps, double k, double mu) {
  if (eps >= 1.0) return 0.0;
  const double l = std::log(eps);
  return -2.0 * l * std::sqrt(k * mu / (std::numbers::pi * std::numbers::pi + l * l));
}

// The same for the normal force clamped at zero (never attractive). The clamp ends the contact when the force
// vanishes, before the overlap does, so the oscillator formula above returns faster than requested (0.32 for
// 0.2, measured in tests/solver/test_contacts.cpp). This solves the clamped dimensionless oscillator
// s'' = -max(0, s + 2 zeta s') for the damping ratio zeta whose rebound speed is eps, by bisection.
double damping_ratio_clamped(double eps);
inline double damping_from_restitution_clamped(double eps, double k, double mu) {
  return 2.0 * damping_ratio_clamped(eps) * std::sqrt(k * mu);
}

// Contact duration of a linear spring k between bodies of reduced mass mu: tau = pi sqrt(mu / k).
inline double contact_duration(double k, double mu) {
  return std::numbers::pi * std::sqrt(mu / k);
}

// Stiffness from the largest expected speed and overlap: k_n = m (v_max / x_max)^2.
inline double stiffness_from_speed(double m, double v_max, double x_max) {
  return m * (v_max / x_max) * (v_max / x_max);
}

// The contact law: how static friction slips, whether the normal force may pull, how the tangential spring
// follows the pair (METHOD 2; Schwartz, Richardson & Michel 2012 sections 2.2-2.4, equations 16-19). The
// defaults are the study's law; coulomb() is Cundall-Strack sliding friction with a clamped normal force
// (LAMMPS gran/hooke/history), this project's law up to physics version 2.
struct ContactLaw {
  // After a slip the spring stretch S is reset to slip_reset_b x mu_s |F_n| / k_t along S (equation 18),
  // to zero whenever the tangential dashpot alone exceeds the limit. 0: the study's (a sliding contact feels
  // only the dashpot). 1: Cundall-Strack: the stretch that holds the force at the cap.
  double slip_reset_b = 0.0;
  // true: F_n = max(0, k_n s + C_n u_c), C_n calibrated for the clamped oscillator; false: equation 16 as
  // published (the dashpot may pull at the end of a contact), C_n from equation 15.
  bool normal_clamp = false;
  // true: S turns with the pair about n by the mean spin about n (section 2.2's second rotation) besides
  // being carried into the new tangent plane; false: carried into the tangent plane only.
  bool spring_rotation = true;
  static ContactLaw coulomb() {
    return {.slip_reset_b = 1.0, .normal_clamp = true, .spring_rotation = false};
  }
  bool is_coulomb() const { return slip_reset_b == 1.0 && normal_clamp && !spring_rotation; }
  bool operator==(const ContactLaw&) const = default;
};

// Everything the contact kernel needs. Equal particles are the study's case, so damping is computed for the
// reduced mass of two particles of mass `m_ref`; the kernel rescales per pair only when masses differ.
struct ContactMaterial {
  double k_n = 0, k_t = 0; // kg/s^2
  double C_n = 0, C_t = 0; // kg/s (for reduced mass mu_ref)
  double mu_ref = 0;       // kg
  double mu_s = 0, mu_r = 0, mu_t = 0, beta = 0.5;
  double k_roll = 0, C_roll = 0; // rolling/twisting moment springs: N m / rad, N m s / rad
  double eps_n = 1, eps_t = 1;
  ContactLaw law = {};
};

// Twisting resistance is active only with mu_t > 0 and mu_s > 0: the twisting limit is proportional to mu_s
// (METHOD 2). The contact kernel's effect flags and scene_validate's warning both follow this rule.
inline bool material_twisting(double mu_s, double mu_t) {
  return mu_t > 0.0 && mu_s > 0.0;
}

// The named inputs of material_make: the scene's material keys (docs/scene.md) and the particle they apply
// to.
struct MaterialSpec {
  double k_n = 0;                // normal stiffness, kg/s^2
  double kt_over_kn = 2.0 / 7.0; // tangential / normal stiffness
  double eps_n = 0.8, eps_t = 1.0;
  double mu_s = 0.5, mu_r = 0.0, mu_t = 0.0; // sliding, rolling, twisting friction
  double beta = 0.5;                         // rolling shape parameter
  double m = 0, r = 0;                       // particle mass (kg) and radius (m)
  ContactLaw law = {};                       // the study's unless told
};

// Material for particles of mass m and radius r. The normal damping follows the law: the oscillator's C_n
// (equation 15) for the published force, the clamped oscillator's for the clamped one. Rolling/twisting
// springs k_roll = k_t Rbar^2 with Rbar = r/2 (reduced radius of two equal spheres), damped like the normal
// spring on the reduced moment of inertia, so their oscillation is no faster than the tangential one and the
// time step covers them.
inline ContactMaterial material_make(const MaterialSpec& s) {
  const double k_t = s.kt_over_kn * s.k_n, mu_ref = 0.5 * s.m;
  const double rbar = 0.5 * s.r, k_roll = k_t * rbar * rbar;
  const double inertia_reduced = 0.5 * 0.4 * s.m * s.r * s.r;
  return {.k_n = s.k_n,
          .k_t = k_t,
          .C_n = s.law.normal_clamp ? damping_from_restitution_clamped(s.eps_n, s.k_n, mu_ref)
                                    : damping_from_restitution(s.eps_n, s.k_n, mu_ref),
          .C_t = damping_from_restitution(s.eps_t, k_t, mu_ref),
          .mu_ref = mu_ref,
          .mu_s = s.mu_s,
          .mu_r = s.mu_r,
          .mu_t = s.mu_t,
          .beta = s.beta,
          .k_roll = k_roll,
          .C_roll = damping_from_restitution(s.eps_n, k_roll, inertia_reduced),
          .eps_n = s.eps_n,
          .eps_t = s.eps_t,
          .law = s.law};
}

} // namespace rubble
