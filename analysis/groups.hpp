// Outcomes grouped by collision geometry and spin: one group per (b, delta_deg, P_spin_h) (METHOD 7).
#pragma once

#include "sweep/store.hpp"

#include <string>
#include <vector>

namespace rubble::analysis {

struct GroupKey {
  double b = 0, delta_deg = 90, P_spin_h = 0; // P_spin_h = +inf: no spin
};

// Same group: keys equal to 1e-6 (the grid is given to a few digits; inf equals inf).
bool group_key_equal(const GroupKey& a, const GroupKey& b);
// Same impact speed: equal to 1e-9 relative (one grid point's replicas).
bool speed_equal(double a, double b);
// "b=0.5 delta=90 P=6h" / "P=inf" for messages and file names.
std::string group_key_label(const GroupKey& key);
// A file-name-safe form, e.g. "b+0.50_d90".
std::string geometry_slug(double b, double delta_deg);
bool group_is_head_on_equatorial(const GroupKey& key);

struct Group {
  GroupKey key;
  std::vector<double> v_imp_mps, M_LR_over_M_tot; // sorted by v_imp
  std::vector<sweep::OutcomeRow> rows;            // the same order, for provenance
};

// Groups sorted by b, then delta, then P (no spin last).
std::vector<Group> groups_from_outcomes(const std::vector<sweep::OutcomeRow>& rows);

} // namespace rubble::analysis
