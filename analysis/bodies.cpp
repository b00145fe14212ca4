#include "analysis/bodies.hpp"

#include "solver/scene/scene_physics.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <stdexcept>

namespace rubble::analysis {

sweep::Bodies bodies_default() {
  const BodiesNominal nominal = scene_bodies_nominal(SceneParams{});
  sweep::Bodies b;
  b.R_t_m = SceneParams{}.R_t_m;
  b.M_t_kg = nominal.M_t_kg;
  b.M_p_kg = nominal.M_p_kg;
  b.R_p_m = nominal.R_p_m;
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
  d.omega_crit_rad_s = physics::omega_crit(b.M_t_kg, b.R_t_m);
  return d;
}

double bodies_Q_R(const BodiesDerived& d, double v) {
  return 0.5 * d.mu_kg * v * v / d.M_tot_kg;
}

double bodies_v_for_Q_R(const BodiesDerived& d, double q) {
  return std::sqrt(2.0 * q * d.M_tot_kg / d.mu_kg);
}

} // namespace rubble::analysis
