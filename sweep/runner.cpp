#include "sweep/runner.hpp"

#include "solver/core/simd_target.hpp"
#include "solver/core/version.hpp"
#include "solver/io/atomic_file.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/scene/scene_identity.hpp"
#include "sweep/cost_model.hpp"
#include "sweep/rerun.hpp"
#include "sweep/run_control.hpp"
#include "sweep/search.hpp"
#include "sweep/sqlite_db.hpp"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <fmt/format.h>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <sys/file.h>
#include <thread>
#include <unistd.h>

namespace rubble::sweep {
namespace {

std::string param_text(double x) {
  return std::isinf(x) ? "inf" : fmt::format("{}", x); // shortest exact: 6.1234567 is not 6.12346
}

// A scene value as YAML's flow form writes it: 1 not 1.0, {kind: uniform, r_max_over_r_min: 2}.
std::string label_value(const nlohmann::json& v) {
  if (v.is_number_float()) return fmt::format("{}", v.get<double>()); // shortest exact: 1000.0000001
  if (v.is_string()) return v.get<std::string>();
  if (!v.is_object()) return v.dump();
  std::string s;
  for (const auto& [k, x] : v.items())
    s += fmt::format("{}{}: {}", s.empty() ? "{" : ", ", k, label_value(x));
  return s + "}";
}

// The grid axes and N_t, then every physics key the case sets away from its default (its preset's, when it
// names one), and its replica: two cases of one listing never print alike (a size distribution, a material).
std::string case_label(const Case& c) {
  std::string s = fmt::format("b={} delta_deg={} P_spin_h={} v_imp_mps={} N_t={}", param_text(c.params.b),
                              param_text(c.params.delta_deg), param_text(c.params.P_spin_h),
                              param_text(c.params.v_imp_mps), c.params.N_t);
  static std::map<std::string, nlohmann::json> defaults; // per preset: labels are printed per case
  const nlohmann::json scene = c.scene();
  const std::string preset = scene.value("preset", std::string());
  auto it = defaults.find(preset);
  if (it == defaults.end()) {
    nlohmann::json j = nlohmann::json::object();
    if (!preset.empty()) j["preset"] = preset;
    it = defaults.emplace(preset, scene_to_json(scene_from_json(j))).first;
  }
  static const std::set<std::string> kShown{"N_t", "N_p", "t_end_tdyn"}; // shown, or a run's length
  const auto& skip = scene_keys_not_setting();
  for (const auto& [key, value] : scene.items())
    if (!skip.count(key) && !kShown.count(key) && it->second.value(key, nlohmann::json()) != value)
      s += fmt::format(" {}={}", key, label_value(value));
  // The base seed when it is not the default (a replica's own seed is derived from it: its index tells it).
  if (c.params.replica > 0)
    s += fmt::format(" replica={}", c.params.replica);
  else if (const auto seed = it->second.value("seed", nlohmann::json()); scene.value("seed", seed) != seed)
    s += fmt::format(" seed={}", label_value(scene["seed"]));
  return s;
}

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t % 3600) / 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

std::string signal_text(int sig) {
  const char* name = strsignal(sig);
  return fmt::format("killed by signal {} ({})", sig, name ? name : "?");
}

std::string exit_text(int code) {
  switch (code) {
  case 1:
    return "exit 1 (internal or I/O error)";
  case 2:
    return "exit 2 (bad input)";
  case 3:
    return "exit 3 (numerically unstable)";
  case 75:
    return "exit 75 (stopped after its test checkpoints)";
  case 127:
    return "exit 127 (solver could not be executed)";
  default:
    // The solver's own exit on a stop signal (SIGTERM from outside the runner, SIGHUP, SIGUSR1, ...): it
    // saved a checkpoint, so the retry continues from it.
    if (code > 128 && code < 128 + 65) {
      const char* name = strsignal(code - 128);
      return fmt::format("exit {} (the solver stopped on signal {} ({}) and saved a checkpoint)", code,
                         code - 128, name ? name : "?");
    }
    return fmt::format("exit {}", code);
  }
}

void imported_name_check(const Store& store, const Campaign& c, const std::filesystem::path& db) {
  // `rubble import` made this campaign: running a file of the same name would supersede the imported rows
  // (they would vanish from results and analyze) and then block their re-import. The reverse is refused by
  // import.
  const auto t = store.query("SELECT COUNT(*) FROM campaign_cases cc JOIN campaigns g ON g.campaign_id = "
                             "cc.campaign_id WHERE g.name = ? AND cc.case_id LIKE 'import%' AND "
                             "cc.superseded_unix IS NULL",
                             {c.name});
  if (const int n = std::stoi(t.rows.at(0).at(0).value_or("0")); n > 0)
    throw ConfigError(
        fmt::format("{}: campaign '{}' in {} holds {} row(s) that `rubble import` made; give the "
                    "campaign file another name (e.g. name: {}-run)",
                    c.source, c.name, db.string(), n, c.name));
}

bool process_alive(std::int64_t pid) {
  return pid > 0 && (kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
}

} // namespace

std::filesystem::path case_dir(const std::filesystem::path& db, const std::string& case_id) {
  const auto abs = std::filesystem::absolute(db);
  return abs.parent_path() / (abs.stem().string() + ".cases") / case_id;
}

std::vector<std::string> solve_argv(const RunOptions& opt, const std::filesystem::path& dir) {
  const std::string program =
      opt.solver_cmd.empty() ? std::filesystem::read_symlink("/proc/self/exe").string() : opt.solver_cmd;
  std::vector<std::string> argv = {
      program, "solve",     (dir / "case.yaml").string(), "--threads", std::to_string(opt.threads_per_job),
      "--out", dir.string()};
  const ResourceLimits defaults;
  if (opt.limits.resources.max_steps != defaults.max_steps)
    argv.insert(argv.end(), {"--max-steps", fmt::format("{}", opt.limits.resources.max_steps)});
  if (opt.limits.resources.max_memory_bytes > 0)
    argv.insert(argv.end(),
                {"--max-memory-gb", fmt::format("{}", opt.limits.resources.max_memory_bytes / 1e9)});
  if (!opt.checkpoint_every.empty()) argv.insert(argv.end(), {"--checkpoint-every", opt.checkpoint_every});
  // Always: a stopped solve (a timeout's SIGTERM, a signal) saves a checkpoint even without
  // --checkpoint-every, and the retry must continue from it; without one it starts from step 0.
  argv.push_back("--resume");
  return argv;
}

std::string result_problem(const std::string& case_id, const nlohmann::json& r) {
  if (!r.is_object() || !r.contains("scene") || !r["scene"].is_object()) return "result.json holds no scene";
  std::string id;
  try {
    id = case_id_compute(scene_to_json(scene_from_result(r, "result.json scene")));
  } catch (const std::exception& e) {
    return fmt::format("result.json has an invalid scene ({})", e.what());
  }
  if (id != case_id) return fmt::format("result.json is of another scene (case {}, not {})", id, case_id);
  const nlohmann::json::json_pointer m("/outcome/M_LR_over_M_tot");
  if (!r.contains(m) || !r.at(m).is_number()) return "result.json has no outcome.M_LR_over_M_tot";
  const double x = r.at(m).get<double>();
  if (!(x >= 0.0 && x <= 1.0)) return fmt::format("result.json has M_LR_over_M_tot = {} (not in [0, 1])", x);
  return "";
}

std::string result_simd_target(const nlohmann::json& r) {
  const nlohmann::json::json_pointer t("/numerics/simd_target");
  return r.is_object() && r.contains(t) && r.at(t).is_string() ? r.at(t).get<std::string>() : "";
}

bool simd_target_other(const std::string& target) {
  return !target.empty() && target != simd::target_name();
}

void case_rerun_reset(const std::filesystem::path& db, Store& store, const std::string& case_id) {
  store.case_reset(case_id);
  std::error_code ec;
  std::filesystem::remove(case_dir(db, case_id) / "result.json", ec);
}

int db_lock_take(const std::filesystem::path& db) {
  std::error_code ec;
  if (std::filesystem::is_directory(db, ec))
    throw std::runtime_error(fmt::format("{}: is a directory, not a database file", db.string()));
  const int fd = ::open(db.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("{}: cannot open: {}", db.string(), strerror(errno)));
  // flock locks are separate from the POSIX locks SQLite takes on the same file, so they do not interfere.
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    throw std::runtime_error(fmt::format("{}: another `rubble run` is using this database", db.string()));
  }
  return fd;
}

void case_prepare(const std::filesystem::path& dir, const std::string& yaml_text) {
  std::filesystem::create_directories(dir);
  file_write_atomic(dir / "case.yaml", yaml_text);
}

void campaign_dry_run(const Campaign& c, const RunOptions& opt, std::ostream& out) {
  rerun_ids_check(c, opt); // what --rerun would solve again is listed as `rerun`, nothing is reset
  std::map<std::string, Store::CaseStatus> states;
  if (std::filesystem::exists(opt.db)) states = Store::open(opt.db, true).case_statuses();
  std::vector<const Case*> order;
  for (const auto& k : c.cases) order.push_back(&k);
  std::stable_sort(order.begin(), order.end(),
                   [](const Case* a, const Case* b) { return a->cost > b->cost; });
  std::optional<Store> store;
  if (std::filesystem::exists(opt.db)) store.emplace(Store::open(opt.db, true));
  if (store) imported_name_check(*store, c, opt.db);
  const CostModel model = cost_estimate(store ? &*store : nullptr);
  const auto case_s = [&](const Case& k) {
    return model.wall_seconds(cost_features(k), opt.threads_per_job);
  };
  int done = 0;
  std::vector<double> pending_s; // wall seconds of each pending case on threads_per_job threads
  const auto other = store ? other_target_done(c, *store) : OtherTargetDone{};
  for (const auto* k : order) {
    const auto it = states.find(k->id);
    const bool other_target = std::binary_search(other.ids.begin(), other.ids.end(), k->id);
    const bool rerun = std::find(opt.rerun.begin(), opt.rerun.end(), k->id) != opt.rerun.end() ||
                       (opt.rerun_failed && it != states.end() && it->second.state == "failed") ||
                       (opt.rerun_other_target && other_target);
    const std::string state = rerun                        ? "rerun"
                              : other_target               ? "other"
                              : it == states.end()         ? "pending"
                              : it->second.state == "done" ? "done"
                                                           : "pending";
    done += state == "done";
    if (state != "done") pending_s.push_back(case_s(*k));
    out << fmt::format("{}  {:<7}  {}  cost {:.3g} particle-steps (~{} on {} thread(s))\n", k->id, state,
                       case_label(*k), k->cost, duration_text(case_s(*k)), opt.threads_per_job);
  }
  std::size_t search_other = 0; // search cases done on another target (listed `other`)
  std::set<std::string> search_targets;
  int n = static_cast<int>(c.cases.size());
  // Search blocks: the cases they have registered, then the ones they would propose now.
  if (!c.searches.empty()) {
    std::vector<std::vector<SearchCaseRow>> stored(c.searches.size());
    std::optional<Store> store;
    if (std::filesystem::exists(opt.db)) {
      store.emplace(Store::open(opt.db, true));
      stored = search_cases_stored(c, *store);
    }
    for (std::size_t gi = 0; gi < c.searches.size(); ++gi) {
      const auto& g = c.searches[gi];
      std::vector<SearchObservation> obs;
      for (const auto& r : stored[gi]) {
        const bool foreign = r.state == "done" && simd_target_other(r.simd_target);
        // --rerun ID (or --rerun-failed) of a search case: listed as what the run would do with it.
        const bool asked = std::find(opt.rerun.begin(), opt.rerun.end(), r.case_id) != opt.rerun.end() ||
                           (opt.rerun_failed && r.state == "failed");
        const bool is_done = r.state == "done" && !foreign && !asked;
        obs.push_back({r.kase.params.v_imp_mps, r.kase.params.replica, is_done || r.state == "failed",
                       is_done ? r.M_LR : std::nan("")});
        done += is_done;
        ++n;
        // Counted once: a stored search case still linked to the campaign is among other.ids already.
        if (foreign && !std::binary_search(other.ids.begin(), other.ids.end(), r.case_id))
          ++search_other, search_targets.insert(r.simd_target);
        out << fmt::format("{}  {:<7}  {}  cost {:.3g} particle-steps (search)\n", r.case_id,
                           is_done                                        ? "done"
                           : asked || (foreign && opt.rerun_other_target) ? "rerun"
                           : foreign                                      ? "other"
                                                                          : "pending",
                           case_label(r.kase), r.kase.cost);
      }
      const auto st = search_step(g.spec, g.replicas.count, obs, search_q_per_v2(g.base));
      for (const auto& k : search_cases(g, st.next_speeds)) {
        ++n;
        const auto it = states.find(k.id);
        const bool foreign =
            it != states.end() && it->second.state == "done" && simd_target_other(it->second.simd_target);
        if (foreign) ++search_other, search_targets.insert(it->second.simd_target);
        out << fmt::format("{}  {:<7}  {}  cost {:.3g} particle-steps (~{} on {} thread(s); search, "
                           "proposed)\n",
                           k.id, foreign ? (opt.rerun_other_target ? "rerun" : "other") : "pending",
                           case_label(k), k.cost, duration_text(case_s(k)), opt.threads_per_job);
      }
    }
    if (store)
      out << search_status_lines(c, *store);
    else
      for (const auto& g : c.searches)
        out << fmt::format("search {} ({}): start, 0/{} runs\n", g.label, g.origin, g.spec.max_runs);
  }
  if ((!other.ids.empty() || search_other > 0) && !opt.rerun_other_target) {
    search_targets.insert(other.targets.begin(), other.targets.end());
    out << fmt::format(
        "note: {} done case(s) ran on SIMD target {}, this run uses {} (listed `other`): `rubble run` "
        "refuses them unless RUBBLE_SIMD names their target or --rerun-other-target is given\n",
        other.ids.size() + search_other, fmt::join(search_targets, ", "), simd::target_name());
  }
  out << fmt::format("{} cases ({} done, {} pending)\n", n, done, n - done);
  // Wall time as the scheduler hands them out: largest first, each to the lane that frees up first.
  const int lanes = std::max(1, opt.jobs);
  std::vector<double> lane(static_cast<std::size_t>(lanes), 0.0);
  double core_s = 0;
  for (const double s : pending_s) {
    *std::min_element(lane.begin(), lane.end()) += s;
    core_s += s * opt.threads_per_job;
  }
  out << fmt::format(
      "estimated: {:.3g} core-hours, wall ~{} with --jobs {} x {} thread(s) (cost model: {})\n",
      core_s / 3600.0, duration_text(*std::max_element(lane.begin(), lane.end())), lanes, opt.threads_per_job,
      model.describe());
}

Scheduler::Scheduler(const Campaign& c, const RunOptions& opt, int workers, const std::string& backend)
    // One runner per database: a second one would hand out the same cases.
    : campaign_(c), opt_(opt), lock_fd_(db_lock_take(opt.db)), store_(Store::open(opt.db)),
      workers_(std::max(1, workers)), backend_(backend) {
  imported_name_check(store_, c, opt.db);
  tty_ = isatty(STDERR_FILENO);
  const auto linked_before = store_.case_statuses(c.name); // the campaign's cases as its last file had them
  const auto campaign_id = store_.campaign_ensure(c.name, c.description);
  store_.campaign_cases_add(campaign_id, c.text, c.cases);
  run_id_ = store_.run_begin(c.name, host_name(), getpid(), workers_, opt.threads_per_job, backend);
  recover_stale();
  other_target_resolve(c, opt, store_, std::cerr); // before anything counts as done
  for (const auto& k : c.cases) by_id_[k.id] = &k;
  const auto states = store_.case_statuses(c.name);
  total_ = static_cast<int>(c.cases.size());
  for (const auto& k : c.cases) {
    const auto& s = states.at(k.id);
    if (s.state == "done")
      ++done_;
    else if (s.state != "running")
      queue_.push_back({k.id, 0, 1}); // running: alive on another host
  }
  search_expand(true);
  startup_done_ = true;
  if (!other_target_.empty()) {
    std::set<std::string> targets;
    for (const auto& [_, t] : other_target_) targets.insert(t);
    store_.run_end(run_id_, "refused");
    throw other_target_error(opt, c.name, other_target_.size(), targets);
  }
  // A campaign is its current file: cases the edit (or another file of the same name) dropped are superseded,
  // and said so, not silently.
  const auto linked_now = store_.case_statuses(c.name);
  int dropped = 0, dropped_done = 0;
  for (const auto& [id, st] : linked_before)
    if (!linked_now.count(id)) ++dropped, dropped_done += st.state == "done";
  if (dropped)
    progress_line(
        fmt::format("campaign '{}': {} case(s) of its previous file ({} done) are not in this one: kept "
                    "in the database with their results, left out of status, results and analyze "
                    "--campaign '{}' (without --campaign those show every case of the database; running "
                    "the previous file again brings them back)",
                    c.name, dropped, dropped_done, c.name));
  std::stable_sort(queue_.begin(), queue_.end(),
                   [&](const Queued& a, const Queued& b) { return by_id_[a.id]->cost > by_id_[b.id]->cost; });
  cost_ = cost_estimate(&store_);
  progress_line(
      fmt::format("campaign '{}': {} cases, {} done, {} to run; {} x {} thread(s), backend {}; db {}", c.name,
                  total_, done_, queue_.size(), workers_, opt.threads_per_job, backend, opt.db.string()));
}

Scheduler::~Scheduler() {
  if (tty_) std::cerr << "\n";
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

void Scheduler::search_expand(bool startup) {
  if (campaign_.searches.empty()) return;
  const auto stored = search_cases_stored(campaign_, store_);
  const auto in_flight = [&](const std::string& id) {
    return running_.count(id) ||
           std::any_of(queue_.begin(), queue_.end(), [&](const Queued& q) { return q.id == id; });
  };
  std::vector<Case> fresh;
  for (std::size_t gi = 0; gi < campaign_.searches.size(); ++gi) {
    const auto& g = campaign_.searches[gi];
    std::vector<SearchObservation> obs;
    for (auto r : stored[gi]) {
      if (r.state == "done" && simd_target_other(r.simd_target) && !other_target_.count(r.case_id))
        r.state = other_target_reset(r.case_id, r.simd_target) ? "pending" : "other_target";
      if (other_target_.count(r.case_id)) r.state = "other_target"; // not this target's: the walk waits
      if (startup && !by_id_.count(r.case_id)) {
        search_cases_.push_back(r.kase);
        by_id_[r.case_id] = &search_cases_.back();
        ++total_;
        if (r.state == "done")
          ++done_;
        else if (r.state != "running" && r.state != "other_target")
          queue_.push_back({r.case_id, 0, 1});
      } else if (r.state == "pending" && !in_flight(r.case_id) && by_id_.count(r.case_id)) {
        queue_.push_back({r.case_id, 0, 1}); // reset just now (--rerun-other-target)
      }
      const bool finished = (r.state == "done" || r.state == "failed") && !in_flight(r.case_id);
      obs.push_back({r.kase.params.v_imp_mps, r.kase.params.replica, finished,
                     r.state == "done" ? r.M_LR : std::nan("")});
    }
    const auto s = search_step(g.spec, g.replicas.count, obs, search_q_per_v2(g.base));
    for (auto& k : search_cases(g, s.next_speeds))
      if (!by_id_.count(k.id)) fresh.push_back(std::move(k));
    if (!s.next_speeds.empty())
      progress_line(fmt::format("search  {}: {}, {} runs{}", g.label, s.phase, s.runs,
                                std::isfinite(s.v_star_mps) ? fmt::format(", v* {:.3f} m/s", s.v_star_mps)
                                                            : std::string()));
  }
  if (fresh.empty() && !startup) return;
  // The store supersedes every link not passed (a campaign is its current file): pass the file's fixed
  // cases and every case of its current search groups, stored and new.
  std::vector<Case> all = campaign_.cases;
  all.insert(all.end(), search_cases_.begin(), search_cases_.end());
  all.insert(all.end(), fresh.begin(), fresh.end());
  store_.campaign_cases_add(store_.campaign_ensure(campaign_.name, campaign_.description), campaign_.text,
                            all);
  if (fresh.empty()) return;
  const auto states = store_.case_statuses(campaign_.name);
  bool known_done = false;
  for (auto& k : fresh) {
    search_cases_.push_back(std::move(k));
    const Case& added = search_cases_.back();
    by_id_[added.id] = &added;
    ++total_;
    const auto it = states.find(added.id);
    const bool foreign =
        it != states.end() && it->second.state == "done" && simd_target_other(it->second.simd_target);
    if (foreign && !other_target_reset(added.id, it->second.simd_target)) continue; // the walk waits on it
    if (!foreign && it != states.end() && it->second.state == "done") {
      ++done_; // the same scene was run before (another campaign): its result counts now
      known_done = true;
    } else {
      queue_.push_back({added.id, 0, 1});
    }
  }
  if (known_done) search_expand(false); // terminates: every round spends budget
}

bool Scheduler::other_target_reset(const std::string& case_id, const std::string& target) {
  if (!opt_.rerun_other_target) {
    // At start-up these are refused together once the expansion is over; later (a proposal meeting another
    // campaign's result) the search waits on it, and this says why.
    if (other_target_.emplace(case_id, target).second && startup_done_)
      progress_line(fmt::format("warning: {} (proposed by a search) is done on SIMD target {}, this run uses "
                                "{}: not counted, its search waits (RUBBLE_SIMD={} or --rerun-other-target)",
                                case_id, target, simd::target_name(), target));
    return false;
  }
  case_rerun_reset(opt_.db, store_, case_id);
  progress_line(fmt::format("rerun {}: done on SIMD target {}, solving it again here (--rerun-other-target)",
                            case_id, target));
  return true;
}

void Scheduler::recover_stale() {
  const std::string me = host_name();
  const double now = unix_time();
  for (const auto& [id, s] : store_.case_statuses()) {
    if (s.state != "running") continue;
    // We hold the database lock, so no live runner on this host owns it; elsewhere trust the heartbeat.
    const bool dead = s.runner_host == me || now - s.heartbeat_unix > opt_.stale_s;
    if (!dead) continue;
    Store::Attempt a;
    a.case_id = id;
    a.status = "lost";
    a.host = s.runner_host;
    a.end_unix = now;
    a.error = fmt::format("runner {}:{} died (pid {}); re-queued", s.runner_host, s.runner_pid,
                          process_alive(s.runner_pid) && s.runner_host == me ? "reused" : "gone");
    store_.attempt_record(a, "pending", nullptr);
  }
}

std::unique_ptr<Scheduler::Job> Scheduler::next() {
  if (!output_full_.empty()) return nullptr; // every case would fail the same way until space is freed
  const double now = monotonic_time();
  for (auto it = queue_.begin(); it != queue_.end(); ++it) {
    if (it->not_before > now) continue;
    const Queued q = *it;
    queue_.erase(it);
    const Case& k = *by_id_.at(q.id);
    auto job = std::make_unique<Job>(Job{q.id, case_yaml(k), case_dir(opt_.db, q.id), q.attempt});
    // A solve that finished after the runner last recorded anything: its result is already there.
    const auto result = job->dir / "result.json";
    if (std::filesystem::exists(result)) {
      std::ifstream in(result);
      std::stringstream ss;
      ss << in.rdbuf();
      const auto parsed = nlohmann::json::parse(ss.str(), nullptr, false);
      std::string problem = parsed.is_discarded() ? "not valid JSON" : result_problem(q.id, parsed);
      if (const auto t = result_simd_target(parsed); problem.empty() && simd_target_other(t))
        problem = fmt::format("it ran on SIMD target {} and this machine runs {} (its piles differ)", t,
                              simd::target_name());
      if (problem.empty()) {
        Store::Attempt a;
        a.case_id = q.id;
        a.status = "recovered";
        a.code_version = rubble::code_version();
        a.host = host_name();
        a.backend = backend_;
        a.end_unix = unix_time();
        a.exit_code = 0;
        a.error = "result.json found in the case directory; recorded without re-running";
        const std::string text = ss.str();
        store_.attempt_record(a, "done", &text);
        ++done_;
        ++recovered_;
        progress_line(fmt::format("recovered {} ({}) from {}", q.id, case_label(k), result.string()));
        return next();
      }
      // Not ours to trust: set aside (for whoever put it there) and run the case again.
      progress_line(fmt::format("ignored {}: {}; running the case again", result.string(), problem));
      std::filesystem::rename(result, job->dir / "result.json.rejected");
    }
    return job;
  }
  return nullptr;
}

void Scheduler::started(const Job& job) {
  store_.case_claim(job.case_id, host_name(), getpid());
  running_[job.case_id] = monotonic_time();
  if (!tty_)
    progress_line(fmt::format("start   {} ({}) attempt {}", job.case_id, case_label(*by_id_[job.case_id]),
                              job.attempt));
}

// The provenance every attempt records, finished or interrupted.
Store::Attempt Scheduler::attempt_base(const Job& job, const ChildOutcome& o) const {
  Store::Attempt a;
  a.case_id = job.case_id;
  a.code_version = rubble::code_version();
  a.host = o.host;
  a.backend = backend_;
  a.rank = o.rank;
  a.start_unix = o.start_unix;
  a.end_unix = o.end_unix;
  a.wall_s = o.wall_s;
  a.threads = opt_.threads_per_job;
  a.exit_code = o.exit_code;
  a.signal = o.signal;
  a.log_tail = o.log_tail;
  return a;
}

void Scheduler::finished(const Job& job, const ChildOutcome& o) {
  running_.erase(job.case_id);
  const Case& k = *by_id_.at(job.case_id);
  Store::Attempt a = attempt_base(job, o);
  a.cpu_user_s = o.cpu_user_s;
  a.cpu_sys_s = o.cpu_sys_s;
  a.peak_rss_kb = o.peak_rss_kb;
  a.seed = k.params.seed;
  std::string result_bad;
  if (o.result_json) {
    const auto parsed = nlohmann::json::parse(*o.result_json, nullptr, false);
    result_bad =
        parsed.is_discarded() ? "result.json is not valid JSON" : result_problem(job.case_id, parsed);
    // One campaign, one set of piles: a worker on another CPU (an MPI node) built another pile. Not recorded
    // as done (the next run would refuse it): a failed attempt that says why (retried, maybe elsewhere).
    if (const auto t = result_simd_target(parsed); result_bad.empty() && simd_target_other(t))
      result_bad = fmt::format("it ran on SIMD target {}, this runner's is {} (its pile differs from the "
                               "others'): set RUBBLE_SIMD to one target on every node",
                               t, simd::target_name());
  }
  if (o.result_json && result_bad.empty()) {
    try {
      const auto r = nlohmann::json::parse(*o.result_json);
      if (r.contains("rubble_version") && r["rubble_version"].is_string())
        a.code_version = r["rubble_version"];
    } catch (...) {
    }
    a.status = "ok";
    try {
      store_.attempt_record(a, "done", &*o.result_json);
    } catch (const DbError&) {
      // The database cannot take the result (full, a file size limit, locked): it is safe in the case folder,
      // and the next run records it ("recovered"). Hand the case back instead of leaving it `running` under
      // a runner that stops now (the smaller write may still fit; status also checks the runner's pid).
      try {
        store_.case_requeue(job.case_id);
      } catch (const DbError&) {
      }
      throw;
    }
    ++done_;
    // Measured speed replaces the prior as soon as there is one.
    cost_ = cost_estimate(&store_);
    progress_line(fmt::format("done    {} ({}) in {}", job.case_id, case_label(k), duration_text(o.wall_s)));
    search_expand(false);
    return;
  }
  std::string why;
  if (o.timed_out)
    why = fmt::format("timeout after {} s", opt_.timeout_s);
  else if (o.signal)
    why = signal_text(o.signal);
  else if (o.exit_code == 0)
    why = result_bad.empty() ? "exit 0 but no valid result.json" : "exit 0 but " + result_bad;
  else
    why = exit_text(o.exit_code);
  if (!o.error.empty()) why += ": " + o.error;
  a.status = o.timed_out ? "timeout" : "failed";
  a.error = why;
  // Bad input (exit 2) and an unstable run (exit 3) are deterministic: they would fail again the same way.
  // A timeout would too, unless the case left a checkpoint to resume from. Signals, I/O errors may pass.
  // Output full (exit 1 with an OutputFull's advice): the case is not at fault and would fail the same way
  // until space is freed; it goes back to pending, and no further case starts.
  if (!o.timed_out && !o.signal && o.exit_code == 1 && output_full_said(o.error)) {
    store_.attempt_record(a, "pending", nullptr);
    if (output_full_.empty()) output_full_ = why;
    progress_line(
        fmt::format("STOP    {} ({}): {}; no further case starts", job.case_id, case_label(k), why));
    return;
  }
  const bool deterministic = !o.timed_out && !o.signal && (o.exit_code == 2 || o.exit_code == 3);
  const bool resumable = std::filesystem::exists(job.dir / "checkpoint.bin");
  const bool retry = !deterministic && (!o.timed_out || resumable) && job.attempt <= opt_.retries;
  if (retry) {
    const double wait = opt_.backoff_s * std::pow(2.0, job.attempt - 1);
    store_.attempt_record(a, "pending", nullptr);
    queue_.insert(queue_.begin(), {job.case_id, monotonic_time() + wait, job.attempt + 1});
    progress_line(
        fmt::format("retry   {} ({}) in {}: {}", job.case_id, case_label(k), duration_text(wait), why));
  } else {
    store_.attempt_record(a, "failed", nullptr);
    ++failed_;
    progress_line(fmt::format("FAILED  {} ({}): {}", job.case_id, case_label(k), why));
    search_expand(false);
  }
}

void Scheduler::interrupted(const Job& job, const ChildOutcome& o) {
  running_.erase(job.case_id);
  Store::Attempt a = attempt_base(job, o);
  a.status = "interrupted";
  a.error = "interrupted by the runner (SIGINT/SIGTERM); case back to pending";
  store_.attempt_record(a, "pending", nullptr);
}

void Scheduler::lost(const Job& job, const std::string& why) {
  running_.erase(job.case_id);
  Store::Attempt a;
  a.case_id = job.case_id;
  a.status = "lost";
  a.code_version = rubble::code_version();
  a.backend = backend_;
  a.end_unix = unix_time();
  a.threads = opt_.threads_per_job;
  a.error = why;
  store_.attempt_record(a, "pending", nullptr);
  queue_.insert(queue_.begin(), {job.case_id, 0, job.attempt});
  progress_line(fmt::format("requeue {}: {}", job.case_id, why));
}

bool Scheduler::all_done() const {
  return (queue_.empty() || !output_full_.empty()) && running_.empty();
}

double Scheduler::eta_s() const {
  const auto case_s = [&](const std::string& id) {
    return cost_.wall_seconds(cost_features(*by_id_.at(id)), opt_.threads_per_job);
  };
  double remaining = 0;
  for (const auto& q : queue_) remaining += case_s(q.id);
  const double now = monotonic_time();
  for (const auto& [id, t0] : running_) remaining += std::max(0.0, case_s(id) - (now - t0));
  const auto lanes =
      std::max<std::size_t>(1, std::min<std::size_t>(workers_, queue_.size() + running_.size()));
  return remaining / static_cast<double>(lanes);
}

void Scheduler::progress_line(const std::string& text) {
  if (tty_) std::cerr << "\r\033[K";
  std::cerr << text << "\n";
  if (tty_) progress_draw(true);
}

void Scheduler::progress_draw(bool force) {
  const double now = monotonic_time();
  if (!tty_ || (!force && now - last_draw_ < 0.5)) return;
  last_draw_ = now;
  constexpr int width = 30;
  const int filled = total_ ? width * (done_ + failed_) / total_ : width;
  std::cerr << fmt::format("\r\033[K[{}{}] {}/{} done, {} running, {} failed, ETA {}",
                           std::string(filled, '#'), std::string(width - filled, '.'), done_, total_,
                           running_.size(), failed_, duration_text(eta_s()))
            << std::flush;
}

void Scheduler::tick() {
  const double now = monotonic_time();
  if (now - last_heartbeat_ >= opt_.heartbeat_s) {
    last_heartbeat_ = now;
    std::vector<std::string> ids;
    for (const auto& [id, t0] : running_) ids.push_back(id);
    store_.cases_heartbeat(ids);
    store_.run_update(run_id_, eta_s(), cost_.a);
    if (!tty_ && !running_.empty())
      progress_line(fmt::format("progress {}/{} done, {} running, {} failed, ETA {}", done_, total_,
                                running_.size(), failed_, duration_text(eta_s())));
  }
  progress_draw(false);
}

int Scheduler::exit_code() const {
  if (run_control_interrupted()) return kRunInterrupted;
  if (!output_full_.empty()) return kRunOutputFull;
  // A search that met another target's result part-way through waits on it: the campaign is not finished.
  return failed_ || !other_target_.empty() ? kRunSomeFailed : kRunOk;
}

void Scheduler::end(const std::string& how) {
  const std::string ended = output_full_.empty() ? how : "stopped (output full)";
  store_.run_update(run_id_, 0, cost_.a);
  store_.run_end(run_id_, ended);
  progress_line(
      fmt::format("{}: {}/{} done ({} recovered), {} failed", ended, done_, total_, recovered_, failed_));
  if (!output_full_.empty())
    progress_line(fmt::format("stopped: {}; {} case(s) still pending: free space, then `rubble run` again "
                              "continues (finished results are kept)",
                              output_full_, total_ - done_ - recovered_ - failed_));
  if (!other_target_.empty())
    progress_line(fmt::format("not finished: {} search case(s) are done on another SIMD target and were not "
                              "counted (their searches wait): run again with RUBBLE_SIMD set to it, or with "
                              "--rerun-other-target",
                              other_target_.size()));
}

namespace {

int local_run(const Campaign& c, const RunOptions& opt) {
  Scheduler s(c, opt, opt.jobs, "local");
  struct Running {
    std::unique_ptr<Scheduler::Job> job;
    Child child;
  };
  std::vector<Running> running;
  bool stopping = false;
  while (!(s.all_done() && running.empty())) {
    if (run_control_interrupted() && !stopping) {
      stopping = true;
      for (auto& r : running) r.child.stop(true);
    }
    while (!stopping && static_cast<int>(running.size()) < opt.jobs) {
      auto job = s.next();
      if (!job) break;
      case_prepare(job->dir, job->yaml);
      ChildSpec spec{solve_argv(opt, job->dir),
                     {fmt::format("OMP_NUM_THREADS={}", opt.threads_per_job),
                      fmt::format("RUBBLE_SWEEP_ATTEMPT={}", job->attempt)},
                     job->dir / "solve.log",
                     opt.timeout_s};
      Child child = Child::spawn(spec);
      s.started(*job);
      running.push_back({std::move(job), std::move(child)});
    }
    for (auto it = running.begin(); it != running.end();) {
      if (!it->child.poll()) {
        ++it;
        continue;
      }
      auto o = it->child.outcome(it->job->dir);
      o.case_id = it->job->case_id;
      if (o.interrupted && !o.result_json)
        s.interrupted(*it->job, o);
      else
        s.finished(*it->job, o);
      it = running.erase(it);
    }
    if (stopping && running.empty()) break;
    s.tick();
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  s.end(stopping ? "interrupted" : "finished");
  return s.exit_code();
}

} // namespace

int campaign_run(const Campaign& c, const RunOptions& opt) {
  run_control_install();
  // `--db runs/new/r.sqlite` in a fresh checkout: make the folder, as the database file itself is made.
  if (const auto dir = std::filesystem::absolute(opt.db).parent_path(); !std::filesystem::exists(dir)) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec)
      throw std::runtime_error(fmt::format("{}: cannot create the database's directory {}: {}",
                                           opt.db.string(), dir.string(), ec.message()));
  }
  // The cases' folders go under <db stem>.cases: a file of that name would fail the first case deep in
  // std::filesystem ("Not a directory"), after the campaign was registered.
  if (const auto cases = case_dir(opt.db, "x").parent_path();
      std::filesystem::exists(cases) && !std::filesystem::is_directory(cases))
    throw std::runtime_error(
        fmt::format("{}: its case folder {} is a file, not a folder: move the file away, "
                    "or give another --db",
                    opt.db.string(), cases.string()));
  if (!opt.rerun.empty() || opt.rerun_failed) {
    if (opt.backend == "mpi")
      throw std::runtime_error("--rerun and --rerun-failed work with the local backend only");
    campaign_rerun_prepare(c, opt, std::cerr);
  }
  if (opt.backend == "mpi") return campaign_run_mpi(c, opt);
  return local_run(c, opt);
}

} // namespace rubble::sweep
