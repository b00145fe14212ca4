#include "analysis/bootstrap.hpp"

#include "analysis/spin.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace rubble::analysis {
namespace {

bool same_speed(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

// Row indices of each point of a group (group rows are sorted by speed).
std::vector<std::vector<std::size_t>> point_rows(const Group& g) {
  std::vector<std::vector<std::size_t>> out;
  for (std::size_t i = 0; i < g.v_imp_mps.size(); ++i) {
    if (out.empty() || !same_speed(g.v_imp_mps[out.back().front()], g.v_imp_mps[i])) out.emplace_back();
    out.back().push_back(i);
  }
  return out;
}

Interval interval_of(const std::vector<double>& values, int resamples) {
  std::vector<double> finite;
  for (double v : values)
    if (std::isfinite(v)) finite.push_back(v);
  if (finite.size() < 0.9 * resamples) return {};
  return {quantile(finite, 0.025), quantile(finite, 0.975)};
}

} // namespace

double quantile(std::vector<double> v, double p) {
  if (v.empty()) return not_a_number;
  std::sort(v.begin(), v.end());
  const double x = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(x));
  if (i + 1 >= v.size()) return v.back();
  return v[i] + (x - static_cast<double>(i)) * (v[i + 1] - v[i]);
}

std::vector<PointStats> group_points(const Group& g) {
  std::vector<PointStats> out;
  for (const auto& rows : point_rows(g)) {
    PointStats p;
    p.v_imp_mps = g.v_imp_mps[rows.front()];
    p.n = static_cast<int>(rows.size());
    double sum = 0;
    for (auto i : rows) sum += g.M_LR_over_M_tot[i];
    p.mean = sum / p.n;
    if (p.n >= 2) {
      double ss = 0;
      for (auto i : rows) ss += (g.M_LR_over_M_tot[i] - p.mean) * (g.M_LR_over_M_tot[i] - p.mean);
      p.sd = std::sqrt(ss / (p.n - 1));
    }
    out.push_back(p);
  }
  return out;
}

Bootstrap bootstrap_compute(const std::vector<Group>& groups, const BodiesDerived& bodies,
                            const BootstrapOptions& opt) {
  Bootstrap b;
  b.resamples = opt.resamples;
  b.seed = opt.seed;
  std::vector<std::vector<std::vector<std::size_t>>> points;
  std::vector<bool> by_runs;
  bool any_replicas = false, any_runs = false;
  for (const auto& g : groups) {
    points.push_back(point_rows(g));
    const bool replicas =
        std::any_of(points.back().begin(), points.back().end(), [](const auto& p) { return p.size() >= 2; });
    by_runs.push_back(!replicas);
    (replicas ? any_replicas : any_runs) = true;
  }
  b.unit = any_replicas && any_runs ? "replicas within each grid point (groups without replicas: runs)"
           : any_replicas           ? "replicas within each grid point"
                                    : "runs within each group (no replicas)";
  // mt19937_64 is specified exactly by the standard; indices by modulo (bias < 1e-17): portable draws.
  std::mt19937_64 rng(opt.seed);
  const std::size_t G = groups.size();
  std::vector<std::vector<double>> vline(G), law(G);
  std::vector<double> K_vline, K_law, c_vline, c_law;
  for (int r = 0; r < opt.resamples; ++r) {
    std::vector<GroupFit> fits;
    for (std::size_t gi = 0; gi < G; ++gi) {
      const Group& g = groups[gi];
      Group s;
      s.key = g.key;
      const std::size_t n = g.v_imp_mps.size();
      if (by_runs[gi]) {
        for (std::size_t j = 0; j < n; ++j) {
          const std::size_t k = rng() % n;
          s.v_imp_mps.push_back(g.v_imp_mps[k]);
          s.M_LR_over_M_tot.push_back(g.M_LR_over_M_tot[k]);
        }
      } else {
        for (const auto& rows : points[gi]) {
          const std::size_t m = rows.size();
          double mean = 0;
          for (auto i : rows) mean += g.M_LR_over_M_tot[i];
          mean /= static_cast<double>(m);
          const double inflate = m >= 2 ? std::sqrt(m / (m - 1.0)) : 0.0;
          for (std::size_t j = 0; j < m; ++j) {
            const std::size_t k = rows[rng() % m];
            s.v_imp_mps.push_back(g.v_imp_mps[k]);
            s.M_LR_over_M_tot.push_back(mean + inflate * (g.M_LR_over_M_tot[k] - mean));
          }
        }
      }
      fits.push_back(group_fit(s, bodies));
      vline[gi].push_back(fits.back().vline.value_J_kg);
      law[gi].push_back(fits.back().law.value_J_kg);
    }
    const SpinFit spin = spin_fit(fits, bodies);
    K_vline.push_back(spin.K_vline.value);
    K_law.push_back(spin.K_law.value);
    c_vline.push_back(spin.cstar_vline.value);
    c_law.push_back(spin.cstar_law.value);
  }
  for (std::size_t gi = 0; gi < G; ++gi) {
    b.vline.push_back(interval_of(vline[gi], opt.resamples));
    b.law.push_back(interval_of(law[gi], opt.resamples));
  }
  b.K_vline = interval_of(K_vline, opt.resamples);
  b.K_law = interval_of(K_law, opt.resamples);
  b.cstar_vline = interval_of(c_vline, opt.resamples);
  b.cstar_law = interval_of(c_law, opt.resamples);
  return b;
}

} // namespace rubble::analysis
