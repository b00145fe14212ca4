// (being written)
#include "cli/commands.hpp"

namespace rubble::cli {
void register_sweep_commands(CLI::App&) {}
} // namespace rubble::cli
