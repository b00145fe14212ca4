// `rubble show`: look at one collision. The data a picture needs but the files do not carry (each target
// particle's original longitude and latitude) is computed here; the pictures are drawn by
// analysis/plots/plot_show.py (frames, MP4 via ffmpeg, the mass-loss map, the provenance curves).
#include "analysis/commands.hpp"
#include "analysis/figures.hpp"
#include "analysis/summary.hpp"
#include "cli/commands.hpp"
#include "solver/core/version.hpp"
#include "solver/io/atomic_file.hpp"
#include "solver/io/hdf5_io.hpp"
#include "solver/outcome/outcome.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/solve.hpp"
#include "sweep/runner.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

namespace rubble::cli {
namespace {
namespace fs = std::filesystem;

struct ShowArgs {
  std::string case_dir, db, case_id, out, color = "remnant";
  int fps = 20, max_frames = 400, threads = 0;
  bool no_movie = false;
};

// Target positions at t = 0 relative to the target's centre of mass, indexed by pile index (origin): from the
// first snapshot when there is one, else from the (cached or rebuilt) pile of the resolved scene.
struct TargetStart {
  Vec3Array pos;
  std::vector<double> mass, radius;
};

TargetStart target_start(const fs::path& dir, const nlohmann::json& result, const Particles& final_p,
                         int threads) {
  TargetStart t;
  const auto fill = [&t](const Particles& p, const Vec3Array& pos) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (p.body[i] == static_cast<std::int32_t>(Body::Target))
        n = std::max(n, static_cast<std::size_t>(p.origin[i]) + 1);
    t.pos.resize(n);
    t.mass.assign(n, 0.0);
    t.radius.assign(n, 0.0);
    Vec3 com = Vec3::Zero();
    double m = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.body[i] != static_cast<std::int32_t>(Body::Target)) continue;
      const auto o = static_cast<std::size_t>(p.origin[i]);
      t.pos.set(o, pos.get(i));
      t.mass[o] = p.mass[i];
      t.radius[o] = p.radius[i];
      com += p.mass[i] * pos.get(i);
      m += p.mass[i];
    }
    if (m > 0) com /= m;
    for (std::size_t o = 0; o < n; ++o) t.pos.set(o, t.pos.get(o) - com);
  };
  const fs::path snaps = dir / "snapshots.h5";
  if (fs::exists(snaps) && snapshots_count_h5(snaps) > 0) {
    // The constant per-particle data sits at the root; particles_read_h5 would demand /position there.
    const Snapshot first = snapshot_read_h5(snaps, 1);
    if (first.step == 0) {
      fill(final_p, first.pos); // the series keeps final.h5's particle order and constants
      return t;
    }
  }
  const SceneParams scene = scene_from_result(result, (dir / "result.json").string());
  const ScenePiles piles = scene_piles_obtain(scene, threads);
  const Particles& pt = piles.target.particles;
  Particles as_target = pt;
  for (std::size_t i = 0; i < as_target.size(); ++i) {
    as_target.body[i] = static_cast<std::int32_t>(Body::Target);
    as_target.origin[i] = static_cast<std::int32_t>(i);
  }
  fill(as_target, pt.pos);
  return t;
}

// DIR/massloss.csv: one row per target particle: origin, lon_deg, lat_deg, r_over_R (distance from the
// centre over the outermost particle's), surface (within two particle radii of the outermost), mass_kg,
// in_LR.
std::string massloss_csv(const TargetStart& t, const Particles& final_p,
                         const std::vector<std::uint8_t>& in_lr) {
  const TargetOrigins o = target_origins_compute(t.pos);
  std::vector<int> held(t.pos.size(), -1);
  for (std::size_t i = 0; i < final_p.size(); ++i)
    if (final_p.body[i] == static_cast<std::int32_t>(Body::Target) &&
        static_cast<std::size_t>(final_p.origin[i]) < held.size())
      held[final_p.origin[i]] = in_lr.empty() ? -1 : in_lr[i];
  double r_max = 0.0, r_particle = 0.0;
  std::vector<double> r(t.pos.size());
  for (std::size_t k = 0; k < t.pos.size(); ++k) {
    r[k] = t.pos.get(k).norm();
    r_max = std::max(r_max, r[k]);
    r_particle = std::max(r_particle, t.radius[k]);
  }
  std::string csv = "origin,lon_deg,lat_deg,r_over_R,surface,mass_kg,in_LR\n";
  for (std::size_t k = 0; k < t.pos.size(); ++k)
    csv += fmt::format("{},{:.6f},{:.6f},{:.6f},{},{:.9g},{}\n", k, o.longitude_deg[k], o.latitude_deg[k],
                       r_max > 0 ? r[k] / r_max : 0.0, r[k] >= r_max - 2.0 * r_particle ? 1 : 0, t.mass[k],
                       held[k]);
  return csv;
}

int show_run(const ShowArgs& a) {
  fs::path dir = a.case_dir;
  if (!dir.empty() && (!a.db.empty() || !a.case_id.empty()))
    throw ConfigError("rubble show: give CASE_DIR or --db DB --case ID, not both");
  if (dir.empty()) {
    if (a.db.empty() || a.case_id.empty())
      throw ConfigError("rubble show: give CASE_DIR, or --db DB --case ID");
    // The id is looked up in the database (a path such as ../other.cases/ID is not an id).
    const auto store = sweep::Store::open(a.db, true);
    const auto states = store.case_statuses();
    const auto it = states.find(a.case_id);
    if (it == states.end())
      throw ConfigError(fmt::format("--case {}: no such case in {} (`rubble results --db {}` lists them)",
                                    a.case_id.substr(0, 64), a.db, a.db));
    if (it->second.state != "done")
      throw ConfigError(fmt::format("--case {}: the case is {}, not done", a.case_id, it->second.state));
    dir = sweep::case_dir(a.db, a.case_id);
  }
  if (!fs::exists(dir / "result.json") || !fs::exists(dir / "final.h5"))
    throw std::runtime_error(
        fmt::format("{}: no result.json and final.h5 (not a finished case folder)", dir.string()));
  const fs::path out = a.out.empty() ? dir / "show" : fs::path(a.out);
  out_dir_check("--out", out);
  fs::create_directories(out);
  std::ifstream in(dir / "result.json");
  const nlohmann::json result = nlohmann::json::parse(in, nullptr, false);
  if (result.is_discarded() || !result.is_object())
    throw std::runtime_error(
        fmt::format("{}: not a valid result.json (truncated or edited?): solve the case again",
                    (dir / "result.json").string()));

  std::vector<std::uint8_t> in_lr;
  const Particles final_p = particles_read_h5(dir / "final.h5", nullptr, &in_lr);
  const TargetStart start = target_start(dir, result, final_p, a.threads);
  file_write_atomic(out / "massloss.csv", massloss_csv(start, final_p, in_lr));

  analysis::PlotEnvironment env;
  if (const auto scripts = analysis::plots_dir_find()) env.scripts_dir = *scripts;
  std::vector<std::string> extra{"--case",       dir.string(),
                                 "--out",        out.string(),
                                 "--color",      a.color,
                                 "--fps",        std::to_string(a.fps),
                                 "--max-frames", std::to_string(a.max_frames)};
  if (a.no_movie) extra.push_back("--no-movie");
  std::string why;
  bool script_failed = false;
  if (!analysis::figure_draw(env, "plot_show.py", out / "massloss.csv", out / "massloss_map.png", extra, &why,
                             &script_failed)) {
    std::cerr << fmt::format("error: pictures not drawn: {} (data: {})\n", why,
                             (out / "massloss.csv").string());
    // The script's own refusal (a full disk, a damaged frame: it named the file) is an I/O error, exit 1 as
    // analyze and report; 3 stays for a plotting environment that cannot draw at all.
    return script_failed ? 1 : 3;
  }
  std::cout << fmt::format("wrote {}\n", out.string());
  for (const auto& e : fs::directory_iterator(out))
    if (e.path().extension() != ".png" || e.path().filename().string().rfind("frame_", 0) != 0)
      std::cout << "  " << e.path().filename().string() << "\n";
  return 0;
}

struct ReportArgs {
  std::string db = "results.sqlite", campaign, out;
  std::string compare_with, compare_db; // optional: a paired comparison section against this campaign
};

// The analysis (summary and figures) into OUT/analysis, with --compare-with the paired comparison into
// OUT/compare, then one page OUT/report.html built from them and the database by
// analysis/plots/report_html.py.
int report_run(const ReportArgs& a) {
  const fs::path out = a.out;
  out_dir_check("--out", out);
  // A campaign to compare with that is not there is bad input: said before the analysis fills --out.
  if (!a.compare_with.empty()) {
    const std::string db = a.compare_db.empty() ? a.db : a.compare_db;
    const auto names = sweep::Store::open(db, true).campaign_names();
    if (std::find(names.begin(), names.end(), a.compare_with) == names.end())
      throw ConfigError(
          fmt::format("--compare-with {}: no campaign '{}' in {} (campaigns: {})",
                      a.compare_with.substr(0, 64), a.compare_with.substr(0, 64), db,
                      names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
  }
  analysis::AnalyzeOptions opt;
  opt.db = a.db;
  opt.campaign = a.campaign;
  opt.out = (out / "analysis").string();
  std::ostringstream table;
  const int analyzed = analysis::analyze_command_run(opt, table, std::cerr);
  if (analyzed == analysis::exit_error) return analyzed;
  analysis::PlotEnvironment env;
  if (const auto scripts = analysis::plots_dir_find()) env.scripts_dir = *scripts;
  std::vector<std::string> extra{"--db", a.db, "--campaign", a.campaign, "--rubble-version", code_version(),
                                 "--physics-version", std::to_string(kPhysicsVersion),
                                 // The study's K and c* beside this campaign's (one place: kPublished).
                                 "--study", analysis::kPublished.study, "--study-K",
                                 fmt::format("{:g}", analysis::kPublished.K), "--study-cstar",
                                 fmt::format("{:g}", analysis::kPublished.cstar)};
  if (!a.compare_with.empty()) {
    analysis::CompareOptions c;
    c.db = a.db;
    c.db_b = a.compare_db;
    c.campaigns = {a.campaign, a.compare_with};
    c.out = (out / "compare").string();
    std::ostringstream tables;
    const int compared = analysis::compare_command_run(c, tables, std::cerr);
    if (compared == analysis::exit_bad_input || compared == analysis::exit_error) return compared;
    extra.insert(extra.end(), {"--compare", (out / "compare" / "compare.json").string()});
  }
  std::string why;
  if (!analysis::figure_draw(env, "report_html.py", out / "analysis" / "summary.json", out / "report.html",
                             extra, &why)) {
    std::cerr << fmt::format("error: report not written: {}\n", why);
    return analysis::exit_error;
  }
  std::cout << fmt::format("wrote {}{}\n", (out / "report.html").string(),
                           analyzed == 0 ? "" : " (some figures missing: see above)");
  return analyzed;
}

} // namespace

void register_show_commands(CLI::App& app) {
  auto a = std::make_shared<ShowArgs>();
  auto* show = app.add_subcommand("show", "Pictures of one collision: frames and an MP4 of snapshots.h5, the "
                                          "mass-loss map (original lon/lat), provenance curves");
  show->add_option("case_dir", a->case_dir, "A case folder (result.json, final.h5, snapshots.h5)");
  show->add_option("--db", a->db, "Results database (with --case)")->check(non_empty);
  show->add_option("--case", a->case_id, "Case id in --db");
  show->add_option("--out", a->out, "Output folder (default CASE_DIR/show)");
  show->add_option("--color", a->color, "Frame colouring: body | longitude | remnant")
      ->capture_default_str()
      ->check(CLI::IsMember({"body", "longitude", "remnant"}));
  show->add_option("--fps", a->fps, "Movie frames per second")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  show->add_option("--max-frames", a->max_frames, "At most this many frames (evenly picked)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  show->add_flag("--no-movie", a->no_movie, "Frames only, no MP4");
  show->add_option("--threads", a->threads, "Threads if a pile must be rebuilt")
      ->check(CLI::NonNegativeNumber);
  auto r = std::make_shared<ReportArgs>();
  auto* report = app.add_subcommand("report", "One self-contained HTML page for a campaign: fits with "
                                              "intervals, figures, runs, campaign file, versions");
  report->add_option("--db", r->db, "Results database")->capture_default_str()->check(non_empty);
  report->add_option("--campaign", r->campaign, "The campaign")->required();
  report->add_option("--out", r->out, "Output folder: report.html and analysis/ (created)")
      ->required()
      ->check(non_empty);
  report->add_option("--compare-with", r->compare_with,
                     "A second campaign: a paired comparison section (this campaign as A; rubble compare)");
  report->add_option("--compare-db", r->compare_db, "Results database of --compare-with, when not --db");
  report->callback([r] { command_run([r] { return report_run(*r); }); });

  show->callback([a] { command_run([a] { return show_run(*a); }); });
}

} // namespace rubble::cli
