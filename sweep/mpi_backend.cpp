// `--backend mpi`: rank 0 owns the database and the queue, ranks 1..n-1 each run one case at a time as a
// child process and send back its outcome (with the text of result.json). A rank that stops sending
// heartbeats has its case re-queued and gets no more work.
#include <chrono>
#include <iostream>
#include <map>
#include <set>
#include <thread>

#include <fmt/format.h>
#include <mpi.h>

#include "sweep/run_control.hpp"
#include "sweep/runner.hpp"

namespace rubble::sweep {
namespace {

enum Tag : int { kReady = 1, kJob = 2, kOutcome = 3, kHeartbeat = 4, kStop = 5 };

void message_send(int to, int tag, const std::string& text) {
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}

// A message if one is waiting (from anyone when from < 0).
bool message_poll(int from, int& source, int& tag, std::string& text) {
  int flag = 0;
  MPI_Status st;
  MPI_Iprobe(from < 0 ? MPI_ANY_SOURCE : from, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return false;
  int n = 0;
  MPI_Get_count(&st, MPI_CHAR, &n);
  text.assign(static_cast<std::size_t>(n), '\0');
  MPI_Recv(text.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  source = st.MPI_SOURCE;
  tag = st.MPI_TAG;
  return true;
}

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

int coordinator(const Campaign& c, const RunOptions& opt, int size) {
  Scheduler s(c, opt, size - 1, "mpi");
  std::set<int> idle;
  std::set<int> dead;
  std::map<int, std::unique_ptr<Scheduler::Job>> busy;
  std::map<int, double> last_seen;
  const double dead_after = 6 * opt.heartbeat_s;
  bool stopping = false;
  double stop_since = 0;
  while (true) {
    int source = 0, tag = 0;
    std::string text;
    while (message_poll(-1, source, tag, text)) {
      last_seen[source] = monotonic_time();
      if (dead.count(source)) continue;
      if (tag == kReady) idle.insert(source);
      else if (tag == kOutcome) {
        auto o = ChildOutcome::from_json(nlohmann::json::parse(text));
        o.rank = source;
        auto it = busy.find(source);
        if (it != busy.end()) {
          if (o.interrupted && !o.result_json) s.interrupted(*it->second, o);
          else s.finished(*it->second, o);
          busy.erase(it);
        }
        idle.insert(source);
      }
    }
    const double now = monotonic_time();
    for (auto it = busy.begin(); it != busy.end();) {
      if (now - last_seen[it->first] > dead_after) {
        s.lost(*it->second, fmt::format("rank {} silent for {:.0f} s: presumed dead", it->first, now - last_seen[it->first]));
        dead.insert(it->first);
        it = busy.erase(it);
      } else {
        ++it;
      }
    }
    if (run_control_interrupted() && !stopping) {
      stopping = true;
      stop_since = now;
    }
    while (!stopping && !idle.empty()) {
      auto job = s.next();
      if (!job) break;
      const int rank = *idle.begin();
      idle.erase(idle.begin());
      nlohmann::json msg = {{"case_id", job->case_id}, {"dir", job->dir.string()}, {"yaml", job->yaml},
                            {"attempt", job->attempt}};
      message_send(rank, kJob, msg.dump());
      s.started(*job);
      last_seen[rank] = now;
      busy[rank] = std::move(job);
    }
    if (busy.empty() && (stopping || s.all_done())) break;
    if (stopping && now - stop_since > 30) break; // workers that do not answer are not waited for forever
    if (busy.empty() && !s.anything_queued() && idle.size() + dead.size() == static_cast<std::size_t>(size - 1)) break;
    if (dead.size() == static_cast<std::size_t>(size - 1)) {
      std::cerr << "error: every MPI worker rank is dead\n";
      break;
    }
    s.tick();
    sleep_ms(20);
  }
  for (int r = 1; r < size; ++r)
    if (!dead.count(r)) message_send(r, kStop, "");
  s.end(stopping ? "interrupted" : "finished");
  return s.exit_code();
}

void worker(const RunOptions& opt, int rank) {
  message_send(0, kReady, "");
  while (true) {
    int source = 0, tag = 0;
    std::string text;
    if (!message_poll(0, source, tag, text)) {
      sleep_ms(20);
      continue;
    }
    if (tag == kStop) return;
    if (tag != kJob) continue;
    const auto msg = nlohmann::json::parse(text);
    const std::filesystem::path dir = msg.at("dir").get<std::string>();
    ChildOutcome o;
    try {
      case_prepare(dir, msg.at("yaml").get<std::string>());
      ChildSpec spec{solve_argv(opt, dir),
                     {fmt::format("OMP_NUM_THREADS={}", opt.threads_per_job),
                      fmt::format("RUBBLE_SWEEP_ATTEMPT={}", msg.at("attempt").get<int>())},
                     dir / "solve.log",
                     opt.timeout_s};
      Child child = Child::spawn(spec);
      double last_beat = monotonic_time();
      bool stop_received = false;
      while (!child.poll()) {
        if (run_control_interrupted()) child.stop(true);
        if (message_poll(0, source, tag, text) && tag == kStop) {
          stop_received = true;
          child.stop(true);
        }
        if (monotonic_time() - last_beat > opt.heartbeat_s / 2) {
          message_send(0, kHeartbeat, msg.at("case_id").get<std::string>());
          last_beat = monotonic_time();
        }
        sleep_ms(50);
      }
      o = child.outcome(dir);
      if (stop_received) o.interrupted = true;
    } catch (const std::exception& e) {
      o.error = e.what();
      o.exit_code = 1;
      o.host = host_name();
    }
    o.case_id = msg.at("case_id").get<std::string>();
    o.rank = rank;
    message_send(0, kOutcome, o.to_json().dump());
  }
}

} // namespace

bool mpi_available() { return true; }

int campaign_run_mpi(const Campaign& c, const RunOptions& opt) {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN); // a dead peer is an event, not an abort
  int code = kRunOk;
  if (size < 2) {
    if (rank == 0) std::cerr << "error: --backend mpi needs at least 2 ranks (rank 0 coordinates), e.g. mpirun -np 3\n";
    code = kRunBadInput;
  } else if (rank == 0) {
    try {
      code = coordinator(c, opt, size);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      for (int r = 1; r < size; ++r) message_send(r, kStop, "");
      code = kRunBadInput;
    }
  } else {
    worker(opt, rank);
  }
  MPI_Finalize();
  return code;
}

} // namespace rubble::sweep
