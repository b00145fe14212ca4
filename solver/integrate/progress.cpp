#include "solver/integrate/progress.hpp"

#include <cstdio>
#include <fmt/format.h>
#include <unistd.h>

namespace rubble {

bool stderr_is_terminal() {
  return isatty(fileno(stderr)) == 1;
}

ProgressLine::ProgressLine(bool enabled, double t_end, double t_unit, const char* unit_name)
    : enabled_(enabled), t_end_(t_end), t_unit_(t_unit), unit_name_(unit_name),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

void ProgressLine::update(double t, std::int64_t steps) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_).count() < 0.5) return;
  last_ = now;
  const double wall = std::chrono::duration<double>(now - start_).count();
  const double rate = wall > 0 ? static_cast<double>(steps) / wall : 0.0;
  const double eta = t > 0 ? wall * (t_end_ - t) / t : 0.0;
  std::fprintf(stderr, "\r  t = %.3f / %.3f %s | %.3g steps/s | ETA %dm%02ds   ", t / t_unit_,
               t_end_ / t_unit_, unit_name_, rate, static_cast<int>(eta) / 60, static_cast<int>(eta) % 60);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressLine::finish() {
  if (enabled_ && drawn_) std::fprintf(stderr, "\n");
}

} // namespace rubble
