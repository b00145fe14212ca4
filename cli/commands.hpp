// Subcommand registration: each part adds its own subcommands and sets the process exit code.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <functional>
#include <string>
#include <type_traits>

namespace rubble::cli {

void register_solver_commands(CLI::App& app);   // solve, build-pile, export (cli/solver_commands.cpp)
void register_sweep_commands(CLI::App& app);    // run, status, results, query (cli/sweep_commands.cpp)
void register_analysis_commands(CLI::App& app); // analyze, import          (cli/analysis_commands.cpp)
void register_show_commands(CLI::App& app);     // show, report             (cli/show_commands.cpp)

// Option checks every command shares: a number that is finite (CLI::Range lets NaN through) and a path that
// is not empty (`--out ""`).
inline const CLI::Validator finite_number{
    [](std::string& text) {
      double x = 0;
      try {
        x = std::stod(text);
      } catch (const std::exception&) {
        return std::string("expected a number, got '") + text.substr(0, 64) + "'";
      }
      return std::isfinite(x) ? std::string() : "must be a finite number, got " + text.substr(0, 64);
    },
    "FINITE"};
inline const CLI::Validator non_empty{
    [](std::string& text) { return text.empty() ? std::string("must not be empty") : std::string(); },
    "PATH"};

// Exit code set by the subcommand that ran (0 by default).
void set_exit_code(int code);
int exit_code();

// The exit codes of every command (docs/result.md "Exit codes"); a command may add its own above 3 (analyze's
// 3 is "figures missing", a stopped run 75 or 128 + signal).
inline constexpr int exit_failure = 1, exit_bad_input = 2, exit_unstable = 3;

// Runs a command body and returns its exit code: what it returns, or from what it throws, the one mapping for
// every command: RunStopped its own code, ConfigError 2 (bad input), SolverError 3 (an unstable run), any
// other exception 1 (I/O and environment, a full disk included); each with its message on stderr.
int exit_code_of(const std::function<int()>& body);

// exit_code_of for a command body returning an exit code, or nothing (then the code it set, or 0), into
// set_exit_code.
template <class F>
void command_run(F&& body) {
  set_exit_code(exit_code_of([&]() -> int {
    if constexpr (std::is_void_v<decltype(body())>) {
      body();
      return exit_code();
    } else {
      return body();
    }
  }));
}

} // namespace rubble::cli
