// The bodies of a collision and the quantities the analysis derives from them (METHOD 1, 8).
#pragma once

#include "solver/core/physics.hpp"
#include "sweep/store.hpp"

#include <string>
#include <vector>

namespace rubble::analysis {

inline constexpr double rho_C1_kgm3 = 1000.0; // density of the R_C1 sphere (METHOD 8)

struct BodiesDerived {
  sweep::Bodies bodies;
  double M_tot_kg = 0;         // M_t + M_p
  double mu_kg = 0;            // M_p M_t / M_tot
  double R_C1_m = 0;           // radius of M_tot at 1000 kg/m^3
  double omega_crit_rad_s = 0; // physics::omega_crit(M_t, R_t)
};

// The study's bodies (METHOD 1): the nominal bodies of the default scene (scene_bodies_nominal): R_t = 1000 m
// at 2000 kg/m^3, M_p = 0.1 M_t at equal density.
sweep::Bodies bodies_default();
// Derived quantities; throws std::invalid_argument for non-positive masses or radii.
BodiesDerived bodies_derive(const sweep::Bodies& bodies);

// Bodies equal to 1e-9 relative in every mass and radius.
bool bodies_equal(const sweep::Bodies& a, const sweep::Bodies& b);
// A row without bodies (imported without them): some mass or radius not positive.
bool bodies_missing(const sweep::Bodies& b);
// The bodies the rows record: the first row's that has them (a warning names the first row that disagrees);
// the study's, with a warning, when no row has any.
sweep::Bodies bodies_resolve(const std::vector<sweep::OutcomeRow>& rows, std::vector<std::string>& warnings);

// Reduced-mass specific impact energy Q_R = 0.5 mu v^2 / M_tot, J/kg.
double bodies_Q_R(const BodiesDerived& d, double v_imp_mps);
// The impact speed whose Q_R is q: the inverse of bodies_Q_R.
double bodies_v_for_Q_R(const BodiesDerived& d, double q_J_kg);

} // namespace rubble::analysis
