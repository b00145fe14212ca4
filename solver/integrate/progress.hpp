// A live progress line on a terminal: simulated time / t_end, steps per second, ETA. Silent when stderr is
// not a terminal (logs of a sweep stay clean).
#pragma once

#include <chrono>
#include <cstdint>

namespace rubble {

class ProgressLine {
public:
  ProgressLine(bool enabled, double t_end, double t_unit, const char* unit_name);
  // Redraws at most twice a second.
  void update(double t, std::int64_t steps);
  void finish();

private:
  bool enabled_;
  double t_end_, t_unit_;
  const char* unit_name_;
  std::chrono::steady_clock::time_point start_, last_;
  bool drawn_ = false;
};

bool stderr_is_terminal();

} // namespace rubble
