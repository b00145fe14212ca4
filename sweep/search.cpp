#include "sweep/search.hpp"

#include "solver/core/stats.hpp"
#include "solver/scene/scene_config.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <tuple>

namespace rubble::sweep {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kMinStepFromVstar = 0.04; // a refining speed's least relative distance from v*

double speed_round(double v) {
  return std::round(v * 1000.0) / 1000.0;
}

// The bracket's local fit: a weighted (replica count) regression of the replica means on z = v^2 over the 4
// speeds nearest the bracket's centre (log distance; the bracket's ends always among them), and z* where it
// crosses the target (between the bracket's ends, else interpolated between them).
struct BracketFit {
  std::vector<SearchPoint> near;
  stats::LineFit line;
  double z_star = kNaN;
};

BracketFit bracket_fit(const std::vector<SearchPoint>& pts, const SearchPoint& a, const SearchPoint& b,
                       double t) {
  BracketFit f;
  const double centre = std::log(a.v_imp_mps * b.v_imp_mps) / 2;
  f.near = pts;
  std::stable_sort(f.near.begin(), f.near.end(), [&](const SearchPoint& x, const SearchPoint& y) {
    return std::abs(std::log(x.v_imp_mps) - centre) < std::abs(std::log(y.v_imp_mps) - centre);
  });
  if (f.near.size() > 4) f.near.resize(4);
  std::vector<double> z, m, w;
  for (const auto& p : f.near) {
    z.push_back(p.v_imp_mps * p.v_imp_mps);
    m.push_back(p.mean);
    w.push_back(p.n_values);
  }
  f.line = stats::line_fit(z, m, w);
  const double za = a.v_imp_mps * a.v_imp_mps, zb = b.v_imp_mps * b.v_imp_mps;
  f.z_star = f.line.slope < 0 ? (t - f.line.intercept) / f.line.slope : kNaN;
  if (!(f.z_star >= za && f.z_star <= zb)) // outside its own bracket: interpolate between the bracket's ends
    f.z_star = za + (zb - za) * (a.mean - t) / (a.mean - b.mean);
  return f;
}

// The fit's relative 95% half-width of z* (= of Q*): noise per unit weight from the larger of the replicas'
// pooled variance and the residual variance of the means; infinite without a falling slope or any dof.
double fit_halfwidth(const BracketFit& f, const std::map<double, std::vector<double>>& values) {
  double pure_ss = 0;
  int pure_dof = 0;
  for (const auto& p : f.near) {
    for (double x : values.at(p.v_imp_mps)) pure_ss += (x - p.mean) * (x - p.mean);
    pure_dof += p.n_values - 1;
  }
  const int resid_dof = static_cast<int>(f.near.size()) - 2;
  double s2 = kNaN;
  int dof = 0;
  if (pure_dof > 0) {
    s2 = pure_ss / pure_dof;
    dof = pure_dof;
  }
  if (resid_dof > 0 && !(f.line.rss / resid_dof <= s2)) {
    s2 = f.line.rss / resid_dof;
    dof = resid_dof;
  }
  if (!(f.line.slope < 0 && std::isfinite(s2))) return std::numeric_limits<double>::infinity();
  return stats::t_quantile(0.975, dof) * std::sqrt(f.line.crossing_variance(f.z_star, s2)) / f.z_star;
}

// Replica k is the same target at every speed, and a pile is stronger or weaker at all of them
// (docs/measurements.md, section 1): the runs are not independent, the R replicas are. Model each pile as a
// shift: one slope shared by all replicas (fitted within replicas) and an offset per replica, which gives R
// crossings z*_k. Their spread over sqrt(R), plus the shared slope's own error carried to the mean crossing:
// the relative 95% half-width (t with R - 1 dof); infinite until two replicas have runs near the bracket and
// the slope falls. (A slope per replica, fitted to its few runs close to v*, measured mostly run noise:
// docs/measurements.md, section 2.)
double replica_halfwidth(const BracketFit& f, int replicas, const std::vector<SearchObservation>& obs,
                         double t) {
  struct Sums {
    int n = 0;
    double z = 0, f = 0;
  };
  std::vector<Sums> per(replicas);
  std::vector<std::tuple<int, double, double>> runs; // replica, z, M_LR
  for (const auto& o : obs) {
    if (o.replica < 0 || o.replica >= replicas || !o.finished || !std::isfinite(o.M_LR)) continue;
    for (const auto& p : f.near)
      if (speed_round(o.v_imp_mps) == p.v_imp_mps) {
        const double z = p.v_imp_mps * p.v_imp_mps;
        runs.emplace_back(o.replica, z, o.M_LR);
        per[o.replica].n += 1;
        per[o.replica].z += z;
        per[o.replica].f += o.M_LR;
      }
  }
  // Replicas with a finished run near the bracket (a replica whose runs all failed there drops out).
  const int used =
      static_cast<int>(std::count_if(per.begin(), per.end(), [](const Sums& pk) { return pk.n > 0; }));
  double szz = 0, szf = 0;
  for (const auto& [k, z, m] : runs) {
    const double dz = z - per[k].z / per[k].n;
    szz += dz * dz;
    szf += dz * (m - per[k].f / per[k].n);
  }
  if (!(used >= 2 && szz > 0 && szf < 0)) return std::numeric_limits<double>::infinity();
  const double c1 = szf / szz;
  double res_ss = 0;
  for (const auto& [k, z, m] : runs) {
    const double r = m - per[k].f / per[k].n - c1 * (z - per[k].z / per[k].n);
    res_ss += r * r;
  }
  const int res_dof = static_cast<int>(runs.size()) - used - 1;
  std::vector<double> z_k;
  double dm_dc = 0; // d(mean crossing)/d(slope)
  for (const auto& pk : per) {
    if (pk.n == 0) continue;
    z_k.push_back(pk.z / pk.n + (t - pk.f / pk.n) / c1);
    dm_dc -= (t - pk.f / pk.n) / (c1 * c1) / used;
  }
  double m = 0, ss = 0;
  for (double z : z_k) m += z;
  m /= used;
  for (double z : z_k) ss += (z - m) * (z - m);
  double var = ss / (used - 1) / used;
  if (res_dof > 0) var += dm_dc * dm_dc * (res_ss / res_dof) / szz;
  return stats::t_quantile(0.975, used - 1) * std::sqrt(var) / f.z_star;
}

// Q* ~ v^2: h is half the relative width in v, and at least 4% so that the speeds near v* keep a lever arm
// for the slope (speeds crowded within 1-2% of v* measured run noise, not the slope); on the side with fewer
// speeds, within the speeds run so far (bracketing extends the range).
double next_speed(const BracketFit& f, const SearchState& s, const std::vector<SearchPoint>& pts) {
  const double h = std::clamp(0.5 * s.rel_halfwidth, kMinStepFromVstar, 0.1);
  int n_above = 0, n_below = 0;
  for (const auto& p : f.near) (p.v_imp_mps > s.v_star_mps ? n_above : n_below) += 1;
  const double v_next = s.v_star_mps * (n_above < n_below ? 1 + h : 1 - h);
  return std::clamp(v_next, pts.front().v_imp_mps, pts.back().v_imp_mps);
}

} // namespace

double search_q_per_v2(const SceneParams& p) {
  const double n_p = scene_projectile_count(p);
  const double ratio = n_p / p.N_t; // M_p / M_t
  return 0.5 * ratio / ((1 + ratio) * (1 + ratio));
}

SearchState search_step(const SearchSpec& spec, int replicas, const std::vector<SearchObservation>& obs,
                        double q_per_v2) {
  SearchState s;
  s.runs = static_cast<int>(obs.size());
  bool waiting = false;
  std::map<double, std::vector<double>> values; // speed -> finished values
  std::map<double, int> counts;
  for (const auto& o : obs) {
    const double v = speed_round(o.v_imp_mps);
    ++counts[v];
    values[v];
    if (!o.finished) waiting = true;
    if (o.finished && std::isfinite(o.M_LR)) values[v].push_back(o.M_LR);
  }
  for (const auto& [v, f] : values) {
    SearchPoint p{v, counts[v], static_cast<int>(f.size()), kNaN};
    if (!f.empty()) {
      double sum = 0;
      for (double x : f) sum += x;
      p.mean = sum / static_cast<double>(f.size());
    }
    s.points.push_back(p);
  }
  const int remaining = spec.max_runs - s.runs;
  const auto propose = [&](std::vector<double> speeds, const std::string& phase) {
    s.phase = phase;
    if (waiting) {
      s.phase = "waiting";
      return;
    }
    // Never a speed already run (its replicas are the same cases); nudge by 2 mm/s away from it.
    for (auto& v : speeds) {
      v = speed_round(v);
      for (int guard = 0; guard < 1000 && counts.count(speed_round(v)); ++guard) v = speed_round(v + 0.002);
    }
    if (static_cast<int>(speeds.size()) * replicas > remaining) {
      s.phase = "budget";
      return;
    }
    s.next_speeds = speeds;
  };
  if (obs.empty()) {
    propose({spec.v_lo_mps, 0.5 * (spec.v_lo_mps + spec.v_hi_mps), spec.v_hi_mps}, "start");
    if (s.phase == "budget") propose({spec.v_lo_mps, spec.v_hi_mps}, "start");
    return s;
  }
  std::vector<SearchPoint> pts;
  for (const auto& p : s.points)
    if (p.n_values > 0) pts.push_back(p);
  if (pts.empty()) {
    s.phase = waiting ? "waiting" : "failed";
    return s;
  }
  const double t = spec.target;
  const auto below = std::find_if(pts.begin(), pts.end(), [&](const SearchPoint& p) { return p.mean <= t; });
  if (below == pts.end()) {
    propose({pts.back().v_imp_mps * 1.25}, "bracketing");
    return s;
  }
  if (below == pts.begin()) {
    // Below the range the walk stops at the slowest speed the scene collides in time at (v_floor_mps: phase
    // `at_floor`, no run is wasted on a refusal). A speed refused all the same (the built piles' radii differ
    // from the nominal ones the floor comes from) is not nudged and tried again: phase `refused_below`.
    // The walk keeps kFloorMargin above the nominal floor: built piles' radii differ from the nominal ones
    // (a uniform 1-3 pile touched 1 ms/s too late at the floor itself).
    const double floor = spec.v_floor_mps > 0 ? std::ceil(spec.v_floor_mps * kFloorMargin * 1000) / 1000 : 0;
    if (floor > 0 && pts.front().v_imp_mps <= floor + 5e-4) {
      s.phase = waiting ? "waiting" : "at_floor";
      return s;
    }
    const double slower = speed_round(std::max(pts.front().v_imp_mps / 1.25, floor));
    if (counts.count(slower) && values.at(slower).empty()) {
      s.phase = waiting ? "waiting" : "refused_below";
      return s;
    }
    propose({slower}, "bracketing");
    return s;
  }
  const SearchPoint& a = *(below - 1);
  const SearchPoint& b = *below;
  s.bracket_lo_mps = a.v_imp_mps;
  s.bracket_hi_mps = b.v_imp_mps;
  const BracketFit fit = bracket_fit(pts, a, b, t);
  s.v_star_mps = std::sqrt(fit.z_star);
  s.qstar_J_kg = q_per_v2 * fit.z_star;
  s.rel_halfwidth = fit_halfwidth(fit, values);
  if (replicas >= 2 && fit.line.slope < 0) {
    const double rel = replica_halfwidth(fit, replicas, obs, t);
    if (!(rel <= s.rel_halfwidth)) s.rel_halfwidth = rel; // the larger of the two
  }
  if (s.rel_halfwidth <= spec.rel_tol) {
    s.phase = waiting ? "waiting" : "converged";
    return s;
  }
  propose({next_speed(fit, s, pts)}, "refining");
  return s;
}

std::vector<Case> search_cases(const SearchGroup& g, const std::vector<double>& speeds) {
  std::vector<Case> out;
  for (double v : speeds) {
    SceneParams p = g.base;
    p.v_imp_mps = v;
    for (int k = 0; k < g.replicas.count; ++k)
      out.push_back(case_make(replica_params(p, k, g.replicas), g.origin));
  }
  return out;
}

std::vector<std::vector<SearchCaseRow>> search_cases_stored(const Campaign& c, const Store& store) {
  std::vector<std::vector<SearchCaseRow>> out(c.searches.size());
  if (c.searches.empty()) return out;
  const std::string name = c.name;
  const auto table = store.query(
      "SELECT c.case_id, c.state, c.scene_json, r.M_LR_over_M_tot, CASE WHEN json_valid(r.result_json) THEN "
      "json_extract(r.result_json, '$.numerics.simd_target') END FROM cases c JOIN campaign_cases cc ON "
      "cc.case_id = c.case_id JOIN campaigns g ON g.campaign_id = cc.campaign_id LEFT JOIN results r ON "
      "r.case_id = c.case_id WHERE g.name = ? ORDER BY c.case_id",
      {name});
  for (const auto& row : table.rows) {
    if (!row.at(2)) continue;
    const auto scene = nlohmann::json::parse(*row[2], nullptr, false);
    if (scene.is_discarded() || !scene.contains("v_imp_mps")) continue;
    SceneParams p;
    try {
      p = scene_from_json(scene, "stored case");
    } catch (...) {
      continue;
    }
    for (std::size_t gi = 0; gi < c.searches.size(); ++gi) {
      const auto& g = c.searches[gi];
      SceneParams point = g.base;
      point.v_imp_mps = p.v_imp_mps;
      if (p.replica < 0 || p.replica >= g.replicas.count) continue;
      Case k = case_make(replica_params(point, p.replica, g.replicas), g.origin);
      if (k.id != *row[0]) continue;
      SearchCaseRow r{*row[0], row.at(1).value_or("pending"), std::move(k), kNaN, ""};
      if (row.at(3)) r.M_LR = std::stod(*row[3]);
      r.simd_target = row.at(4).value_or("");
      out[gi].push_back(std::move(r));
      break;
    }
  }
  return out;
}

std::string search_status_lines(const Campaign& c, const Store& store) {
  std::string out;
  const auto stored = search_cases_stored(c, store);
  for (std::size_t gi = 0; gi < c.searches.size(); ++gi) {
    const auto& g = c.searches[gi];
    std::vector<SearchObservation> obs;
    for (const auto& r : stored[gi])
      obs.push_back({r.kase.params.v_imp_mps, r.kase.params.replica, r.state == "done" || r.state == "failed",
                     r.state == "done" ? r.M_LR : kNaN});
    const auto s = search_step(g.spec, g.replicas.count, obs, search_q_per_v2(g.base));
    std::string next;
    for (double v : s.next_speeds) next += fmt::format("{}{:g}", next.empty() ? "" : ", ", v);
    out += fmt::format(
        "search {} ({}): {}, {}/{} runs, bracket {}, v* {}, Q* {}{}\n", g.label, g.origin, s.phase, s.runs,
        g.spec.max_runs,
        std::isfinite(s.bracket_lo_mps) ? fmt::format("[{:g}, {:g}] m/s", s.bracket_lo_mps, s.bracket_hi_mps)
                                        : std::string("none yet"),
        std::isfinite(s.v_star_mps) ? fmt::format("{:.3f} m/s", s.v_star_mps) : std::string("-"),
        std::isfinite(s.qstar_J_kg)
            ? fmt::format("{:.4g} J/kg +- {}", s.qstar_J_kg,
                          std::isfinite(s.rel_halfwidth) ? fmt::format("{:.1f}%", 100 * s.rel_halfwidth)
                                                         : std::string("?"))
            : std::string("-"),
        next.empty() ? "" : "; next v_imp_mps " + next);
    if (s.phase == "at_floor")
      out += fmt::format(
          "  every run is at or below the target down to {:g} m/s, the slowest speed this scene "
          "collides in time at (and a 3% margin): its threshold lies lower; raise t_end_tdyn or lower "
          "start_distance_Rt to search there\n",
          std::ceil(g.spec.v_floor_mps * kFloorMargin * 1000) / 1000);
  }
  return out;
}

} // namespace rubble::sweep
