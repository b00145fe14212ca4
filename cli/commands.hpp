// Subcommand registration: each part adds its own subcommands and sets the process exit code.
#pragma once

#include <CLI/CLI.hpp>

namespace rubble::cli {

void register_solver_commands(CLI::App& app);   // solve, build-pile        (cli/solver_commands.cpp)
void register_sweep_commands(CLI::App& app);    // run, status, results, query (cli/sweep_commands.cpp)
void register_analysis_commands(CLI::App& app); // analyze, import          (cli/analysis_commands.cpp)
void register_show_commands(CLI::App& app);     // show, report             (cli/show_commands.cpp)

// Exit code set by the subcommand that ran (0 by default).
void set_exit_code(int code);
int exit_code();

} // namespace rubble::cli
