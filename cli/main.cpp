// `rubble`: one program, one subcommand per job. Each part of the project registers its own subcommands.
#include "cli/commands.hpp"
#include "solver/simd_target.hpp"

#include <CLI/CLI.hpp>
#include <iostream>
#include <stdexcept>

int main(int argc, char** argv) {
  try {
    rubble::simd::target_from_environment(); // RUBBLE_SIMD=AVX2 etc. (docs/performance.md)
  } catch (const std::invalid_argument& e) {
    std::cerr << "rubble: RUBBLE_SIMD: " << e.what() << "\n";
    return 2;
  }
  CLI::App app{"rubble: rubble-pile collision campaigns (soft-sphere DEM + self-gravity)"};
  app.require_subcommand(1);
  rubble::cli::register_solver_commands(app);
  rubble::cli::register_sweep_commands(app);
  rubble::cli::register_analysis_commands(app);
  CLI11_PARSE(app, argc, argv);
  return rubble::cli::exit_code();
}
