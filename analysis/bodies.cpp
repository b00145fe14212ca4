#include "analysis/bodies.hpp"

#include "solver/scene/scene_physics.hpp"

#include <algorithm>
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

bool bodies_equal(const sweep::Bodies& a, const sweep::Bodies& b) {
  const auto close = [](double x, double y) {
    return std::abs(x - y) <= 1e-9 * std::max(std::abs(x), std::abs(y));
  };
  return close(a.M_t_kg, b.M_t_kg) && close(a.R_t_m, b.R_t_m) && close(a.M_p_kg, b.M_p_kg) &&
         close(a.R_p_m, b.R_p_m);
}

bool bodies_missing(const sweep::Bodies& b) {
  return !(b.M_t_kg > 0 && b.M_p_kg > 0 && b.R_t_m > 0 && b.R_p_m > 0);
}

sweep::Bodies bodies_resolve(const std::vector<sweep::OutcomeRow>& rows, std::vector<std::string>& warnings) {
  const sweep::OutcomeRow* first = nullptr;
  for (const auto& r : rows) {
    if (bodies_missing(r.bodies)) continue;
    if (!first) {
      first = &r;
    } else if (!bodies_equal(first->bodies, r.bodies)) {
      warnings.push_back(fmt::format("case {} has other bodies than case {}: all fits use the latter's",
                                     r.case_id, first->case_id));
      break;
    }
  }
  if (first) return first->bodies;
  warnings.push_back("no row records its bodies: using the study's (METHOD 1)");
  return bodies_default();
}

} // namespace rubble::analysis
