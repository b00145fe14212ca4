// K as a study with one target would have measured it. The study ran every collision on one pile, so its K
// is one pile's draw. Here each replica's runs are fitted alone (its groups' Q*_RD by both estimators, then
// K through 1, as spin_fit does for all runs) and the spread of these per-target K over the replicas is the
// scatter of a one-target study of the same design (docs/analysis.md, "One target's K").
#pragma once

#include "analysis/bodies.hpp"
#include "analysis/groups.hpp"
#include "analysis/qstar.hpp"

#include <vector>

namespace rubble::analysis {

struct TargetK {
  int replica = 0;
  double K_vline = not_a_number, K_law = not_a_number;
};

// Mean and sample standard deviation of the finite values (sd NaN below 2 of them).
struct Spread {
  double mean = not_a_number, sd = not_a_number;
  int n = 0;
};
Spread spread_of(const std::vector<double>& values);

struct OneTargetK {
  std::vector<TargetK> targets; // by replica index; empty with fewer than 2 replicas
  Spread vline, law;
};

// Per replica: the groups restricted to its runs, fitted, and K by spin_fit. Computed when the rows hold
// at least 2 replica indices; a replica whose runs give no K (no spin pair, or a group without a crossing
// estimate) has NaN there and is left out of that estimator's spread.
OneTargetK one_target_K(const std::vector<Group>& groups, const BodiesDerived& bodies);

} // namespace rubble::analysis
