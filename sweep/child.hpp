// One `rubble solve` as a child process: own process group (so a timeout or interrupt kills the whole
// group), output to a log file, killed when the runner dies (PR_SET_PDEATHSIG), rusage from wait4.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <sys/types.h>

namespace rubble::sweep {

struct ChildSpec {
  std::vector<std::string> argv;               // argv[0] is the program path
  std::vector<std::string> env;                // extra "KEY=value" entries
  std::filesystem::path log;                   // stdout and stderr go here (truncated)
  double timeout_s = 0;                        // 0: none
};

// What became of one finished child: everything an attempt row records.
struct ChildOutcome {
  std::string case_id;
  int exit_code = -1, signal = 0;
  bool timed_out = false, interrupted = false;
  double start_unix = 0, end_unix = 0, wall_s = 0, cpu_user_s = 0, cpu_sys_s = 0;
  long peak_rss_kb = 0;
  std::string host;
  int rank = 0;
  std::string error;                      // the solver's "error: ..." line, or what went wrong
  std::string log_tail;                   // last lines of the log
  std::optional<std::string> result_json; // text of DIR/result.json when it exists and parses

  nlohmann::json to_json() const;
  static ChildOutcome from_json(const nlohmann::json& j);
};

class Child {
public:
  static Child spawn(const ChildSpec& spec); // throws std::runtime_error when fork/exec setup fails
  // Non-blocking: true once the child has been reaped. Enforces the timeout (TERM, then KILL after a grace).
  bool poll();
  // Ask the whole process group to stop (TERM now, KILL after the grace period on later polls).
  void stop(bool interrupted);
  pid_t pid() const { return pid_; }
  double elapsed_s() const;
  // The outcome once poll() returned true; reads DIR/result.json and the log.
  ChildOutcome outcome(const std::filesystem::path& dir) const;

private:
  pid_t pid_ = -1;
  double start_unix_ = 0, start_mono_ = 0, stop_mono_ = -1, timeout_s_ = 0;
  bool timed_out_ = false, interrupted_ = false, reaped_ = false;
  int status_ = 0;
  double end_unix_ = 0, wall_s_ = 0, cpu_user_s_ = 0, cpu_sys_s_ = 0;
  long rss_kb_ = 0;
  std::filesystem::path log_;
};

// Last n lines of a file; the last line that starts with "error:" (empty when none).
std::string file_tail(const std::filesystem::path& path, int n);
std::string log_error_line(const std::filesystem::path& path);

std::string host_name();
double unix_time();
double monotonic_time();

} // namespace rubble::sweep
