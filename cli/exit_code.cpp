#include "cli/commands.hpp"
#include "solver/integrate/run_loop.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/scene/scene_config.hpp"

#include <iostream>
#include <new>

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
  } catch (const std::bad_alloc&) {
    // Before the catch-all: "std::bad_alloc" alone says nothing about what to change.
    std::cerr << "error: out of memory (a campaign's grid too large to list, or a scene's particles too many "
                 "for this machine or its ulimit -v): shrink the grid (rubble run --max-cases caps it) or "
                 "N_t, or free memory\n";
    return exit_failure;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return exit_failure;
  }
}

} // namespace rubble::cli
