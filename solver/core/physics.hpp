// The physical rules every part of rubble shares, stated once (METHOD preamble, 1, 5): the constant of
// gravitation, spin rate and period, the break-up rate, the dynamical time. The solver, the scheduler's cost
// model (via scene_estimate) and the analysis call these; nothing restates them.
#pragma once

#include <cmath>
#include <numbers>

namespace rubble::physics {

inline constexpr double G = 6.674e-11; // m^3 kg^-1 s^-2

// Spin rate of a period in hours: omega = 2 pi / (P 3600), rad/s. A period that is not finite (the scene's
// P_spin_h = inf) is no spin: 0.
inline double omega_from_period_h(double P_h) {
  return std::isfinite(P_h) ? 2.0 * std::numbers::pi / (P_h * 3600.0) : 0.0;
}

// The inverse: the period in hours of a spin rate omega > 0.
inline double period_h_from_omega(double omega) {
  return 2.0 * std::numbers::pi / omega / 3600.0;
}

// Break-up spin rate of a strengthless body of mass M and radius R: omega_crit = sqrt(G M / R^3), rad/s.
inline double omega_crit(double M, double R) {
  return std::sqrt(G * M / std::pow(R, 3));
}
// The same rule for a uniform sphere of density rho (M = 4/3 pi R^3 rho): sqrt(4 pi G rho / 3).
inline double omega_crit_uniform(double rho) {
  return std::sqrt(4.0 * std::numbers::pi * G * rho / 3.0);
}

// Dynamical time of a body of density rho: t_dyn = 1 / sqrt(G rho), s (the unit of the scene's t_end_tdyn).
inline double t_dyn(double rho) {
  return 1.0 / std::sqrt(G * rho);
}

} // namespace rubble::physics
