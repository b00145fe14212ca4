#include "cli/commands.hpp"
#include "solver/integrate/run_loop.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/scene/scene_config.hpp"

#include <iostream>

namespace rubble::cli {
namespace {
int g_exit_code = 0;
}

void set_exit_code(int code) {
  g_exit_code = code;
}

int exit_code() {
  return g_exit_code;
}

int exit_code_of(const std::function<int()>& body) {
  try {
    return body();
  } catch (const RunStopped& e) {
    std::cerr << "stopped: " << e.what() << "\n";
    return e.exit_code;
  } catch (const ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return exit_bad_input;
  } catch (const SolverError& e) {
    std::cerr << "error: unstable run: " << e.what() << "\n";
    return exit_unstable;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return exit_failure;
  }
}

} // namespace rubble::cli
