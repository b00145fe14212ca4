#include "sweep/search.hpp"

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

// Two-sided 95% Student t quantile (0.975) for dof degrees of freedom.
double t975(int dof) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (dof < 1) return std::numeric_limits<double>::infinity();
  if (dof <= 30) return table[dof - 1];
  return 1.96 + 2.4 / dof; // within 0.002 of the quantile beyond 30
}

double speed_round(double v) {
  return std::round(v * 1000.0) / 1000.0;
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
    propose({pts.front().v_imp_mps / 1.25}, "bracketing");
    return s;
  }
  const SearchPoint& a = *(below - 1);
  const SearchPoint& b = *below;
  s.bracket_lo_mps = a.v_imp_mps;
  s.bracket_hi_mps = b.v_imp_mps;
  // The 4 speeds nearest the bracket's centre (log distance): the bracket's ends always among them.
  const double centre = std::log(a.v_imp_mps * b.v_imp_mps) / 2;
  std::vector<SearchPoint> near = pts;
  std::stable_sort(near.begin(), near.end(), [&](const SearchPoint& x, const SearchPoint& y) {
    return std::abs(std::log(x.v_imp_mps) - centre) < std::abs(std::log(y.v_imp_mps) - centre);
  });
  if (near.size() > 4) near.resize(4);
  double W = 0, Z = 0, F = 0;
  for (const auto& p : near) {
    W += p.n_values;
    Z += p.n_values * p.v_imp_mps * p.v_imp_mps;
    F += p.n_values * p.mean;
  }
  const double zbar = Z / W, fbar = F / W;
  double Szz = 0, Szf = 0;
  for (const auto& p : near) {
    const double z = p.v_imp_mps * p.v_imp_mps;
    Szz += p.n_values * (z - zbar) * (z - zbar);
    Szf += p.n_values * (z - zbar) * (p.mean - fbar);
  }
  const double slope = Szf / Szz, intercept = fbar - slope * zbar;
  const double za = a.v_imp_mps * a.v_imp_mps, zb = b.v_imp_mps * b.v_imp_mps;
  double z_star = slope < 0 ? (t - intercept) / slope : kNaN;
  if (!(z_star >= za && z_star <= zb)) // outside its own bracket: interpolate between the bracket's ends
    z_star = za + (zb - za) * (a.mean - t) / (a.mean - b.mean);
  s.v_star_mps = std::sqrt(z_star);
  s.qstar_J_kg = q_per_v2 * z_star;
  // Noise per unit weight: the replicas' pooled variance, or the residual variance of the means.
  double pure_ss = 0, resid_ss = 0;
  int pure_dof = 0;
  const int resid_dof = static_cast<int>(near.size()) - 2;
  for (const auto& p : near) {
    for (double x : values[p.v_imp_mps]) pure_ss += (x - p.mean) * (x - p.mean);
    pure_dof += p.n_values - 1;
    const double r = p.mean - (intercept + slope * p.v_imp_mps * p.v_imp_mps);
    resid_ss += p.n_values * r * r;
  }
  double s2 = kNaN;
  int dof = 0;
  if (pure_dof > 0) {
    s2 = pure_ss / pure_dof;
    dof = pure_dof;
  }
  if (resid_dof > 0 && !(resid_ss / resid_dof <= s2)) {
    s2 = resid_ss / resid_dof;
    dof = resid_dof;
  }
  if (slope < 0 && std::isfinite(s2)) {
    const double dz = z_star - zbar;
    const double se_z = std::sqrt(s2 / (slope * slope) * (1.0 / W + dz * dz / Szz));
    s.rel_halfwidth = t975(dof) * se_z / z_star;
  }
  // Replica k is the same target at every speed, and a pile is stronger or weaker at all of them
  // (docs/measurements.md, section 1): the runs are not independent, the R replicas are. Model each pile
  // as a shift: one slope shared by all replicas (fitted within replicas) and an offset per replica, which
  // gives R crossings z*_k. Their spread over sqrt(R), plus the shared slope's own error carried to the mean
  // crossing, bounds the uncertainty from below when it is the larger. (A slope per replica, fitted to its
  // few runs close to v*, measured mostly run noise: docs/measurements.md, section 2.)
  if (replicas >= 2 && slope < 0) {
    struct Sums {
      int n = 0;
      double z = 0, f = 0;
    };
    std::vector<Sums> per(replicas);
    std::vector<std::tuple<int, double, double>> runs; // replica, z, M_LR
    for (const auto& o : obs) {
      if (o.replica < 0 || o.replica >= replicas || !o.finished || !std::isfinite(o.M_LR)) continue;
      for (const auto& p : near)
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
    for (const auto& [k, z, f] : runs) {
      const double dz = z - per[k].z / per[k].n;
      szz += dz * dz;
      szf += dz * (f - per[k].f / per[k].n);
    }
    if (used >= 2 && szz > 0 && szf < 0) {
      const double c1 = szf / szz;
      double res_ss = 0;
      for (const auto& [k, z, f] : runs) {
        const double r = f - per[k].f / per[k].n - c1 * (z - per[k].z / per[k].n);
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
      const double rel = t975(used - 1) * std::sqrt(var) / z_star;
      if (!(rel <= s.rel_halfwidth)) s.rel_halfwidth = rel;
    } else {
      s.rel_halfwidth =
          std::numeric_limits<double>::infinity(); // not yet two replicas with runs, or no slope
    }
  }
  if (s.rel_halfwidth <= spec.rel_tol) {
    s.phase = waiting ? "waiting" : "converged";
    return s;
  }
  // Q* ~ v^2: h is half the relative width in v, and at least 4% so that the speeds near v* keep a lever
  // arm for the slope (speeds crowded within 1-2% of v* measured run noise, not the slope).
  const double h = std::clamp(0.5 * s.rel_halfwidth, kMinStepFromVstar, 0.1);
  int n_above = 0, n_below = 0;
  for (const auto& p : near) (p.v_imp_mps > s.v_star_mps ? n_above : n_below) += 1;
  double v_next = s.v_star_mps * (n_above < n_below ? 1 + h : 1 - h);
  v_next = std::clamp(v_next, pts.front().v_imp_mps, pts.back().v_imp_mps); // bracketing extends the range
  propose({v_next}, "refining");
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
      "SELECT c.case_id, c.state, c.scene_json, r.M_LR_over_M_tot FROM cases c JOIN campaign_cases cc ON "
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
      SearchCaseRow r{*row[0], row.at(1).value_or("pending"), std::move(k), kNaN};
      if (row.at(3)) r.M_LR = std::stod(*row[3]);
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
  }
  return out;
}

} // namespace rubble::sweep
