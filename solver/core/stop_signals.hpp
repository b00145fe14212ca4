// The one place SIGINT and SIGTERM get a handler (the solve loop's checkpoint-and-stop, the sweep's
// drain-and-exit): sigaction, no flags, an empty mask.
#pragma once

#include <csignal>

namespace rubble {

inline void stop_signals_handle(void (*handler)(int)) {
  struct sigaction sa {};
  sa.sa_handler = handler;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

} // namespace rubble
