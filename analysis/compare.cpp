#include "analysis/compare.hpp"

#include "analysis/summary.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <random>
#include <set>
#include <stdexcept>

namespace rubble::analysis {
namespace {

bool same_point(const sweep::OutcomeRow& a, const sweep::OutcomeRow& b) {
  return group_key_equal({a.b, a.delta_deg, a.P_spin_h}, {b.b, b.delta_deg, b.P_spin_h}) &&
         speed_equal(a.v_imp_mps, b.v_imp_mps);
}

struct Pair {
  const sweep::OutcomeRow *a, *b;
};

// The two sides of one group, the pairs in the same order (by speed, then replica).
struct PairedGroups {
  std::vector<Group> a, b;
};

Group group_of(const GroupKey& key, const std::vector<Pair>& pairs, bool side_b) {
  Group g;
  g.key = key;
  for (const auto& p : pairs) {
    const auto& row = side_b ? *p.b : *p.a;
    g.rows.push_back(row);
    g.v_imp_mps.push_back(row.v_imp_mps);
    g.M_LR_over_M_tot.push_back(row.M_LR_over_M_tot);
  }
  return g;
}

PairedGroups paired_groups(const std::vector<Pair>& pairs) {
  std::vector<sweep::OutcomeRow> rows_a;
  for (const auto& p : pairs) rows_a.push_back(*p.a);
  PairedGroups out;
  for (const auto& g : groups_from_outcomes(rows_a)) { // the analysis's group order
    std::vector<Pair> in;
    for (const auto& p : pairs)
      if (group_key_equal(g.key, {p.a->b, p.a->delta_deg, p.a->P_spin_h})) in.push_back(p);
    std::stable_sort(in.begin(), in.end(), [](const Pair& x, const Pair& y) {
      return x.a->v_imp_mps != y.a->v_imp_mps ? x.a->v_imp_mps < y.a->v_imp_mps : x.a->replica < y.a->replica;
    });
    out.a.push_back(group_of(g.key, in, false));
    out.b.push_back(group_of(g.key, in, true));
  }
  return out;
}

// Per point: each side's replica mean and spread (group_points), and the same of the paired differences.
std::vector<PairedPoint> paired_points(const PairedGroups& groups) {
  std::vector<PairedPoint> out;
  for (std::size_t gi = 0; gi < groups.a.size(); ++gi) {
    const Group &ga = groups.a[gi], &gb = groups.b[gi];
    Group d = ga; // the pairs' differences, in the same order
    for (std::size_t k = 0; k < d.M_LR_over_M_tot.size(); ++k)
      d.M_LR_over_M_tot[k] = gb.M_LR_over_M_tot[k] - ga.M_LR_over_M_tot[k];
    const auto pa = group_points(ga), pb = group_points(gb), pd = group_points(d);
    for (std::size_t i = 0; i < pa.size(); ++i) {
      PairedPoint p;
      p.key = ga.key;
      p.v_imp_mps = pa[i].v_imp_mps;
      p.n_pairs = pa[i].n;
      p.mean_a = pa[i].mean;
      p.mean_b = pb[i].mean;
      p.sd_a = pa[i].sd;
      p.sd_b = pb[i].sd;
      p.d_mean = pd[i].mean;
      p.sd = pd[i].sd;
      p.se = p.sd / std::sqrt(static_cast<double>(p.n_pairs));
      out.push_back(p);
    }
  }
  return out;
}

// The fits of one resample (or of the data): per group both estimators, then K and c*.
struct SideFits {
  std::vector<GroupFit> groups;
  SpinFit spin;
};

SideFits side_fits(const std::vector<Group>& groups, const BodiesDerived& bodies) {
  SideFits f;
  for (const auto& g : groups) f.groups.push_back(group_fit(g, bodies));
  f.spin = spin_fit(f.groups, bodies);
  return f;
}

// Resampled differences B - A, one vector per quantity.
struct Samples {
  std::vector<std::vector<double>> vline, law; // per group
  std::vector<double> K_vline, K_law, c_vline, c_law;
  void record(const SideFits& a, const SideFits& b) {
    for (std::size_t gi = 0; gi < a.groups.size(); ++gi) {
      vline[gi].push_back(b.groups[gi].vline.value_J_kg - a.groups[gi].vline.value_J_kg);
      law[gi].push_back(b.groups[gi].law.value_J_kg - a.groups[gi].law.value_J_kg);
    }
    K_vline.push_back(b.spin.K_vline.value - a.spin.K_vline.value);
    K_law.push_back(b.spin.K_law.value - a.spin.K_law.value);
    c_vline.push_back(b.spin.cstar_vline.value - a.spin.cstar_vline.value);
    c_law.push_back(b.spin.cstar_law.value - a.spin.cstar_law.value);
  }
};

PairedValue paired(double a, double b, const std::vector<double>& samples, int resamples, double factor) {
  PairedValue v{a, b, b - a, {}};
  v.d_ci95 = expand(interval_of(samples, resamples), v.d, factor);
  return v;
}

std::string signed_value(double x, const char* spec = "{:+.3g}") {
  return std::isfinite(x) ? fmt::format(fmt::runtime(spec), x) : "-";
}

std::string ci_text(const Interval& i) {
  return std::isfinite(i.lo) && std::isfinite(i.hi) ? fmt::format("[{:+.3g}, {:+.3g}]", i.lo, i.hi) : "-";
}

std::string value_text(double x) {
  return std::isfinite(x) ? fmt::format("{:.4g}", x) : "-";
}

std::string period_text(double P) {
  return std::isinf(P) ? "no spin" : fmt::format("{:g} h", P);
}

nlohmann::json paired_json(const PairedValue& v) {
  auto j = value_ci_json(v.d, v.d_ci95);
  j["a"] = json_number(v.a);
  j["b"] = json_number(v.b);
  return j;
}

nlohmann::json key_json(const GroupKey& k) {
  return {{"b", k.b}, {"delta_deg", k.delta_deg}, {"P_spin_h", json_number(k.P_spin_h)}};
}

} // namespace

std::string compare_side_label(const CompareSide& s) {
  std::string label = s.campaign;
  for (const auto& [k, v] : s.selection.items()) label += fmt::format(" {}={}", k, v.dump());
  return label;
}

Comparison compare_compute(const std::vector<sweep::OutcomeRow>& rows_a,
                           const std::vector<sweep::OutcomeRow>& rows_b, const BootstrapOptions& opt) {
  Comparison c;
  c.resamples = opt.resamples;
  c.seed = opt.seed;
  // Pairing: each run of A takes the first unused run of B at its point with its replica index.
  std::vector<Pair> pairs;
  std::vector<bool> used(rows_b.size(), false);
  for (const auto& ra : rows_a) {
    bool found = false;
    for (std::size_t j = 0; j < rows_b.size() && !found; ++j)
      if (!used[j] && rows_b[j].replica == ra.replica && same_point(ra, rows_b[j])) {
        used[j] = found = true;
        pairs.push_back({&ra, &rows_b[j]});
      }
    if (!found) c.unpaired.push_back({'a', ra});
  }
  for (std::size_t j = 0; j < rows_b.size(); ++j)
    if (!used[j]) c.unpaired.push_back({'b', rows_b[j]});
  if (pairs.empty())
    throw std::invalid_argument(fmt::format(
        "no run of A ({} runs) has a partner in B ({} runs) at the same (b, delta, P_spin, v_imp, replica)",
        rows_a.size(), rows_b.size()));
  if (!c.unpaired.empty())
    c.warnings.push_back(fmt::format("{} run(s) without a partner (listed under unpaired): the fits use the "
                                     "{} paired runs of each side only",
                                     c.unpaired.size(), pairs.size()));
  // Each side is fitted with its own bodies (Q_R depends on them); they should agree.
  // A pair is one target under two settings only when both sides built the same pile: piles of two SIMD
  // targets differ (docs/sweep.md, "SIMD targets").
  const auto two_targets = [](const Pair& p) {
    return !p.a->simd_target.empty() && !p.b->simd_target.empty() && p.a->simd_target != p.b->simd_target;
  };
  if (const auto first = std::find_if(pairs.begin(), pairs.end(), two_targets); first != pairs.end())
    c.warnings.push_back(fmt::format("{} of {} pairs ran on two SIMD targets (e.g. {} against {}): their "
                                     "piles differ, so those pairs are not one target under two settings and "
                                     "the paired intervals are too narrow; run both sides on one target",
                                     std::count_if(pairs.begin(), pairs.end(), two_targets), pairs.size(),
                                     first->a->simd_target, first->b->simd_target));
  std::vector<sweep::OutcomeRow> paired_a, paired_b;
  for (const auto& p : pairs) {
    paired_a.push_back(*p.a);
    paired_b.push_back(*p.b);
  }
  const auto bodies_a = bodies_resolve(paired_a, c.warnings), bodies_b = bodies_resolve(paired_b, c.warnings);
  if (!bodies_equal(bodies_a, bodies_b))
    c.warnings.push_back("the sides have different bodies: each side's Q*_RD uses its own");
  c.bodies = bodies_derive(bodies_a);
  const BodiesDerived derived_b = bodies_derive(bodies_b);

  const PairedGroups groups = paired_groups(pairs);
  c.points = paired_points(groups);
  const SideFits full_a = side_fits(groups.a, c.bodies), full_b = side_fits(groups.b, derived_b);

  // The paired bootstrap: one draw serves both sides.
  std::set<int> replica_set;
  for (const auto& p : pairs) replica_set.insert(p.a->replica);
  const std::vector<int> replicas(replica_set.begin(), replica_set.end());
  const std::size_t R = replicas.size(), G = groups.a.size();
  const bool clusters = R >= 2;
  c.unit = clusters ? fmt::format("replicas ({} targets, each drawn with all its runs on both sides)", R)
                    : "paired runs within each group (no replicas), the same draws on both sides";
  std::mt19937_64 rng(opt.seed); // specified exactly by the standard: portable draws
  Samples samples;
  samples.vline.resize(G);
  samples.law.resize(G);
  std::vector<int> drawn(R);
  for (int r = 0; r < opt.resamples; ++r) {
    std::vector<Group> sa(G), sb(G);
    if (clusters) {
      for (auto& d : drawn) d = replicas[rng() % R];
      for (std::size_t gi = 0; gi < G; ++gi) {
        sa[gi] = group_resample_replicas(groups.a[gi], drawn);
        sb[gi] = group_resample_replicas(groups.b[gi], drawn);
      }
    } else {
      for (std::size_t gi = 0; gi < G; ++gi) {
        const std::size_t n = groups.a[gi].v_imp_mps.size();
        sa[gi].key = sb[gi].key = groups.a[gi].key;
        for (std::size_t j = 0; j < n; ++j) {
          const std::size_t k = rng() % n;
          sa[gi].v_imp_mps.push_back(groups.a[gi].v_imp_mps[k]);
          sa[gi].M_LR_over_M_tot.push_back(groups.a[gi].M_LR_over_M_tot[k]);
          sb[gi].v_imp_mps.push_back(groups.b[gi].v_imp_mps[k]);
          sb[gi].M_LR_over_M_tot.push_back(groups.b[gi].M_LR_over_M_tot[k]);
        }
      }
    }
    samples.record(side_fits(sa, c.bodies), side_fits(sb, derived_b));
  }
  // Widened as bootstrap_compute does: dof = replicas - 1, or a group's paired runs - 2.
  const double f_clusters = expansion(static_cast<int>(R) - 1);
  std::size_t min_runs = 0;
  for (std::size_t gi = 0; gi < G; ++gi) {
    const std::size_t n = groups.a[gi].v_imp_mps.size();
    min_runs = min_runs == 0 ? n : std::min(min_runs, n);
    const double f = clusters ? f_clusters : expansion(static_cast<int>(n) - 2);
    PairedGroup pg;
    pg.key = groups.a[gi].key;
    pg.n_pairs = n;
    pg.qstar_vline = paired(full_a.groups[gi].vline.value_J_kg, full_b.groups[gi].vline.value_J_kg,
                            samples.vline[gi], opt.resamples, f);
    pg.qstar_law = paired(full_a.groups[gi].law.value_J_kg, full_b.groups[gi].law.value_J_kg, samples.law[gi],
                          opt.resamples, f);
    c.groups.push_back(pg);
  }
  const double f_spin = clusters ? f_clusters : expansion(static_cast<int>(min_runs) - 2);
  c.K_vline =
      paired(full_a.spin.K_vline.value, full_b.spin.K_vline.value, samples.K_vline, opt.resamples, f_spin);
  c.K_law = paired(full_a.spin.K_law.value, full_b.spin.K_law.value, samples.K_law, opt.resamples, f_spin);
  c.cstar_vline = paired(full_a.spin.cstar_vline.value, full_b.spin.cstar_vline.value, samples.c_vline,
                         opt.resamples, f_spin);
  c.cstar_law =
      paired(full_a.spin.cstar_law.value, full_b.spin.cstar_law.value, samples.c_law, opt.resamples, f_spin);
  return c;
}

nlohmann::json compare_to_json(const Comparison& c, const CompareSide& a, const CompareSide& b,
                               const nlohmann::json& differs) {
  const auto side = [](const CompareSide& s) {
    return nlohmann::json{
        {"db", s.db}, {"campaign", s.campaign}, {"selection", s.selection}, {"n_runs", s.n_runs}};
  };
  nlohmann::json j{{"a", side(a)},
                   {"b", side(b)},
                   {"differs", differs},
                   {"difference", "B - A"},
                   {"bootstrap", {{"resamples", c.resamples}, {"seed", c.seed}, {"unit", c.unit}}}};
  j["points"] = nlohmann::json::array();
  for (const auto& p : c.points) {
    auto o = key_json(p.key);
    o["v_imp_mps"] = p.v_imp_mps;
    o["n_pairs"] = p.n_pairs;
    o["M_LR_over_M_tot_a"] = json_number(p.mean_a);
    o["M_LR_over_M_tot_b"] = json_number(p.mean_b);
    o["sd_a"] = json_number(p.sd_a);
    o["sd_b"] = json_number(p.sd_b);
    o["dM_LR_over_M_tot"] = json_number(p.d_mean);
    o["sd"] = json_number(p.sd);
    o["se"] = json_number(p.se);
    j["points"].push_back(o);
  }
  j["groups"] = nlohmann::json::array();
  for (const auto& g : c.groups) {
    auto o = key_json(g.key);
    o["n_pairs"] = g.n_pairs;
    o["dqstar_vline"] = paired_json(g.qstar_vline);
    o["dqstar_law"] = paired_json(g.qstar_law);
    j["groups"].push_back(o);
  }
  j["dK_vline"] = paired_json(c.K_vline);
  j["dK_law"] = paired_json(c.K_law);
  j["dcstar_vline"] = paired_json(c.cstar_vline);
  j["dcstar_law"] = paired_json(c.cstar_law);
  j["unpaired"] = nlohmann::json::array();
  for (const auto& u : c.unpaired) {
    auto o = key_json({u.row.b, u.row.delta_deg, u.row.P_spin_h});
    o["side"] = std::string(1, u.side);
    o["case_id"] = u.row.case_id;
    o["v_imp_mps"] = u.row.v_imp_mps;
    o["replica"] = u.row.replica;
    j["unpaired"].push_back(o);
  }
  j["warnings"] = c.warnings;
  return j;
}

std::string compare_to_markdown(const Comparison& c, const CompareSide& a, const CompareSide& b,
                                const nlohmann::json& differs) {
  std::string md =
      fmt::format("# Paired comparison: B - A\n\n- A: `{}` ({} runs, {})\n- B: `{}` ({} runs, {})\n",
                  compare_side_label(a), a.n_runs, a.db, compare_side_label(b), b.n_runs, b.db);
  if (!differs.empty()) {
    md += "- They differ in:";
    for (const auto& [k, v] : differs.items())
      md += fmt::format(" `{}` {} -> {};", k, v[0].dump(), v[1].dump());
    md.back() = '\n';
  }
  md += fmt::format("- 95% intervals: paired bootstrap, {} resamples of {} (seed {})\n\n", c.resamples,
                    c.unit, c.seed);
  md += "## Per point\n\n| b | delta | spin | v_imp (m/s) | pairs | M_LR/M_tot A | B | dM_LR/M_tot | sd | se "
        "|\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& p : c.points)
    md += fmt::format("| {:g} | {:g} | {} | {:g} | {} | {} | {} | {} | {} | {} |\n", p.key.b, p.key.delta_deg,
                      period_text(p.key.P_spin_h), p.v_imp_mps, p.n_pairs, value_text(p.mean_a),
                      value_text(p.mean_b), signed_value(p.d_mean), value_text(p.sd), value_text(p.se));
  md +=
      "\n## Q*_RD per group (J/kg)\n\n| b | delta | spin | pairs | line A | line B | d line [95%] | law A | "
      "law B | d law [95%] |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& g : c.groups)
    md += fmt::format("| {:g} | {:g} | {} | {} | {} | {} | {} {} | {} | {} | {} {} |\n", g.key.b,
                      g.key.delta_deg, period_text(g.key.P_spin_h), g.n_pairs, value_text(g.qstar_vline.a),
                      value_text(g.qstar_vline.b), signed_value(g.qstar_vline.d),
                      ci_text(g.qstar_vline.d_ci95), value_text(g.qstar_law.a), value_text(g.qstar_law.b),
                      signed_value(g.qstar_law.d), ci_text(g.qstar_law.d_ci95));
  md += "\n## K and c*\n\n| estimator | A | B | B - A [95%] |\n|---|---|---|---|\n";
  const auto row = [&](const char* name, const PairedValue& v) {
    md += fmt::format("| {} | {} | {} | {} {} |\n", name, value_text(v.a), value_text(v.b), signed_value(v.d),
                      ci_text(v.d_ci95));
  };
  row("K (line)", c.K_vline);
  row("K (law)", c.K_law);
  row("c* (line)", c.cstar_vline);
  row("c* (law)", c.cstar_law);
  if (!c.unpaired.empty()) {
    md += "\n## Unpaired runs\n\n";
    for (const auto& u : c.unpaired)
      md += fmt::format("- {} only: {} v={:g} replica {} ({})\n", u.side == 'a' ? "A" : "B",
                        group_key_label({u.row.b, u.row.delta_deg, u.row.P_spin_h}), u.row.v_imp_mps,
                        u.row.replica, u.row.case_id);
  }
  if (!c.warnings.empty()) {
    md += "\n## Warnings\n\n";
    for (const auto& w : c.warnings) md += "- " + w + "\n";
  }
  return md;
}

std::string compare_to_csv(const Comparison& c) {
  std::string csv = "b,delta_deg,P_spin_h,v_imp_mps,n_pairs,mean_a,sd_a,mean_b,sd_b,d_mean,d_sd,d_se\n";
  const auto num = [](double x) { return std::isnan(x) ? std::string("nan") : fmt::format("{}", x); };
  for (const auto& p : c.points)
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", p.key.b, p.key.delta_deg, num(p.key.P_spin_h),
                       p.v_imp_mps, p.n_pairs, num(p.mean_a), num(p.sd_a), num(p.mean_b), num(p.sd_b),
                       num(p.d_mean), num(p.sd), num(p.se));
  return csv;
}

} // namespace rubble::analysis
