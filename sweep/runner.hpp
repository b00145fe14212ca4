// Running a campaign: resumable scheduling of cases (longest first), retries, timeouts, progress, ETA.
// Backends: a local pool of child processes, or MPI ranks (campaign_run_mpi in sweep/run_control.hpp,
// implemented in sweep/mpi_backend.cpp). How to run: docs/sweep.md.
#pragma once

#include "sweep/campaign.hpp"
#include "sweep/child.hpp"
#include "sweep/cost_model.hpp"
#include "sweep/store.hpp"

#include <cstdint>
#include <deque>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace rubble::sweep {

struct RunOptions {
  std::filesystem::path db = "results.sqlite";
  int jobs = 1;
  int threads_per_job = 1;
  std::string backend = "local"; // local | mpi
  bool dry_run = false;
  int retries = 2;      // extra attempts after a failure (not after bad input, exit 2, nor a timeout)
  double timeout_s = 0; // per case; 0: none
  double backoff_s = 2; // wait before retry k: backoff_s * 2^(k-1)
  double heartbeat_s = 10;
  double stale_s = 120; // a running case whose heartbeat is older (other hosts) is re-queued
  // Each case checkpoints this often and resumes from its checkpoint when run again (`rubble solve
  // --checkpoint-every ... --resume`); empty: no checkpoints.
  std::string checkpoint_every = "15m";
  CampaignLimits limits; // passed on to each case's solver (--max-steps, --max-memory-gb)
  // Test-only: run this program instead of `<this rubble> solve` (same arguments). docs/sweep.md.
  std::string solver_cmd;
  std::vector<std::string> rerun;  // case ids to solve again (sweep/rerun.hpp)
  bool rerun_failed = false;       // and every failed case of the campaign
  bool rerun_other_target = false; // and every done case whose result ran on another SIMD target
};

// Why a case's result.json cannot be recorded as its result (empty when it can): it must be of this case's
// scene (case_id_compute of its resolved scene) and hold a finite M_LR/M_tot in [0, 1].
std::string result_problem(const std::string& case_id, const nlohmann::json& result);

// The SIMD target a result.json's run used (numerics.simd_target); empty when it does not say.
std::string result_simd_target(const nlohmann::json& result);

// A recorded target that is not this process's (docs/sweep.md, "SIMD targets"); an empty one (imported rows,
// older results) is not another.
bool simd_target_other(const std::string& target);

// A case back to pending for solving again: its result and provenance rows go (Store::case_reset) and its
// result.json, so the next run solves it instead of recovering it.
void case_rerun_reset(const std::filesystem::path& db, Store& store, const std::string& case_id);

// Takes the one-runner-per-database lock: flock on the database file itself (created empty if absent), so
// every path to it (symlinks, relative paths) meets the same lock. Returns the descriptor; throws
// std::runtime_error "another `rubble run` is using this database" when held.
int db_lock_take(const std::filesystem::path& db);

// Process exit codes of `rubble run`.
// kRunOutputFull: a case could not write its output (disk full, quota or file size limit): the run stopped
// starting cases; the unfinished ones stay pending for the next `rubble run`. An I/O error: exit 1.
constexpr int kRunOk = 0, kRunSomeFailed = 1, kRunBadInput = 2, kRunOutputFull = 1, kRunInterrupted = 130;

// Where a case's files live: <db dir>/<db stem>.cases/<case_id>/.
std::filesystem::path case_dir(const std::filesystem::path& db, const std::string& case_id);

// The program and arguments that solve a case (argv[0] is /proc/self/exe unless solver_cmd is set).
std::vector<std::string> solve_argv(const RunOptions& opt, const std::filesystem::path& dir);

// Writes DIR/case.yaml for a case.
void case_prepare(const std::filesystem::path& dir, const std::string& yaml_text);

// `--dry-run`: one line per case (id, state, parameters, estimated cost), then `N cases (D done, P pending)`.
void campaign_dry_run(const Campaign& c, const RunOptions& opt, std::ostream& out);

// Runs every case of the campaign not yet done; returns a kRun* exit code.
int campaign_run(const Campaign& c, const RunOptions& opt);

// The backend-independent part of a run: owns the store, the queue, retry policy, progress and ETA.
// Backends ask for the next case, report where it started and hand back its outcome.
class Scheduler {
public:
  Scheduler(const Campaign& c, const RunOptions& opt, int workers, const std::string& backend);
  ~Scheduler();

  struct Job {
    std::string case_id, yaml;
    std::filesystem::path dir;
    int attempt = 0; // 1-based within this run
  };
  // The next case ready to start (longest expected first), or nullptr when none is ready now.
  // A case whose DIR/result.json already exists is recorded as recovered instead of being returned.
  std::unique_ptr<Job> next();
  void started(const Job& job);
  void finished(const Job& job, const ChildOutcome& o);
  Store::Attempt attempt_base(const Job& job, const ChildOutcome& o) const;
  void interrupted(const Job& job, const ChildOutcome& o); // back to pending, not counted
  void lost(const Job& job, const std::string& why);       // its worker died: re-queued now, not counted
  bool all_done() const; // nothing queued (or the output is full) and nothing running
  bool anything_queued() const { return !queue_.empty(); }
  void tick(); // heartbeat and progress; call often
  int exit_code() const;
  void end(const std::string& how);
  const RunOptions& options() const { return opt_; }
  Store& store() { return store_; }

private:
  void progress_line(const std::string& text);
  void progress_draw(bool force);
  double eta_s() const;
  void recover_stale();
  // Search blocks: queue their stored unfinished cases (startup) and register the speeds they propose now.
  void search_expand(bool startup);
  // A done case a search reaches whose result ran on another SIMD target (docs/sweep.md, "SIMD targets"):
  // with --rerun-other-target reset (true: run it again here); else kept aside in other_target_ (false),
  // which the search then waits on and the start of the run refuses.
  bool other_target_reset(const std::string& case_id, const std::string& target);

  const Campaign& campaign_;
  RunOptions opt_;
  int lock_fd_ = -1; // before store_: the lock is taken before the schema is touched
  Store store_;
  int workers_;
  std::string backend_;
  std::int64_t run_id_ = 0;
  std::map<std::string, const Case*> by_id_;
  std::deque<Case> search_cases_; // cases proposed by search blocks (stable addresses for by_id_)
  struct Queued {
    std::string id;
    double not_before = 0;
    int attempt = 1;
  };
  std::vector<Queued> queue_;             // sorted by cost, largest first
  std::map<std::string, double> running_; // case id -> monotonic start
  int total_ = 0, done_ = 0, failed_ = 0, recovered_ = 0;
  std::map<std::string, std::string> other_target_; // case id -> the SIMD target its result ran on
  bool startup_done_ = false;
  std::string output_full_; // why a case could not write its output: no case starts after it
  CostModel cost_;          // thread-seconds per case, fitted to the finished runs (or the prior)
  double last_heartbeat_ = 0, last_draw_ = 0;
  bool tty_ = false;
};

} // namespace rubble::sweep
