#include "analysis/bodies.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <stdexcept>

namespace rubble::analysis {

sweep::Bodies bodies_default() {
  constexpr double R_t = 1000.0, rho = 2000.0;
  sweep::Bodies b;
  b.R_t_m = R_t;
  b.M_t_kg = 4.0 / 3.0 * std::numbers::pi * R_t * R_t * R_t * rho;
  b.M_p_kg = 0.1 * b.M_t_kg;
  b.R_p_m = R_t * std::cbrt(0.1); // equal density: R scales with M^(1/3)
  return b;
}

BodiesDerived bodies_derive(const sweep::Bodies& b) {
  if (!(b.M_t_kg > 0 && b.M_p_kg > 0 && b.R_t_m > 0 && b.R_p_m > 0) || !std::isfinite(b.M_t_kg) ||
      !std::isfinite(b.M_p_kg) || !std::isfinite(b.R_t_m) || !std::isfinite(b.R_p_m))
    throw std::invalid_argument(fmt::format("bodies must have positive finite masses and radii (M_t {} kg, "
                                            "R_t {} m, M_p {} kg, R_p {} m)",
                                            b.M_t_kg, b.R_t_m, b.M_p_kg, b.R_p_m));
  BodiesDerived d;
  d.bodies = b;
  d.M_tot_kg = b.M_t_kg + b.M_p_kg;
  d.mu_kg = b.M_p_kg * b.M_t_kg / d.M_tot_kg;
  d.R_C1_m = std::cbrt(3.0 * d.M_tot_kg / (4.0 * std::numbers::pi * rho_C1_kgm3));
  d.omega_crit_rad_s = std::sqrt(G_SI * b.M_t_kg / (b.R_t_m * b.R_t_m * b.R_t_m));
  return d;
}

double bodies_Q_R(const BodiesDerived& d, double v) {
  return 0.5 * d.mu_kg * v * v / d.M_tot_kg;
}

double bodies_v_for_Q_R(const BodiesDerived& d, double q) {
  return std::sqrt(2.0 * q * d.M_tot_kg / d.mu_kg);
}

double spin_omega_rad_s(double P_spin_h) {
  if (std::isinf(P_spin_h)) return 0.0;
  return 2.0 * std::numbers::pi / (P_spin_h * 3600.0);
}

} // namespace rubble::analysis
