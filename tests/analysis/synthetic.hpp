// Synthetic campaigns drawn from the universal law, for the analysis tests.
#pragma once

#include "analysis/bodies.hpp"
#include "analysis/qstar.hpp"
#include "sweep/store.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace rubble::analysis::test {

inline constexpr double no_spin = std::numeric_limits<double>::infinity();

// Rows of one group with M_LR/M_tot = 1 - 0.5 Q_R / qstar (+ Gaussian noise of sigma when rng is given),
// at v = v* times each factor.
inline std::vector<sweep::OutcomeRow> law_group(const BodiesDerived& d, double b, double delta, double P,
                                                double qstar, const std::vector<double>& v_factors,
                                                double sigma = 0, std::mt19937_64* rng = nullptr) {
  std::vector<sweep::OutcomeRow> rows;
  const double v_star = bodies_v_for_Q_R(d, qstar);
  std::normal_distribution<double> noise(0.0, 1.0);
  for (double k : v_factors) {
    sweep::OutcomeRow r;
    r.b = b;
    r.delta_deg = delta;
    r.P_spin_h = P;
    r.v_imp_mps = k * v_star;
    r.M_LR_over_M_tot = universal_law(bodies_Q_R(d, r.v_imp_mps), qstar) + (rng ? sigma * noise(*rng) : 0.0);
    r.bodies = d.bodies;
    r.case_id = "synthetic";
    rows.push_back(r);
  }
  return rows;
}

// (omega / omega_crit)^2 of a period.
inline double omega_ratio_sq(const BodiesDerived& d, double P) {
  const double w = spin_omega_rad_s(P) / d.omega_crit_rad_s;
  return w * w;
}

} // namespace rubble::analysis::test
