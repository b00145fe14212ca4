// (being written)
#include "cli/commands.hpp"

namespace rubble::cli {
void register_analysis_commands(CLI::App&) {}
} // namespace rubble::cli
