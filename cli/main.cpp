// `rubble`: one program, one subcommand per job. Each part of the project registers its own subcommands.
#include "cli/commands.hpp"

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  CLI::App app{"rubble: rubble-pile collision campaigns (soft-sphere DEM + self-gravity)"};
  app.require_subcommand(1);
  rubble::cli::register_solver_commands(app);
  rubble::cli::register_sweep_commands(app);
  rubble::cli::register_analysis_commands(app);
  CLI11_PARSE(app, argc, argv);
  return rubble::cli::exit_code();
}
