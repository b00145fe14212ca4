// Synthetic campaigns drawn from the universal law, for the analysis tests.
#pragma once

#include "analysis/bodies.hpp"
#include "analysis/oblique.hpp"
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
  const double w = physics::omega_from_period_h(P) / d.omega_crit_rad_s;
  return w * w;
}

// A head-on campaign at two spins, `replicas` runs per point, noise sigma per run plus an offset of sd
// sigma_target per replica shared by all its runs (a stronger or weaker pile, as measured:
// docs/measurements.md).
inline std::vector<sweep::OutcomeRow> replica_campaign(const BodiesDerived& d, double q0, double K,
                                                       int replicas, double sigma, std::mt19937_64& rng,
                                                       double sigma_target = 0) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> offset;
  for (int k = 0; k < replicas; ++k) offset.push_back(sigma_target * normal(rng));
  std::vector<sweep::OutcomeRow> rows;
  for (double P : {no_spin, 3.0}) {
    const double q = q0 * (1.0 - K * omega_ratio_sq(d, P));
    for (int k = 0; k < replicas; ++k) {
      auto g = law_group(d, 0, 90, P, q, {0.8, 0.9, 1.0, 1.1, 1.2}, sigma, &rng);
      for (auto& r : g) {
        r.replica = k;
        r.M_LR_over_M_tot += offset[k];
      }
      rows.insert(rows.end(), g.begin(), g.end());
    }
  }
  return rows;
}

// Head-on groups for every spin plus +b and -b groups whose outcomes obey the head-on law after rescaling
// with (alpha, A): M_LR/M_tot = (M^A_tot / M_tot) (1 - 0.5 Q^A_R / Q*_ref).
inline std::vector<sweep::OutcomeRow> oblique_campaign(const BodiesDerived& bodies, double qstar0, double K,
                                                       double abs_b, double alpha, double A) {
  std::vector<sweep::OutcomeRow> rows;
  for (double P : {no_spin, 6.0, 3.0}) {
    const double q = qstar0 * (1.0 - K * omega_ratio_sq(bodies, P));
    const auto head_on = law_group(bodies, 0, 90, P, q, {0.8, 0.9, 1.0, 1.1, 1.2});
    rows.insert(rows.end(), head_on.begin(), head_on.end());
    for (double sign : {+1.0, -1.0}) {
      // +b and -b at different rescaled energies x = Q^A_R / Q*.
      const std::vector<double> xs =
          sign > 0 ? std::vector<double>{0.2, 0.6, 1.0, 1.4} : std::vector<double>{0.4, 0.8, 1.2, 1.6};
      for (double x : xs) {
        ObliquePoint p{sign * abs_b, P, 1.0, 0.0, q};
        // Q^A_R is proportional to v^2: find v for this x from the value at v = 1.
        p.v_imp_mps = std::sqrt(x / oblique_rescale(p, bodies, alpha, A).x);
        const double M_A_tot = alpha * bodies.bodies.M_p_kg + A * bodies.bodies.M_t_kg;
        sweep::OutcomeRow r;
        r.b = p.b;
        r.delta_deg = 90;
        r.P_spin_h = P;
        r.v_imp_mps = p.v_imp_mps;
        r.M_LR_over_M_tot = M_A_tot / bodies.M_tot_kg * (1.0 - 0.5 * x);
        r.bodies = bodies.bodies;
        rows.push_back(r);
      }
    }
  }
  return rows;
}

// An oblique campaign with replicas, no spin: the head-on group (law with qstar0, 5 speeds) and the +b and -b
// groups rescaled with (alpha, A) as in oblique_campaign (4 energies each), `replicas` targets at every
// point; noise sigma per run plus an offset of sd sigma_target per replica shared by all its runs, head-on
// and oblique alike (the same pile is stronger or weaker everywhere).
inline std::vector<sweep::OutcomeRow> oblique_replica_campaign(const BodiesDerived& bodies, double qstar0,
                                                               double abs_b, double alpha, double A,
                                                               int replicas, double sigma,
                                                               double sigma_target, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> offset;
  for (int k = 0; k < replicas; ++k) offset.push_back(sigma_target * normal(rng));
  std::vector<sweep::OutcomeRow> rows;
  const double M_A_tot = alpha * bodies.bodies.M_p_kg + A * bodies.bodies.M_t_kg;
  for (int k = 0; k < replicas; ++k) {
    auto head_on = law_group(bodies, 0, 90, no_spin, qstar0, {0.7, 0.85, 1.0, 1.15, 1.3}, sigma, &rng);
    for (auto& r : head_on) {
      r.replica = k;
      r.M_LR_over_M_tot += offset[k];
    }
    rows.insert(rows.end(), head_on.begin(), head_on.end());
    for (double sign : {+1.0, -1.0}) {
      const std::vector<double> xs =
          sign > 0 ? std::vector<double>{0.3, 0.7, 1.1, 1.5} : std::vector<double>{0.5, 0.9, 1.3, 1.7};
      for (double x : xs) {
        ObliquePoint p{sign * abs_b, no_spin, 1.0, 0.0, qstar0};
        p.v_imp_mps = std::sqrt(x / oblique_rescale(p, bodies, alpha, A).x);
        sweep::OutcomeRow r;
        r.b = p.b;
        r.delta_deg = 90;
        r.P_spin_h = no_spin;
        r.v_imp_mps = p.v_imp_mps;
        r.M_LR_over_M_tot = M_A_tot / bodies.M_tot_kg * (1.0 - 0.5 * x) + sigma * normal(rng) + offset[k];
        r.bodies = bodies.bodies;
        r.replica = k;
        r.case_id = "synthetic";
        rows.push_back(r);
      }
    }
  }
  return rows;
}

} // namespace rubble::analysis::test
