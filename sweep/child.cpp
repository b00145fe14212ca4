#include "sweep/child.hpp"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <deque>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

extern char** environ;

namespace rubble::sweep {
namespace {
constexpr double kKillGrace_s = 3.0; // TERM first so the solver can exit; KILL if it does not
}

double unix_time() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
double monotonic_time() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string host_name() {
  char buf[256] = {};
  gethostname(buf, sizeof buf - 1);
  return buf;
}

Child Child::spawn(const ChildSpec& spec) {
  // Everything the child needs is prepared before fork: after it only async-signal-safe calls.
  std::vector<char*> argv;
  for (const auto& a : spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<std::string> env_store;
  for (char** e = environ; *e; ++e) env_store.emplace_back(*e);
  for (const auto& e : spec.env) env_store.push_back(e);
  std::vector<char*> envp;
  for (auto& e : env_store) envp.push_back(e.data());
  envp.push_back(nullptr);
  const int log_fd = ::open(spec.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) throw std::runtime_error(fmt::format("{}: cannot open log: {}", spec.log.string(), strerror(errno)));
  const pid_t parent = getpid();

  Child c;
  c.start_unix_ = unix_time();
  c.start_mono_ = monotonic_time();
  c.timeout_s_ = spec.timeout_s;
  c.log_ = spec.log;
  const pid_t pid = fork();
  if (pid < 0) {
    ::close(log_fd);
    throw std::runtime_error(fmt::format("fork failed: {}", strerror(errno)));
  }
  if (pid == 0) {
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGKILL); // a SIGKILLed runner must not leave solvers behind
    if (getppid() != parent) _exit(127);
    dup2(log_fd, STDOUT_FILENO);
    dup2(log_fd, STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    execve(argv[0], argv.data(), envp.data());
    const char msg[] = "error: cannot execute the solver\n";
    [[maybe_unused]] auto w = write(STDERR_FILENO, msg, sizeof msg - 1);
    _exit(127);
  }
  setpgid(pid, pid); // also in the parent: no race with the first killpg
  ::close(log_fd);
  c.pid_ = pid;
  return c;
}

double Child::elapsed_s() const { return monotonic_time() - start_mono_; }

void Child::stop(bool interrupted) {
  if (reaped_ || stop_mono_ >= 0) return;
  interrupted_ = interrupted_ || interrupted;
  killpg(pid_, SIGTERM);
  stop_mono_ = monotonic_time();
}

bool Child::poll() {
  if (reaped_) return true;
  rusage ru{};
  int status = 0;
  const pid_t r = wait4(pid_, &status, WNOHANG, &ru);
  if (r == pid_) {
    reaped_ = true;
    status_ = status;
    end_unix_ = unix_time();
    wall_s_ = monotonic_time() - start_mono_;
    cpu_user_s_ = ru.ru_utime.tv_sec + 1e-6 * ru.ru_utime.tv_usec;
    cpu_sys_s_ = ru.ru_stime.tv_sec + 1e-6 * ru.ru_stime.tv_usec;
    rss_kb_ = ru.ru_maxrss; // Linux: kilobytes
    killpg(pid_, SIGKILL);  // grandchildren the solver may have left
    return true;
  }
  const double now = monotonic_time();
  if (timeout_s_ > 0 && !timed_out_ && now - start_mono_ > timeout_s_) {
    timed_out_ = true;
    stop(false);
  }
  if (stop_mono_ >= 0 && now - stop_mono_ > kKillGrace_s) killpg(pid_, SIGKILL);
  return false;
}

ChildOutcome Child::outcome(const std::filesystem::path& dir) const {
  ChildOutcome o;
  o.host = host_name();
  o.start_unix = start_unix_;
  o.end_unix = end_unix_;
  o.wall_s = wall_s_;
  o.cpu_user_s = cpu_user_s_;
  o.cpu_sys_s = cpu_sys_s_;
  o.peak_rss_kb = rss_kb_;
  o.timed_out = timed_out_;
  o.interrupted = interrupted_;
  if (WIFEXITED(status_)) o.exit_code = WEXITSTATUS(status_);
  if (WIFSIGNALED(status_)) o.signal = WTERMSIG(status_);
  o.log_tail = file_tail(log_, 20);
  o.error = log_error_line(log_);
  const auto result = dir / "result.json";
  if (o.exit_code == 0 && std::filesystem::exists(result)) {
    std::ifstream in(result);
    std::stringstream ss;
    ss << in.rdbuf();
    if (nlohmann::json::accept(ss.str())) o.result_json = ss.str();
    else o.error = "result.json is not valid JSON";
  }
  return o;
}

nlohmann::json ChildOutcome::to_json() const {
  return {{"case_id", case_id},       {"exit_code", exit_code},   {"signal", signal},
          {"timed_out", timed_out},   {"interrupted", interrupted}, {"start_unix", start_unix},
          {"end_unix", end_unix},     {"wall_s", wall_s},         {"cpu_user_s", cpu_user_s},
          {"cpu_sys_s", cpu_sys_s},   {"peak_rss_kb", peak_rss_kb}, {"host", host},
          {"rank", rank},             {"error", error},           {"log_tail", log_tail},
          {"result_json", result_json ? nlohmann::json(*result_json) : nlohmann::json(nullptr)}};
}

ChildOutcome ChildOutcome::from_json(const nlohmann::json& j) {
  ChildOutcome o;
  o.case_id = j.at("case_id");
  o.exit_code = j.at("exit_code");
  o.signal = j.at("signal");
  o.timed_out = j.at("timed_out");
  o.interrupted = j.at("interrupted");
  o.start_unix = j.at("start_unix");
  o.end_unix = j.at("end_unix");
  o.wall_s = j.at("wall_s");
  o.cpu_user_s = j.at("cpu_user_s");
  o.cpu_sys_s = j.at("cpu_sys_s");
  o.peak_rss_kb = j.at("peak_rss_kb");
  o.host = j.at("host");
  o.rank = j.at("rank");
  o.error = j.at("error");
  o.log_tail = j.at("log_tail");
  if (j.at("result_json").is_string()) o.result_json = j.at("result_json").get<std::string>();
  return o;
}

std::string file_tail(const std::filesystem::path& path, int n) {
  std::ifstream in(path);
  std::deque<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    lines.push_back(line);
    if (static_cast<int>(lines.size()) > n) lines.pop_front();
  }
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

std::string log_error_line(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line, found;
  while (std::getline(in, line))
    if (line.rfind("error:", 0) == 0) found = line;
  return found;
}

} // namespace rubble::sweep
