// `rubble run | status | results | query`: campaigns into the results database, and questions to it.
// Reference: docs/sweep.md (running) and docs/database.md (schema).
#include "cli/commands.hpp"
#include "solver/solve.hpp"
#include "sweep/campaign.hpp"
#include "sweep/child.hpp"
#include "sweep/cost_model.hpp"
#include "sweep/runner.hpp"
#include "sweep/search.hpp"
#include "sweep/store.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sqlite3.h>

namespace rubble::cli {
namespace {

using sweep::Store;

std::string csv_field(const std::optional<std::string>& v) {
  if (!v) return "";
  if (v->find_first_of(",\"\n") == std::string::npos) return *v;
  std::string out = "\"";
  for (char ch : *v) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

// The columns of t named in `names` (comma-separated, in that order); an unknown name is bad input listing
// the valid ones.
Store::Table table_columns(const Store::Table& t, const std::string& names) {
  std::vector<std::size_t> pick;
  std::size_t from = 0;
  while (from <= names.size()) {
    const std::size_t comma = std::min(names.find(',', from), names.size());
    const std::string name = names.substr(from, comma - from);
    const auto it = std::find(t.columns.begin(), t.columns.end(), name);
    if (it == t.columns.end()) {
      std::string valid;
      for (const auto& c : t.columns) valid += (valid.empty() ? "" : ", ") + c;
      throw ConfigError(fmt::format("--columns: no column '{}' (valid: {})", name, valid));
    }
    pick.push_back(static_cast<std::size_t>(it - t.columns.begin()));
    from = comma + 1;
  }
  Store::Table out;
  for (const std::size_t c : pick) out.columns.push_back(t.columns[c]);
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    std::vector<std::optional<std::string>> row;
    std::vector<int> types;
    for (const std::size_t c : pick) {
      row.push_back(t.rows[r][c]);
      if (!t.types.empty()) types.push_back(t.types[r][c]);
    }
    out.rows.push_back(std::move(row));
    if (!t.types.empty()) out.types.push_back(std::move(types));
  }
  return out;
}

// digits > 0: real numbers in the aligned table to that many significant digits (CSV and JSON keep all).
void table_print(const Store::Table& t, bool csv, std::ostream& out, int digits = 0) {
  if (csv) {
    for (std::size_t c = 0; c < t.columns.size(); ++c) out << (c ? "," : "") << csv_field(t.columns[c]);
    out << "\n";
    for (const auto& row : t.rows) {
      for (std::size_t c = 0; c < row.size(); ++c) out << (c ? "," : "") << csv_field(row[c]);
      out << "\n";
    }
    return;
  }
  std::vector<std::vector<std::string>> cells;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    std::vector<std::string> line_cells;
    for (std::size_t c = 0; c < t.rows[r].size(); ++c) {
      const auto& v = t.rows[r][c];
      const bool real = !t.types.empty() && t.types[r][c] == SQLITE_FLOAT;
      line_cells.push_back(!v                   ? "NULL"
                           : digits > 0 && real ? fmt::format("{:.{}g}", std::stod(*v), digits)
                                                : *v);
    }
    cells.push_back(std::move(line_cells));
  }
  std::vector<std::size_t> width;
  for (const auto& c : t.columns) width.push_back(c.size());
  for (const auto& row : cells)
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  auto line = [&](const std::vector<std::string>& row) {
    for (std::size_t c = 0; c < row.size(); ++c)
      out << (c ? "  " : "") << fmt::format("{:<{}}", row[c], width[c]);
    out << "\n";
  };
  line(t.columns);
  for (const auto& row : cells) line(row);
  out << fmt::format("({} row{})\n", t.rows.size(), t.rows.size() == 1 ? "" : "s");
}

void json_print(const Store::Table& t, std::ostream& out) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : t.rows) {
    nlohmann::json r = nlohmann::json::object();
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (!row[c]) {
        r[t.columns[c]] = nullptr;
        continue;
      }
      const auto& s = *row[c];
      const int type = t.types.empty() ? SQLITE_TEXT : t.types[&row - t.rows.data()][c];
      char* end = nullptr;
      if (type == SQLITE_INTEGER) {
        r[t.columns[c]] = std::strtoll(s.c_str(), &end, 10); // 50, not 50.0
      } else if (type == SQLITE_FLOAT) {
        r[t.columns[c]] = std::strtod(s.c_str(), &end);
      } else if (t.columns[c] == "P_spin_h" && s != "inf") {
        r[t.columns[c]] = std::strtod(s.c_str(), &end); // cast to text so that no spin reads "inf"
      } else {
        r[t.columns[c]] = s; // text (a case id of digits stays text), and "inf"
      }
    }
    rows.push_back(r);
  }
  out << rows.dump(2) << "\n";
}

// Search blocks (docs/sweep.md): each group's bracket and Q* estimate, from the campaign file as last run.
void search_status_print(const Store& store, const std::string& campaign) {
  for (const auto& name : store.campaign_names()) {
    if (!campaign.empty() && name != campaign) continue;
    const auto text = store.campaign_text(name);
    if (!text || text->empty()) continue;
    try {
      const auto c = sweep::campaign_parse(*text, "campaign '" + name + "'");
      std::cout << sweep::search_status_lines(c, store);
    } catch (const std::exception& e) {
      std::cout << fmt::format("campaign {}: stored file no longer parses ({})\n", name, e.what());
    }
  }
}

// An unknown campaign is an error, not an empty answer (a typo would read as "nothing done yet").
void campaign_check(const Store& store, const std::string& db, const std::string& campaign) {
  if (campaign.empty()) return;
  const auto names = store.campaign_names();
  if (std::find(names.begin(), names.end(), campaign) == names.end())
    throw rubble::ConfigError(
        fmt::format("{}: no campaign '{}' (campaigns: {})", db, campaign,
                    names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
}

void status_print(const std::string& db, const std::string& campaign) {
  auto store = Store::open(db, true);
  campaign_check(store, db, campaign);
  const auto counts = store.state_counts(campaign);
  std::cout << fmt::format("database {} (schema {})\n", db, store.schema_version());
  std::cout << "campaigns: ";
  for (const auto& n : store.campaign_names()) std::cout << n << " ";
  std::cout << "\n";
  long total = 0;
  for (const auto& r : counts.rows) total += std::stol(*r[1]);
  std::cout << fmt::format("{} cases:", total);
  for (const auto& r : counts.rows) std::cout << fmt::format(" {} {}", *r[1], *r[0]);
  std::cout << "\n";
  const auto runs = store.run_last(campaign);
  if (!runs.rows.empty()) {
    const auto& r = runs.rows[0];
    const double now = sweep::unix_time();
    if (r[8]) {
      std::cout << fmt::format("last run: campaign {} on {} ({}), {}\n", *r[1], *r[2], *r[4],
                               r[9].value_or("?"));
    } else {
      const double age = now - std::stod(r[7].value_or("0"));
      const double eta = std::stod(r[10].value_or("0"));
      // A runner that stopped without recording its end (killed, or its database full) on this host: its pid
      // says so at once, where the heartbeat takes minutes to go stale.
      const long long pid = std::stoll(r[3].value_or("0"));
      const bool gone =
          r[2].value_or("") == sweep::host_name() && pid > 0 && kill(pid, 0) != 0 && errno == ESRCH;
      std::cout << fmt::format(
          "run {}: campaign {} on {} pid {} ({}, {} x {} threads), heartbeat {:.0f} s ago{}, "
          "ETA {:.0f} s\n",
          *r[0], *r[1], *r[2], *r[3], *r[4], *r[5], *r[6], age,
          gone        ? " (its runner is gone: no such process on this host; `rubble run` again resumes, and "
                        "takes back the cases it left running)"
          : age > 120 ? " (stale: runner probably dead; `rubble run` again resumes)"
                      : "",
          eta);
    }
  }
  // The cost model, refreshed from this database (and recorded for the machine): remaining work and ETA.
  const auto model = sweep::cost_estimate(&store);
  double left_core_s = 0;
  for (const auto& f : store.cost_unfinished(campaign)) left_core_s += model.thread_seconds(f);
  std::cout << fmt::format("cost model: {}; unfinished work {:.3g} core-hours on one thread per case\n",
                           model.describe(), left_core_s / 3600.0);
  const auto failures = store.failures(campaign);
  for (const auto& f : failures.rows)
    std::cout << fmt::format(
        "failed {} (b={} delta_deg={} P_spin_h={} v_imp_mps={}) after {} attempt(s): {}\n", *f[0], *f[1],
        *f[2], *f[3], *f[4], *f[5], f[6].value_or("?"));
  search_status_print(store, campaign);
}

} // namespace

void register_sweep_commands(CLI::App& app) {
  auto run_opt = std::make_shared<sweep::RunOptions>();
  auto campaign_path = std::make_shared<std::string>();
  auto db = std::make_shared<std::string>("results.sqlite");
  auto campaign = std::make_shared<std::string>();
  auto format = std::make_shared<std::string>("table");
  auto sql = std::make_shared<std::string>();
  auto csv = std::make_shared<bool>(false);

  auto* run = app.add_subcommand("run", "Run (or resume) every case of a campaign into the results database");
  run->add_option("campaign", *campaign_path, "Campaign YAML (docs/sweep.md)")
      ->required()
      ->check(CLI::ExistingFile);
  run->add_option("--db", *db, "Results database (created if absent)")
      ->capture_default_str()
      ->check(non_empty);
  run->add_option("--jobs,-j", run_opt->jobs, "Cases run at once (local backend)")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  run->add_option("--threads-per-job,-t", run_opt->threads_per_job, "Solver threads per case")
      ->capture_default_str()
      ->check(CLI::Range(1, 4096));
  run->add_option("--backend", run_opt->backend,
                  "local: child processes here; mpi: under mpirun, rank 0 coordinates")
      ->capture_default_str()
      ->check(CLI::IsMember({"local", "mpi"}));
  run->add_flag("--dry-run", run_opt->dry_run,
                "List the cases, which are done, and the estimated cost; run nothing");
  run->add_option("--retries", run_opt->retries,
                  "Extra attempts for a failed case (not for bad input, unstable runs or timeouts without a "
                  "checkpoint)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  run->add_option("--rerun", run_opt->rerun,
                  "Solve this case again (id from --dry-run or `rubble results`; repeatable), even if done");
  run->add_flag("--rerun-failed", run_opt->rerun_failed, "Solve every failed case of the campaign again");
  run->add_flag("--rerun-other-target", run_opt->rerun_other_target,
                "Solve again the done cases whose results ran on another SIMD target (their piles differ)");
  run->add_option("--timeout", run_opt->timeout_s, "Seconds per case before it is killed (0: none)")
      ->capture_default_str()
      ->check(finite_number & CLI::Range(0.0, 1e9));
  run->add_option("--checkpoint-every", run_opt->checkpoint_every,
                  "Each case checkpoints this often (<n>steps or <x>s/m/h; empty: never) and resumes from it "
                  "when run again (after a kill, a timeout, a lost node)")
      ->capture_default_str();
  run->add_option("--max-cases", run_opt->limits.max_cases, "Refuse a campaign whose grid expands to more")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e9));
  run->add_option("--max-steps", run_opt->limits.resources.max_steps, "Refuse cases needing more steps")
      ->capture_default_str()
      ->check(finite_number & CLI::Range(1.0, 1e15));
  auto max_memory_gb = std::make_shared<double>(0);
  run->add_option("--max-memory-gb", *max_memory_gb,
                  "Refuse cases estimated to need more memory (default: half of this machine's)")
      ->check(finite_number & CLI::Range(0.0, 1e9));
  auto run_set = std::make_shared<std::vector<std::string>>();
  run->add_option("--set", *run_set,
                  "Set a scene key in every case: key=value (repeatable); runs as campaign NAME@key=value");
  // Test-only knobs (docs/sweep.md, "Testing the runner"): hidden from --help.
  run->add_option("--solver-cmd", run_opt->solver_cmd, "TEST ONLY: program run instead of `rubble solve`")
      ->group("");
  run->add_option("--backoff", run_opt->backoff_s, "TEST ONLY: base retry backoff, s")->group("");
  run->add_option("--heartbeat", run_opt->heartbeat_s, "TEST ONLY: heartbeat interval, s")->group("");
  run->callback([=] {
    command_run([&] {
      // Checked here, as `rubble solve` checks it: a bad value would fail every case, one by one.
      if (!run_opt->checkpoint_every.empty()) {
        SolveOptions probe;
        checkpoint_interval_parse(run_opt->checkpoint_every, probe);
      }
      run_opt->limits.resources.max_memory_bytes = *max_memory_gb * 1e9;
      const auto c = sweep::campaign_load(*campaign_path, run_opt->limits, *run_set);
      if (!run_set->empty())
        std::cerr << fmt::format(
            "campaign '{}': the file's campaign with --set applied to every case (a campaign "
            "of its own: the file's campaign keeps its cases)\n",
            c.name);
      run_opt->db = *db;
      if (run_opt->dry_run) {
        sweep::campaign_dry_run(c, *run_opt, std::cout);
        return;
      }
      set_exit_code(sweep::campaign_run(c, *run_opt));
    });
  });

  auto* status =
      app.add_subcommand("status", "Cases by state, the running campaign's ETA, failures and reasons");
  status->add_option("--db", *db, "Results database")->capture_default_str()->check(non_empty);
  status->add_option("--campaign", *campaign, "Only this campaign");
  status->callback([=] { command_run([&] { status_print(*db, *campaign); }); });

  auto* results = app.add_subcommand("results", "One row per finished case (P_spin_h inf = no spin)");
  results->add_option("--db", *db, "Results database")->capture_default_str()->check(non_empty);
  results->add_option("--campaign", *campaign, "Only this campaign");
  results->add_option("--format", *format, "table | csv | json")
      ->capture_default_str()
      ->check(CLI::IsMember({"table", "csv", "json"}));
  auto columns = std::make_shared<std::string>();
  auto digits = std::make_shared<int>(4);
  results->add_option("--columns", *columns, "Only these columns, in this order (comma-separated names)");
  results
      ->add_option("--digits", *digits,
                   "Significant digits of real numbers in the table (0: all; csv, json: all)")
      ->capture_default_str()
      ->check(CLI::Range(0, 17));
  results->callback([=] {
    command_run([&] {
      auto store = Store::open(*db, true);
      campaign_check(store, *db, *campaign);
      auto t = store.results_table(*campaign);
      if (!columns->empty()) t = table_columns(t, *columns);
      if (*format == "json")
        json_print(t, std::cout);
      else
        table_print(t, *format == "csv", std::cout, *digits);
    });
  });

  auto* query =
      app.add_subcommand("query", "Read-only SQL on the results database (schema: docs/database.md)");
  query->add_option("--db", *db, "Results database")->capture_default_str()->check(non_empty);
  query
      ->add_option("sql", *sql,
                   "One SQL statement, e.g. \"SELECT state, COUNT(*) FROM cases GROUP BY state\"")
      ->required();
  query->add_flag("--csv", *csv, "CSV instead of an aligned table");
  query->callback([=] {
    command_run([&] {
      auto store = Store::open(*db, true); // SQLITE_OPEN_READONLY: SQLite itself refuses any write
      if (*csv) { // streamed: a large answer is written as it comes, never held whole
        auto line = [](const auto& cells) {
          for (std::size_t c = 0; c < cells.size(); ++c) std::cout << (c ? "," : "") << csv_field(cells[c]);
          std::cout << "\n";
        };
        store.query_readonly(*sql, line, line);
        return;
      }
      Store::Table t;
      store.query_readonly(
          *sql, [&](const std::vector<std::string>& columns) { t.columns = columns; },
          [&](const Store::Row& row) { t.rows.push_back(row); });
      table_print(t, false, std::cout);
    });
  });
}

} // namespace rubble::cli
