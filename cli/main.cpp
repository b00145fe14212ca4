// `rubble`: one program, one subcommand per job. Each part of the project registers its own subcommands.
#include "cli/commands.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/core/version.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

std::string version_text() {
  return fmt::format("rubble {} ({}, physics version {}, SIMD target {})", rubble::release_version(),
                     rubble::code_version(), rubble::kPhysicsVersion, rubble::simd::target_name());
}

// CLI11's messages may quote the offending argument whole; a bounded prefix is enough to find it.
std::string message_bounded(std::string text) {
  constexpr std::size_t kMax = 200;
  if (text.size() > kMax) text = fmt::format("{}... ({} bytes)", text.substr(0, kMax - 20), text.size());
  return text;
}

} // namespace

int main(int argc, char** argv) {
  // A file size limit makes writes fail (EFBIG, an OutputFull: exit 4) instead of killing the process.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    rubble::simd::target_from_environment(); // RUBBLE_SIMD=AVX2 etc. (docs/performance.md)
  } catch (const std::invalid_argument& e) {
    std::cerr << "rubble: RUBBLE_SIMD: " << e.what() << "\n";
    return 2;
  }
  CLI::App app{"rubble: rubble-pile collision campaigns (soft-sphere DEM + self-gravity)"};
  app.require_subcommand(1);
  app.set_version_flag("-V,--version", version_text(),
                       "Print the version, physics version and SIMD target, then exit");
  rubble::cli::register_solver_commands(app);
  rubble::cli::register_sweep_commands(app);
  rubble::cli::register_analysis_commands(app);
  rubble::cli::register_show_commands(app);
  // CLI11 answers `rubble frob` with "A subcommand is required", which hides the typo: name it instead. At
  // the top level every word that is not an option must be a command (there are no positional arguments).
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    const CLI::App& top = app;
    for (const CLI::App* sub : top.get_subcommands([](const CLI::App*) { return true; }))
      names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      std::cerr << fmt::format("error: unknown command '{}' (commands: {})\n", message_bounded(argv[1]),
                               fmt::join(names, ", "));
      return 2;
    }
  }
  // CLI11 reads `--opt=` (an empty attached value) as `--opt` and takes the next argument as its value, so
  // `--db= --dry-run` ran the campaign into a database named --dry-run: pass it on as `--opt ''` instead.
  std::vector<std::string> args(argv + 1, argv + argc);
  for (std::size_t i = 0; i < args.size() && args[i] != "--"; ++i)
    if (args[i].size() > 3 && args[i].starts_with("--") && args[i].back() == '=' &&
        args[i].find('=') == args[i].size() - 1) {
      args[i].pop_back();
      args.insert(args.begin() + static_cast<std::ptrdiff_t>(i) + 1, std::string());
      ++i;
    }
  std::reverse(args.begin(), args.end()); // CLI11's vector form takes the arguments last first
  try {
    app.parse(args);
  } catch (const CLI::Success& e) { // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // Bad command line = bad input: exit 2 like every other input error (docs/result.md), not CLI11's codes.
    std::cerr << "error: " << message_bounded(e.what()) << "\n(rubble --help lists the commands; rubble "
              << "COMMAND --help their options)\n";
    return 2;
  }
  const int rc = rubble::cli::exit_code();
  if (rc != 0) {
    // A failed run may leave an HDF5 file whose close failed (a full disk); HDF5's atexit clean-up, installed
    // when its library was first used (static initialisers, before main), would crash on it. Everything else
    // is closed by its owner: leave without the atexit handlers.
    std::cout.flush();
    std::cerr.flush();
    std::_Exit(rc);
  }
  return 0;
}
