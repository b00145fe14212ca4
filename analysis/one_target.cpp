#include "analysis/one_target.hpp"

#include "analysis/spin.hpp"

#include <cmath>
#include <set>

namespace rubble::analysis {

Spread spread_of(const std::vector<double>& values) {
  Spread s;
  double sum = 0;
  for (double v : values)
    if (std::isfinite(v)) {
      sum += v;
      ++s.n;
    }
  if (s.n == 0) return s;
  s.mean = sum / s.n;
  if (s.n < 2) return s;
  double ss = 0;
  for (double v : values)
    if (std::isfinite(v)) ss += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(ss / (s.n - 1));
  return s;
}

OneTargetK one_target_K(const std::vector<Group>& groups, const BodiesDerived& bodies) {
  OneTargetK out;
  std::set<int> replicas;
  for (const auto& g : groups)
    for (const auto& r : g.rows) replicas.insert(r.replica);
  if (replicas.size() < 2) return out;
  std::vector<double> vline, law;
  for (int k : replicas) {
    std::vector<GroupFit> fits;
    for (const auto& g : groups) {
      Group own;
      own.key = g.key;
      for (std::size_t i = 0; i < g.rows.size(); ++i)
        if (g.rows[i].replica == k) {
          own.v_imp_mps.push_back(g.v_imp_mps[i]);
          own.M_LR_over_M_tot.push_back(g.M_LR_over_M_tot[i]);
          own.rows.push_back(g.rows[i]);
        }
      if (!own.rows.empty()) fits.push_back(group_fit(own, bodies));
    }
    const SpinFit spin = spin_fit(fits, bodies);
    out.targets.push_back({k, spin.K_vline.value, spin.K_law.value});
    vline.push_back(spin.K_vline.value);
    law.push_back(spin.K_law.value);
  }
  out.vline = spread_of(vline);
  out.law = spread_of(law);
  return out;
}

} // namespace rubble::analysis
