#include "sweep/run_control.hpp"

#include "solver/core/stop_signals.hpp"

#include <atomic>
#include <csignal>

namespace rubble::sweep {
namespace {
volatile std::sig_atomic_t g_interrupted = 0;
void on_signal(int) {
  g_interrupted = 1;
}
} // namespace

void run_control_install() {
  stop_signals_handle(on_signal);
}

bool run_control_interrupted() {
  return g_interrupted != 0;
}

} // namespace rubble::sweep
