#include "sweep/run_control.hpp"

#include <atomic>
#include <csignal>

namespace rubble::sweep {
namespace {
volatile std::sig_atomic_t g_interrupted = 0;
void on_signal(int) { g_interrupted = 1; }
} // namespace

void run_control_install() {
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool run_control_interrupted() { return g_interrupted != 0; }

} // namespace rubble::sweep
