#include "analysis/bootstrap.hpp"

#include "analysis/spin.hpp"
#include "solver/core/stats.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <random>
#include <set>

namespace rubble::analysis {
namespace {

// Row indices of each point of a group (group rows are sorted by speed).
std::vector<std::vector<std::size_t>> point_rows(const Group& g) {
  std::vector<std::vector<std::size_t>> out;
  for (std::size_t i = 0; i < g.v_imp_mps.size(); ++i) {
    if (out.empty() || !speed_equal(g.v_imp_mps[out.back().front()], g.v_imp_mps[i])) out.emplace_back();
    out.back().push_back(i);
  }
  return out;
}

} // namespace

double finite_fraction(const std::vector<double>& values) {
  if (values.empty()) return 1;
  const auto n = std::count_if(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
  return static_cast<double>(n) / static_cast<double>(values.size());
}

Interval interval_of(const std::vector<double>& values, int resamples) {
  std::vector<double> finite;
  for (double v : values)
    if (std::isfinite(v)) finite.push_back(v);
  if (finite.size() < kResolvedFraction * resamples) return {};
  return {quantile(finite, 0.025), quantile(finite, 0.975)};
}

Group group_resample_replicas(const Group& g, const std::vector<int>& drawn) {
  Group s;
  s.key = g.key;
  for (const auto& rows : point_rows(g)) {
    const std::size_t m = rows.size();
    double mean = 0;
    for (auto i : rows) mean += g.M_LR_over_M_tot[i];
    mean /= static_cast<double>(m);
    // sqrt(m/(m-1)): the resampled mean's variance is then s^2/m, not (m-1)/m of it.
    const double inflate = m >= 2 ? std::sqrt(m / (m - 1.0)) : 0.0;
    for (int replica : drawn)
      for (auto i : rows)
        if (g.rows[i].replica == replica) {
          s.v_imp_mps.push_back(g.v_imp_mps[i]);
          s.M_LR_over_M_tot.push_back(mean + inflate * (g.M_LR_over_M_tot[i] - mean));
        }
  }
  return s;
}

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

// Two-sided 95% Student t quantile for dof degrees of freedom, over the normal's 1.96: the factor by which
// a percentile interval from few units is widened (an "expanded" percentile interval).
double expansion(int dof) {
  if (dof < 1) return not_a_number;
  return stats::t_quantile(0.975, dof) / 1.96;
}

Interval expand(const Interval& i, double estimate, double factor) {
  if (!std::isfinite(i.lo) || !std::isfinite(i.hi) || !std::isfinite(factor)) return {}; // too few units
  if (!std::isfinite(estimate)) return i;
  return {estimate - factor * std::max(0.0, estimate - i.lo),
          estimate + factor * std::max(0.0, i.hi - estimate)};
}

namespace {

// One oblique geometry's values over the resamples.
struct ObliqueSamples {
  std::vector<double> free_alpha, free_A, con_alpha, con_A, ratio_mean;
  std::vector<std::vector<double>> q_law, q_vline, ratio_law, ratio_vline; // per group of the full fit
};

bool same_geometry(const ObliqueFit& a, const ObliqueFit& b) {
  return std::abs(a.abs_b - b.abs_b) <= 1e-6 && std::abs(a.delta_deg - b.delta_deg) <= 1e-6;
}

void oblique_record(const std::vector<ObliqueFit>& full, const std::vector<ObliqueFit>& resampled,
                    std::vector<ObliqueSamples>& samples) {
  for (std::size_t k = 0; k < full.size(); ++k) {
    auto& s = samples[k];
    const ObliqueFit* r = nullptr;
    for (const auto& f : resampled)
      if (same_geometry(f, full[k])) r = &f;
    s.free_alpha.push_back(r ? r->free.alpha : not_a_number);
    s.free_A.push_back(r ? r->free.A : not_a_number);
    s.con_alpha.push_back(r ? r->constrained.alpha : not_a_number);
    s.con_A.push_back(r ? r->constrained.A : not_a_number);
    s.ratio_mean.push_back(r ? r->ratio_law_mean : not_a_number);
    s.q_law.resize(full[k].per_group.size());
    s.q_vline.resize(full[k].per_group.size());
    s.ratio_law.resize(full[k].per_group.size());
    s.ratio_vline.resize(full[k].per_group.size());
    for (std::size_t gi = 0; gi < full[k].per_group.size(); ++gi) {
      const ObliqueGroupQstar* q = nullptr;
      if (r)
        for (const auto& x : r->per_group)
          if (group_key_equal(x.key, full[k].per_group[gi].key)) q = &x;
      s.q_law[gi].push_back(q ? q->qstar_law : not_a_number);
      s.q_vline[gi].push_back(q ? q->qstar_vline : not_a_number);
      s.ratio_law[gi].push_back(q ? q->ratio_law : not_a_number);
      s.ratio_vline[gi].push_back(q ? q->ratio_vline : not_a_number);
    }
  }
}

Interval clip(const Interval& i, double lo, double hi) {
  if (!std::isfinite(i.lo) || !std::isfinite(i.hi)) return i;
  return {std::clamp(i.lo, lo, hi), std::clamp(i.hi, lo, hi)};
}

} // namespace

Bootstrap bootstrap_compute(const std::vector<Group>& groups, const BodiesDerived& bodies,
                            const BootstrapOptions& opt, std::vector<ObliqueFit>* oblique) {
  Bootstrap b;
  b.resamples = opt.resamples;
  b.seed = opt.seed;
  // The units: replica indices, shared by every point and group (replica k is the same target everywhere,
  // so its runs are correlated: a strong pile is strong at every speed and spin). Resampled as clusters.
  std::set<int> replica_set;
  for (const auto& g : groups)
    for (const auto& r : g.rows) replica_set.insert(r.replica);
  const std::vector<int> replicas(replica_set.begin(), replica_set.end());
  const std::size_t R = replicas.size();
  const bool clusters = R >= 2;
  b.unit = clusters ? fmt::format("replicas ({} targets, each resampled with all its runs)", R)
                    : "runs within each group (no replicas)";
  // mt19937_64 is specified exactly by the standard; indices by modulo (bias < 1e-17): portable draws.
  std::mt19937_64 rng(opt.seed);
  const std::size_t G = groups.size();
  std::vector<std::vector<double>> vline(G), law(G);
  std::vector<double> K_vline, K_law, c_vline, c_law;
  std::vector<int> drawn(R);
  std::vector<ObliqueSamples> oblique_samples(oblique ? oblique->size() : 0);
  std::vector<GroupFit> full;
  for (const auto& g : groups) full.push_back(group_fit(g, bodies));
  const SpinFit spin = spin_fit(full, bodies);
  const std::size_t n_spin = spin.points.size();
  std::vector<std::vector<double>> ratio_vline(n_spin), ratio_law(n_spin);
  for (int r = 0; r < opt.resamples; ++r) {
    for (auto& d : drawn) d = replicas[rng() % std::max<std::size_t>(R, 1)];
    std::vector<GroupFit> fits;
    std::vector<Group> samples_of(oblique ? G : 0); // the resampled groups, for the oblique refits
    for (std::size_t gi = 0; gi < G; ++gi) {
      const Group& g = groups[gi];
      Group s;
      if (clusters) {
        s = group_resample_replicas(g, drawn);
      } else {
        s.key = g.key;
        const std::size_t n = g.v_imp_mps.size();
        for (std::size_t j = 0; j < n; ++j) {
          const std::size_t k = rng() % n;
          s.v_imp_mps.push_back(g.v_imp_mps[k]);
          s.M_LR_over_M_tot.push_back(g.M_LR_over_M_tot[k]);
        }
      }
      fits.push_back(group_fit(s, bodies));
      vline[gi].push_back(fits.back().vline.value_J_kg);
      law[gi].push_back(fits.back().law.value_J_kg);
      if (oblique) samples_of[gi] = std::move(s);
    }
    const SpinFit rs = spin_fit(fits, bodies);
    if (oblique && !oblique->empty()) {
      oblique_record(*oblique, oblique_fit_all(samples_of, fits, rs.K_law.value, bodies, true),
                     oblique_samples);
    }
    K_vline.push_back(rs.K_vline.value);
    K_law.push_back(rs.K_law.value);
    c_vline.push_back(rs.cstar_vline.value);
    c_law.push_back(rs.cstar_law.value);
    // A point the resample has no ratio for (its group or reference without a Q*) counts as missing.
    for (std::size_t k = 0; k < n_spin; ++k) {
      const SpinPoint* q = nullptr;
      for (const auto& x : rs.points)
        if (group_key_equal(x.key, spin.points[k].key)) q = &x;
      ratio_vline[k].push_back(q ? q->ratio_vline : not_a_number);
      ratio_law[k].push_back(q ? q->ratio_law : not_a_number);
    }
  }
  // Few units: widen the percentile interval about the estimate by t(dof)/1.96, dof = units - 1 (replicas)
  // or runs - 2 (a group's pairs bootstrap).
  const double f_clusters = expansion(static_cast<int>(R) - 1);
  for (std::size_t gi = 0; gi < G; ++gi) {
    const double f = clusters ? f_clusters : expansion(static_cast<int>(groups[gi].v_imp_mps.size()) - 2);
    b.vline.push_back(expand(interval_of(vline[gi], opt.resamples), full[gi].vline.value_J_kg, f));
    b.law.push_back(expand(interval_of(law[gi], opt.resamples), full[gi].law.value_J_kg, f));
    b.vline_finite.push_back(finite_fraction(vline[gi]));
    b.law_finite.push_back(finite_fraction(law[gi]));
  }
  b.K_vline_finite = finite_fraction(K_vline);
  b.K_law_finite = finite_fraction(K_law);
  std::size_t min_runs = 0;
  for (const auto& g : groups)
    min_runs = min_runs == 0 ? g.v_imp_mps.size() : std::min(min_runs, g.v_imp_mps.size());
  const double f_spin = clusters ? f_clusters : expansion(static_cast<int>(min_runs) - 2);
  b.K_vline = expand(interval_of(K_vline, opt.resamples), spin.K_vline.value, f_spin);
  b.K_law = expand(interval_of(K_law, opt.resamples), spin.K_law.value, f_spin);
  b.cstar_vline = expand(interval_of(c_vline, opt.resamples), spin.cstar_vline.value, f_spin);
  b.cstar_law = expand(interval_of(c_law, opt.resamples), spin.cstar_law.value, f_spin);
  for (std::size_t k = 0; k < n_spin; ++k) {
    b.spin_ratio_vline.push_back(
        expand(interval_of(ratio_vline[k], opt.resamples), spin.points[k].ratio_vline, f_spin));
    b.spin_ratio_law.push_back(
        expand(interval_of(ratio_law[k], opt.resamples), spin.points[k].ratio_law, f_spin));
  }
  for (std::size_t k = 0; oblique && k < oblique->size(); ++k) {
    auto& o = (*oblique)[k];
    const auto& smp = oblique_samples[k];
    const auto ci = [&](const std::vector<double>& v, double estimate) {
      return expand(interval_of(v, opt.resamples), estimate, f_spin);
    };
    o.free.alpha_ci95 = clip(ci(smp.free_alpha, o.free.alpha), 0.0, 1.0);
    o.free.A_ci95 = clip(ci(smp.free_A, o.free.A), 0.0, 1.0);
    o.constrained.alpha_ci95 = clip(ci(smp.con_alpha, o.constrained.alpha), o.alpha_geom, 1.0);
    o.constrained.A_ci95 = clip(ci(smp.con_A, o.constrained.A), 0.0, 1.0);
    o.spread = oblique_spread(smp.free_alpha, smp.free_A);
    o.ratio_law_mean_ci95 = ci(smp.ratio_mean, o.ratio_law_mean);
    for (std::size_t gi = 0; gi < o.per_group.size(); ++gi) {
      auto& q = o.per_group[gi];
      q.qstar_law_ci95 = ci(smp.q_law[gi], q.qstar_law);
      q.qstar_vline_ci95 = ci(smp.q_vline[gi], q.qstar_vline);
      q.ratio_law_ci95 = ci(smp.ratio_law[gi], q.ratio_law);
      q.ratio_vline_ci95 = ci(smp.ratio_vline[gi], q.ratio_vline);
    }
  }
  return b;
}

} // namespace rubble::analysis
