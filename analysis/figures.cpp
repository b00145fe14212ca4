#include "analysis/figures.hpp"

#include "solver/io/atomic_file.hpp"

#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <map>
#include <set>
#include <spawn.h>
#include <stdexcept>
#include <sys/wait.h>

extern char** environ;

namespace rubble::analysis {
namespace fs = std::filesystem;
namespace {

std::string num(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return fmt::format("{}", x);
}

// Runs python on a script without a shell (no quoting issues); returns the exit status, or -1 if it could not
// start.
int python_run(const PlotEnvironment& env, const std::string& script, const std::vector<std::string>& args) {
  std::vector<std::string> argv_s{env.python.string(), (env.scripts_dir / script).string()};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

struct Drawer {
  Summary& s;
  const fs::path& out;
  const PlotEnvironment& env;
  int failures = 0;

  // Writes the CSV, runs the script on it, records the figure.
  void draw(const std::string& kind, const std::string& stem, const std::string& csv,
            const std::string& script, std::vector<std::string> extra = {}) {
    FigureRecord rec{kind, stem + ".png", stem + ".csv", false, ""};
    file_write_atomic(out / rec.csv, csv);
    rec.written = figure_draw(env, script, out / rec.csv, out / rec.png, extra, &rec.note);
    if (!rec.written) ++failures;
    s.figures.push_back(rec);
  }

  void skip(const std::string& kind, const std::string& note) {
    s.figures.push_back({kind, "", "", false, note});
  }
};

// The points of each geometry (b, delta), every spin.
std::map<std::pair<double, double>, std::vector<std::size_t>> geometries(const Summary& s) {
  std::map<std::pair<double, double>, std::vector<std::size_t>> out;
  for (std::size_t i = 0; i < s.groups.size(); ++i)
    out[{s.groups[i].key.b, s.groups[i].key.delta_deg}].push_back(i);
  return out;
}

void outcomes_figures(Drawer& d) {
  for (const auto& [geom, idx] : geometries(d.s)) {
    // point_*: the replicas of the run's grid point (mean, sample sd, count), drawn as error bars.
    std::string csv = "P_spin_h,v_imp_mps,M_LR_over_M_tot,line_fit,law_fit,point_mean,point_sd,point_n\n";
    for (auto i : idx) {
      const auto& g = d.s.groups[i];
      const auto& f = d.s.fits[i];
      static const std::vector<PointStats> none;
      const auto& points = i < d.s.points.size() ? d.s.points[i] : none;
      for (std::size_t k = 0; k < g.v_imp_mps.size(); ++k) {
        const double v = g.v_imp_mps[k];
        const PointStats* p = nullptr;
        for (const auto& q : points)
          if (std::abs(q.v_imp_mps - v) <= 1e-9 * v) p = &q;
        csv += fmt::format("{},{},{},{},{},{},{},{}\n", num(g.key.P_spin_h), num(v),
                           num(g.M_LR_over_M_tot[k]), num(f.vline.intercept + f.vline.slope_per_mps * v),
                           num(universal_law(bodies_Q_R(d.s.bodies, v), f.law.value_J_kg)),
                           num(p ? p->mean : NAN), num(p ? p->sd : NAN), p ? p->n : 0);
      }
    }
    d.draw("outcomes", "outcomes_" + geometry_slug(geom.first, geom.second), csv, "plot_outcomes.py",
           {"--title", fmt::format("b = {:g}, delta = {:g} deg", geom.first, geom.second)});
  }
}

void provenance_figures(Drawer& d) {
  bool any = false;
  for (const auto& [geom, idx] : geometries(d.s)) {
    std::string csv = "P_spin_h,v_imp_mps,M_LR_over_M_tot,kind,bin_lo_deg,bin_hi_deg,mass_kg,mass_in_LR_kg,"
                      "fraction_held\n";
    bool have = false;
    for (auto i : idx) {
      // The run nearest the threshold (M_LR/M_tot closest to 0.5) shows where the mass is lost.
      const auto& g = d.s.groups[i];
      const sweep::OutcomeRow* best = nullptr;
      for (const auto& r : g.rows)
        if (!r.lon_mass_kg.empty() &&
            (!best || std::abs(r.M_LR_over_M_tot - 0.5) < std::abs(best->M_LR_over_M_tot - 0.5)))
          best = &r;
      if (!best) continue;
      have = true;
      const auto rows = [&](const char* kind, const auto& edges, const auto& mass, const auto& held) {
        for (std::size_t k = 0; k < mass.size() && k + 1 < edges.size() && k < held.size(); ++k)
          csv += fmt::format("{},{},{},{},{},{},{},{},{}\n", num(best->P_spin_h), num(best->v_imp_mps),
                             num(best->M_LR_over_M_tot), kind, num(edges[k]), num(edges[k + 1]), num(mass[k]),
                             num(held[k]), num(mass[k] > 0 ? held[k] / mass[k] : NAN));
      };
      rows("lon", best->lon_edges_deg, best->lon_mass_kg, best->lon_mass_in_LR_kg);
      rows("lat", best->lat_edges_deg, best->lat_mass_kg, best->lat_mass_in_LR_kg);
    }
    if (!have) continue;
    any = true;
    d.draw("provenance", "provenance_" + geometry_slug(geom.first, geom.second), csv, "plot_provenance.py",
           {"--title", fmt::format("b = {:g}, delta = {:g} deg (run nearest M_LR/M_tot = 0.5)", geom.first,
                                   geom.second)});
  }
  if (!any) d.skip("provenance", "no outcome carries provenance (e.g. imported tables): figure skipped");
}

void universal_figures(Drawer& d) {
  const std::string header = "b,delta_deg,P_spin_h,v_imp_mps,x,y,alpha,A\n";
  std::string plain = header, rescaled = header;
  for (std::size_t i = 0; i < d.s.groups.size(); ++i) {
    const auto& g = d.s.groups[i];
    const auto& law = d.s.fits[i].law;
    if (!std::isfinite(law.value_J_kg)) continue;
    for (std::size_t k = 0; k < g.v_imp_mps.size(); ++k) {
      const double x = bodies_Q_R(d.s.bodies, g.v_imp_mps[k]) / law.value_J_kg;
      plain += fmt::format("{},{},{},{},{},{},1,1\n", num(g.key.b), num(g.key.delta_deg), num(g.key.P_spin_h),
                           num(g.v_imp_mps[k]), num(x), num(g.M_LR_over_M_tot[k]));
      if (std::abs(g.key.b) <= 1e-6)
        rescaled += fmt::format("{},{},{},{},{},{},1,1\n", num(g.key.b), num(g.key.delta_deg),
                                num(g.key.P_spin_h), num(g.v_imp_mps[k]), num(x), num(g.M_LR_over_M_tot[k]));
    }
  }
  // Oblique points rescaled with their constrained (alpha, A), against their head-on reference.
  for (const auto& o : d.s.oblique) {
    if (!std::isfinite(o.constrained.alpha)) continue;
    for (const auto& p : o.points) {
      const auto r = oblique_rescale(p, d.s.bodies, o.constrained.alpha, o.constrained.A);
      rescaled +=
          fmt::format("{},{},{},{},{},{},{},{}\n", num(p.b), num(o.delta_deg), num(p.P_spin_h),
                      num(p.v_imp_mps), num(r.x), num(r.y), num(o.constrained.alpha), num(o.constrained.A));
    }
  }
  d.draw("universal_law", "universal_law", plain, "plot_universal.py", {"--ylabel", "M_LR / M_tot"});
  if (d.s.oblique.empty()) {
    // Without oblique groups the rescaled figure would repeat the plain one's head-on points.
    d.skip("universal_law_rescaled",
           "no oblique groups: nothing to rescale (universal_law has the head-on points)");
    return;
  }
  d.draw(
      "universal_law_rescaled", "universal_law_rescaled", rescaled, "plot_universal.py",
      {"--ylabel", "M_LR / M^A_tot (oblique: constrained alpha, A)", "--xlabel", "Q^A_R / Q*_RD (head-on)"});
}

void chi2_figures(Drawer& d) {
  for (const auto& o : d.s.oblique) {
    const auto stem = fmt::format("chi2_map_absb{:.2f}_d{:g}", o.abs_b, o.delta_deg);
    if (o.map.chi2.empty()) {
      d.skip("chi2_map", stem + ": no fit (see warnings)");
      continue;
    }
    std::string csv = "alpha,A,chi2\n";
    const std::size_t n = o.map.axis.size();
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        csv += fmt::format("{},{},{}\n", num(o.map.axis[i]), num(o.map.axis[j]), num(o.map.chi2[i * n + j]));
    // The minima's bootstrap 95% intervals as error bars, the valley (chi^2_min + 5.99 s^2) as a contour.
    const auto ci = [](const ObliqueBest& b) {
      return std::vector<std::string>{num(b.alpha_ci95.lo), num(b.alpha_ci95.hi), num(b.A_ci95.lo),
                                      num(b.A_ci95.hi)};
    };
    std::vector<std::string> args{"--alpha-geom",
                                  num(o.alpha_geom),
                                  "--free",
                                  num(o.free.alpha),
                                  num(o.free.A),
                                  "--constrained",
                                  num(o.constrained.alpha),
                                  num(o.constrained.A),
                                  "--title",
                                  fmt::format("|b| = {:g}", o.abs_b)};
    args.push_back("--free-ci");
    for (auto& x : ci(o.free)) args.push_back(x);
    args.push_back("--constrained-ci");
    for (auto& x : ci(o.constrained)) args.push_back(x);
    args.insert(args.end(), {"--level", num(o.free.chi2 + o.valley.delta_chi2)});
    d.draw("chi2_map", stem, csv, "plot_chi2.py", args);
  }
}

// Recipe 2: each oblique group's own Q*_RD over the head-on one, with the bootstrap intervals.
void oblique_qstar_figures(Drawer& d) {
  for (const auto& o : d.s.oblique) {
    const auto stem = fmt::format("oblique_qstar_absb{:.2f}_d{:g}", o.abs_b, o.delta_deg);
    if (o.per_group.empty()) continue;
    std::string csv = "b,P_spin_h,qstar_law,qstar_law_lo,qstar_law_hi,qstar_ref_law,ratio_law,ratio_law_lo,"
                      "ratio_law_hi,ratio_vline,ratio_vline_lo,ratio_vline_hi\n";
    for (const auto& q : o.per_group)
      csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", num(q.key.b), num(q.key.P_spin_h),
                         num(q.qstar_law), num(q.qstar_law_ci95.lo), num(q.qstar_law_ci95.hi),
                         num(q.qstar_ref_law), num(q.ratio_law), num(q.ratio_law_ci95.lo),
                         num(q.ratio_law_ci95.hi), num(q.ratio_vline), num(q.ratio_vline_ci95.lo),
                         num(q.ratio_vline_ci95.hi));
    d.draw("oblique_qstar", stem, csv, "plot_oblique_qstar.py",
           {"--mean", num(o.ratio_law_mean), num(o.ratio_law_mean_ci95.lo), num(o.ratio_law_mean_ci95.hi),
            "--title", fmt::format("|b| = {:g}: Q*_RD per group / head-on (recipe 2)", o.abs_b)});
  }
}

void spin_figure(Drawer& d) {
  if (d.s.spin.points.empty()) {
    d.skip("spin", "no spinning b = 0 group with a non-spinning reference: figure skipped");
    return;
  }
  // The bars: the replica bootstrap's 95% intervals (_lo, _hi; nan where it has none, and the plot then
  // falls back to the regression stderr, _err). The study's K (line estimator) is drawn for reference.
  std::string csv = "b,delta_deg,P_spin_h,omega_ratio_sq,ratio_vline,ratio_vline_err,ratio_vline_lo,"
                    "ratio_vline_hi,ratio_law,ratio_law_err,ratio_law_lo,ratio_law_hi,in_K_fit\n";
  const auto at = [](const std::vector<Interval>& v, std::size_t k) {
    return k < v.size() ? v[k] : Interval{};
  };
  for (std::size_t k = 0; k < d.s.spin.points.size(); ++k) {
    const SpinPoint& p = d.s.spin.points[k];
    const Interval cv = at(d.s.bootstrap.spin_ratio_vline, k), cl = at(d.s.bootstrap.spin_ratio_law, k);
    csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", num(p.key.b), num(p.key.delta_deg),
                       num(p.key.P_spin_h), num(p.omega_ratio_sq), num(p.ratio_vline), num(p.ratio_vline_err),
                       num(cv.lo), num(cv.hi), num(p.ratio_law), num(p.ratio_law_err), num(cl.lo), num(cl.hi),
                       p.in_K_fit ? 1 : 0);
  }
  d.draw("spin", "spin_ratio", csv, "plot_spin.py",
         {"--K-vline", num(d.s.spin.K_vline.value), "--K-law", num(d.s.spin.K_law.value), "--K-study",
          num(kPublished.K)});
}

} // namespace

std::filesystem::path python_default() {
  const char* env = std::getenv("RUBBLE_PYTHON");
  return env && *env ? fs::path(env) : fs::path("/usr/bin/python3");
}

bool figure_draw(const PlotEnvironment& env, const std::string& script, const fs::path& csv,
                 const fs::path& png, const std::vector<std::string>& extra, std::string* why_not,
                 bool* script_failed) {
  std::string note;
  if (script_failed) *script_failed = false;
  if (env.scripts_dir.empty()) {
    note = "plotting scripts not found (set RUBBLE_PLOTS_DIR): data file written only";
  } else if (!fs::exists(env.python)) {
    note = env.python.string() + " not found: data file written only";
  } else {
    std::vector<std::string> args{csv.string(), png.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    const int status = python_run(env, script, args);
    if (status == 0 && fs::exists(png) && fs::file_size(png) > 0) return true;
    note = fmt::format("{} exited with status {}", script, status);
    // The usual cause, named with its fix rather than as a bare status.
    const bool can_plot = python_run(env, "plot_common.py", {}) == 0;
    if (script_failed) *script_failed = can_plot && status > 0;
    if (!can_plot)
      note += fmt::format(": {} cannot import matplotlib/numpy; install python3-matplotlib python3-numpy "
                          "(scripts/setup.sh does) or set RUBBLE_PYTHON to an interpreter that has them",
                          env.python.string());
  }
  if (why_not) *why_not = note;
  return false;
}

std::optional<fs::path> plots_dir_find() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("RUBBLE_PLOTS_DIR")) candidates.emplace_back(env);
  std::error_code ec;
  const auto exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back(exe.parent_path().parent_path() / "share" / "rubble" / "plots");
  candidates.emplace_back(RUBBLE_PLOTS_INSTALL_DIR);
  candidates.emplace_back(RUBBLE_PLOTS_SOURCE_DIR);
  for (const auto& c : candidates)
    if (fs::exists(c / "plot_outcomes.py", ec)) return c;
  return std::nullopt;
}

int figures_write(Summary& summary, const fs::path& out_dir, const PlotEnvironment& env) {
  fs::create_directories(out_dir);
  summary.figures.clear();
  Drawer d{summary, out_dir, env};
  outcomes_figures(d);
  provenance_figures(d);
  universal_figures(d);
  chi2_figures(d);
  oblique_qstar_figures(d);
  spin_figure(d);
  return d.failures;
}

FigureRecord ladder_figure_write(const Ladder& ladder, const fs::path& out_dir, const PlotEnvironment& env,
                                 const std::string& title) {
  fs::create_directories(out_dir);
  FigureRecord rec{"ladder", "ladder.png", "ladder.csv", false, ""};
  file_write_atomic(out_dir / rec.csv, ladder_to_csv(ladder));
  std::vector<std::string> extra;
  if (!title.empty()) extra = {"--title", title};
  rec.written = figure_draw(env, "plot_ladder.py", out_dir / rec.csv, out_dir / rec.png, extra, &rec.note);
  return rec;
}

} // namespace rubble::analysis
