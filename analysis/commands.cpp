#include "analysis/commands.hpp"

#include "analysis/accuracy.hpp"
#include "analysis/figures.hpp"
#include "analysis/ladder.hpp"
#include "analysis/outcome_table.hpp"
#include "analysis/summary.hpp"
#include "solver/io/atomic_file.hpp"
#include "solver/scene/scene_config.hpp"
#include "sweep/campaign.hpp"

#include <filesystem>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <fstream>
#include <map>
#include <set>
#include <xxhash.h>

namespace rubble::analysis {
namespace fs = std::filesystem;

namespace {

// Outputs of one setting (or the whole campaign): summary.json, summary.md, figures. Returns failed figures.
int summary_write(Summary& summary, const fs::path& dir, const PlotEnvironment& env) {
  fs::create_directories(dir);
  const int failed = figures_write(summary, dir, env);
  file_write_atomic(dir / "summary.json", summary_to_json(summary).dump(2) + "\n");
  file_write_atomic(dir / "summary.md", summary_to_markdown(summary));
  return failed;
}

void figures_report(const std::vector<FigureRecord>& figures, const fs::path& dir, std::ostream& out) {
  for (const auto& f : figures) {
    if (f.written)
      out << fmt::format("figure {}: {} (data {})\n", f.kind, (dir / f.png).string(), (dir / f.csv).string());
    else
      out << fmt::format("figure {}: not drawn: {}\n", f.kind, f.note);
  }
}

// The fits into the database's fits table (docs/database.md); a database that cannot be written (a read-only
// copy, a full disk) keeps the summary files only, and says so.
void fits_store(const AnalyzeOptions& opt, const std::vector<sweep::FitRow>& rows, std::ostream& out) {
  if (opt.campaign.empty()) {
    out << "note: fits are stored per campaign: with --campaign they go to the database's fits table\n";
    return;
  }
  try {
    auto store = sweep::Store::open(opt.db);
    store.fits_replace(opt.campaign, rows);
    out << fmt::format("fits: {} rows in table fits of {} (rubble.load_summary reads them)\n", rows.size(),
                       opt.db);
  } catch (const std::exception& e) {
    out << fmt::format("note: fits not stored in the database ({}); the summary files hold them\n", e.what());
  }
}

// Cases that differ in scene keys beyond the grid axes (N_t, eps_n, ...): one analysis per setting in
// DIR/<setting>/, never a pooled fit; DIR/summary.json lists the settings (and their groups, tagged with the
// setting) and, when the settings differ in N_t alone (N_p at a fixed fraction of it), the resolution ladder
// with its figure.
int settings_analyze(const sweep::Store& store, const AnalyzeOptions& opt,
                     const std::map<std::string, std::set<std::string>>& varying,
                     const std::vector<sweep::OutcomeRow>& rows, const PlotEnvironment& env,
                     std::ostream& out, std::ostream& err) {
  const fs::path dir = opt.out;
  std::vector<std::string> what;
  for (const auto& [key, values] : varying)
    what.push_back(fmt::format("{} ({})", key, fmt::join(values, ", ")));
  out << fmt::format("note: the finished cases{} differ in {}: each setting is analysed on its own (a pooled "
                     "fit would mix different physics), in a sub-directory of {}\n",
                     opt.campaign.empty() ? "" : " of campaign '" + opt.campaign + "'", fmt::join(what, "; "),
                     dir.string());
  std::set<std::string> keys;
  for (const auto& [k, _] : varying) keys.insert(k);
  const auto settings = settings_split(rows, store.scene_keys_of_cases(opt.campaign, keys));
  std::vector<Summary> summaries;
  summaries.reserve(settings.size());
  std::vector<sweep::FitRow> fit_rows;
  nlohmann::json top;
  top["campaign"] = opt.campaign;
  top["varying_keys"] = nlohmann::json::object();
  for (const auto& [key, values] : varying)
    for (const auto& v : values) top["varying_keys"][key].push_back(nlohmann::json::parse(v, nullptr, false));
  top["settings"] = top["groups"] = top["warnings"] = top["figures"] = nlohmann::json::array();
  int failed = 0;
  for (const auto& setting : settings) {
    const auto label = setting_label(setting), slug = setting_slug(setting);
    auto summary = summary_compute(setting.rows, opt.campaign);
    failed += summary_write(summary, dir / slug, env);
    out << fmt::format("== {} ({} runs): {} ==\n", label, setting.rows.size(), (dir / slug).string());
    out << summary_to_terminal(summary);
    figures_report(summary.figures, dir / slug, out);
    const auto j = summary_to_json(summary);
    nlohmann::json keys = nlohmann::json::object();
    for (const auto& [k, v] : setting.keys) keys[k] = nlohmann::json::parse(v, nullptr, false);
    for (auto& row : summary_fit_rows(summary, keys.dump())) fit_rows.push_back(std::move(row));
    top["settings"].push_back({{"keys", keys},
                               {"label", label},
                               {"dir", slug},
                               {"n_runs", setting.rows.size()},
                               {"bodies", j["bodies"]},
                               {"groups", j["groups"]},
                               {"spin", j["spin"]},
                               {"oblique", j["oblique"]},
                               {"warnings", j["warnings"]}});
    if (j.contains("published")) top["settings"].back()["published"] = j["published"];
    for (auto g : j["groups"]) {
      g["setting"] = keys;
      top["groups"].push_back(std::move(g));
    }
    for (const auto& w : summary.warnings) top["warnings"].push_back(label + ": " + w);
    if (!j["bootstrap"].is_null()) top["bootstrap"] = j["bootstrap"];
    summaries.push_back(std::move(summary));
  }
  std::string md =
      fmt::format("# Analysis{} by setting\n\nThe cases differ in {}; each setting is analysed "
                  "on its own:\n\n",
                  opt.campaign.empty() ? "" : " of campaign `" + opt.campaign + "`", fmt::join(what, "; "));
  for (const auto& setting : settings)
    md += fmt::format("- {} ({} runs): [{}/summary.md]({}/summary.md)\n", setting_label(setting),
                      setting.rows.size(), setting_slug(setting), setting_slug(setting));
  md += "\n";
  top["ladder"] = nullptr;
  if (settings_form_ladder(settings)) {
    std::vector<std::pair<double, const Summary*>> rungs;
    for (std::size_t i = 0; i < settings.size(); ++i) {
      const auto it = settings[i].keys.find("N_t");
      if (it != settings[i].keys.end()) rungs.push_back({std::stod(it->second), &summaries[i]});
    }
    const auto ladder = ladder_compute(rungs);
    top["ladder"] = ladder_to_json(ladder);
    for (const auto& w : ladder.warnings) top["warnings"].push_back("ladder: " + w);
    const auto rec = ladder_figure_write(ladder, dir, env, opt.campaign);
    if (!rec.written) ++failed;
    top["figures"].push_back(
        {{"kind", rec.kind},
         {"png", rec.png},
         {"csv", rec.csv},
         {"written", rec.written},
         {"note", rec.note.empty() ? nlohmann::json(nullptr) : nlohmann::json(rec.note)}});
    md += ladder_to_markdown(ladder);
    out << ladder_to_markdown(ladder);
    figures_report({rec}, dir, out);
  } else if (varying.count("N_t")) {
    const std::string w =
        "no resolution ladder: N_t varies together with other scene keys (N_p may vary only as a fixed "
        "fraction of N_t)";
    top["warnings"].push_back(w);
    md += w + "\n";
  }
  file_write_atomic(dir / "summary.json", top.dump(2) + "\n");
  file_write_atomic(dir / "summary.md", md);
  fits_store(opt, fit_rows, out);
  out << fmt::format("wrote {}, {} (and one sub-directory per setting)\n", (dir / "summary.json").string(),
                     (dir / "summary.md").string());
  if (failed > 0) {
    err << fmt::format("error: {} figure(s) could not be drawn (see above); data files are written\n",
                       failed);
    return exit_figures_missing;
  }
  return 0;
}

} // namespace

int analyze_command_run(const AnalyzeOptions& opt, std::ostream& out, std::ostream& err) {
  if (opt.accuracy) return accuracy_command_run(opt, out, err);
  auto store = sweep::Store::open(opt.db, true);
  const auto rows = store.outcomes(opt.campaign);
  if (const auto n = store.no_collision_count(opt.campaign); n > 0)
    err << fmt::format(
        "note: {} run(s) left out: they ended before the bodies touched (expect_contact: false, "
        "t_end before first contact); their outcome is no collision's\n",
        n);
  if (rows.empty()) {
    err << fmt::format("error: no finished outcomes in {}{} (campaigns: {})\n", opt.db,
                       opt.campaign.empty() ? "" : " for campaign '" + opt.campaign + "'",
                       fmt::join(store.campaign_names(), ", "));
    return exit_error;
  }
  const fs::path dir = opt.out;
  fs::create_directories(dir);
  PlotEnvironment env;
  if (const auto scripts = plots_dir_find()) env.scripts_dir = *scripts;
  // Groups are (b, delta, P); cases that differ in any other scene key (eps_n, N_t, ...) are other physics
  // and must not be fitted as one curve: one analysis per setting.
  if (const auto varying = store.scene_keys_varying(opt.campaign); !varying.empty())
    return settings_analyze(store, opt, varying, rows, env, out, err);
  auto summary = summary_compute(rows, opt.campaign);
  const int failed = summary_write(summary, dir, env);
  out << summary_to_terminal(summary);
  fits_store(opt, summary_fit_rows(summary), out);
  out << fmt::format("wrote {}, {}\n", (dir / "summary.json").string(), (dir / "summary.md").string());
  figures_report(summary.figures, dir, out);
  if (failed > 0) {
    err << fmt::format("error: {} figure(s) could not be drawn (see above); data files are written\n",
                       failed);
    return exit_figures_missing;
  }
  return 0;
}

int accuracy_command_run(const AnalyzeOptions& opt, std::ostream& out, std::ostream& err) {
  auto store = sweep::Store::open(opt.db, true);
  if (opt.campaign.empty()) {
    err << fmt::format("error: --accuracy needs --campaign (campaigns in {}: {})\n", opt.db,
                       fmt::join(store.campaign_names(), ", "));
    return exit_bad_input;
  }
  const auto text = store.campaign_text(opt.campaign);
  if (!text || text->empty()) {
    err << fmt::format("error: {} holds no campaign file for '{}' (run it with `rubble run` first; "
                       "campaigns: {})\n",
                       opt.db, opt.campaign, fmt::join(store.campaign_names(), ", "));
    return exit_bad_input;
  }
  const auto campaign =
      sweep::campaign_parse(*text, "campaign '" + opt.campaign + "' as stored in " + opt.db);
  std::vector<AccuracyRun> runs;
  for (const auto& c : store.finished_cases(opt.campaign)) {
    AccuracyRun r{c.case_id, nlohmann::json(), nlohmann::json(), c.cpu_s};
    r.scene = nlohmann::json::parse(c.scene_json, nullptr, false);
    r.result = nlohmann::json::parse(c.result_json, nullptr, false);
    runs.push_back(std::move(r));
  }
  if (runs.empty()) {
    err << fmt::format("error: no finished case of campaign '{}' in {}\n", opt.campaign, opt.db);
    return exit_error;
  }
  const auto report = accuracy_compute(runs, scene_to_json(campaign.defaults));
  const fs::path dir = opt.out;
  fs::create_directories(dir);
  file_write_atomic(dir / "accuracy.csv", accuracy_to_csv(report));
  file_write_atomic(dir / "accuracy.md", accuracy_to_markdown(report));
  out << accuracy_to_terminal(report);
  out << fmt::format("wrote {}, {}\n", (dir / "accuracy.csv").string(), (dir / "accuracy.md").string());
  PlotEnvironment env;
  if (const auto scripts = plots_dir_find()) env.scripts_dir = *scripts;
  std::string why;
  if (!figure_draw(env, "plot_accuracy.py", dir / "accuracy.csv", dir / "accuracy.png", {}, &why)) {
    err << fmt::format("error: figure accuracy not drawn: {}; data files are written\n", why);
    return exit_figures_missing;
  }
  out << fmt::format("figure accuracy: {} (data {})\n", (dir / "accuracy.png").string(),
                     (dir / "accuracy.csv").string());
  return 0;
}

sweep::Bodies import_bodies(const ImportOptions& opt) {
  const auto study = bodies_default();
  sweep::Bodies b;
  b.M_t_kg = std::isnan(opt.M_t) ? study.M_t_kg : opt.M_t;
  b.R_t_m = std::isnan(opt.R_t) ? study.R_t_m : opt.R_t;
  b.M_p_kg = std::isnan(opt.M_p) ? 0.1 * b.M_t_kg : opt.M_p;
  b.R_p_m = std::isnan(opt.R_p) ? b.R_t_m * std::cbrt(b.M_p_kg / b.M_t_kg) : opt.R_p;
  bodies_derive(b); // validates
  return b;
}

int import_command_run(const ImportOptions& opt, std::ostream& out, std::ostream& err) {
  const auto bodies = import_bodies(opt);
  auto table = outcome_table_read(opt.csv, bodies);
  // A column naming a scene key of the physics (size_dist, mu_s, N_t, ...; not an axis such as replica or
  // seed) says its rows ran with physics the import does not record (it stores the five columns and the
  // bodies): refused, not dropped into the default's rows.
  // Spreadsheet headers change case and spacing (Size_Dist, "size dist"): folded before the comparison.
  const auto fold = [](const std::string& name) {
    std::string out;
    for (const char ch : name)
      if (ch != '_' && ch != ' ' && ch != '-')
        out += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return out;
  };
  std::map<std::string, std::string> physics_keys; // folded -> the key
  for (const auto& k : scene_keys())
    if (!rubble::scene_keys_not_setting().count(k)) physics_keys.emplace(fold(k), k);
  for (const auto& column : table.ignored)
    if (const auto it = physics_keys.find(fold(column)); it != physics_keys.end()) {
      throw ConfigError(fmt::format("{}:1: column '{}' is {}: the import records b, delta_deg, "
                                    "P_spin_h, v_imp_mps and M_LR_over_M_tot only, so its rows would be "
                                    "stored as the default {}'s; import each setting into a campaign of its "
                                    "own without the column",
                                    opt.csv, column,
                                    column == it->second ? std::string("a scene key")
                                                         : "the scene key '" + it->second + "'",
                                    it->second));
    }
  for (const auto& w : table.warnings) err << "warning: " << w << "\n";
  for (const auto& e : table.errors) err << "error: " << e << "\n";
  if (!table.errors.empty() && !opt.skip_malformed) {
    err << fmt::format("error: {} malformed row(s): nothing imported (--skip-malformed imports the rest)\n",
                       table.errors.size());
    return exit_bad_input;
  }
  // A table with no rows would replace the campaign's imported rows with nothing.
  if (table.rows.empty())
    throw ConfigError(fmt::format("{}: no rows (a header only): nothing imported, campaign '{}' unchanged",
                                  opt.csv, opt.campaign));
  auto store = sweep::Store::open(opt.db);
  // A campaign a campaign file runs: imported rows would mix with its runs (and its next run would supersede
  // them unseen).
  const auto owned = store.query("SELECT COUNT(*) FROM campaign_cases cc JOIN campaigns g ON g.campaign_id = "
                                 "cc.campaign_id WHERE g.name = ? AND cc.case_id NOT LIKE 'import%'",
                                 {opt.campaign});
  if (const int n = std::stoi(owned.rows.at(0).at(0).value_or("0")); n > 0)
    throw ConfigError(
        fmt::format("--campaign {}: the campaign holds {} case(s) that `rubble run` made; import "
                    "into a campaign of its own (e.g. --campaign {}-imported)",
                    opt.campaign, n, opt.campaign));
  store.campaign_ensure(opt.campaign, "imported from " + fs::path(opt.csv).filename().string());
  // Re-importing replaces the campaign's imported rows (all in one transaction): a shorter file leaves no
  // stale rows, and rows are identified by content, not by the file's name.
  std::ifstream in(opt.csv, std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), {}};
  const std::string file_hash =
      fmt::format("{:016x}", static_cast<unsigned long long>(XXH3_64bits(bytes.data(), bytes.size())));
  store.outcomes_import_replace(opt.campaign, fs::weakly_canonical(opt.csv).string(), file_hash, table.rows);
  out << fmt::format("imported {} row(s) from {} into campaign '{}' of {} (M_t {:.6g} kg, R_t {:.6g} m, "
                     "M_p {:.6g} kg, R_p {:.6g} m)\n",
                     table.rows.size(), opt.csv, opt.campaign, opt.db, bodies.M_t_kg, bodies.R_t_m,
                     bodies.M_p_kg, bodies.R_p_m);
  return table.errors.empty() ? 0 : exit_bad_input;
}

} // namespace rubble::analysis
