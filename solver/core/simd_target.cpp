#include "solver/core/simd_target.hpp"

#include <cstdint>
#include <cstdlib>
#include <hwy/highway.h>
#include <hwy/targets.h>
#include <stdexcept>
#include <strings.h>

namespace rubble::simd {
namespace {

// Mirrors Highway's dynamic dispatch: the best target both supported by the CPU (or the forced mask) and
// compiled in. Highway's HWY_TARGETS is the same set the kernels are compiled for (solver/CMakeLists.txt).
std::int64_t target_best() {
  const std::int64_t usable = hwy::SupportedTargets() & HWY_TARGETS;
  return usable & -usable; // lowest bit = best target in Highway's numbering
}

// The CPU's targets as they were before any target was forced (targets_available() is capped by a force).
std::vector<std::string>& cpu_targets_seen() {
  static std::vector<std::string> seen;
  return seen;
}

} // namespace

std::string target_name() {
  return hwy::TargetName(target_best());
}

std::vector<std::string> targets_available() {
  std::vector<std::string> names;
  for (const std::int64_t t : hwy::SupportedAndGeneratedTargets()) names.emplace_back(hwy::TargetName(t));
  return names;
}

std::vector<std::string> targets_of_cpu() {
  return cpu_targets_seen().empty() ? targets_available() : cpu_targets_seen();
}

void target_force(const std::string& name) {
  hwy::SetSupportedTargetsForTest(
      0); // back to the CPU's targets, so that one forced target can follow another
  if (cpu_targets_seen().empty()) cpu_targets_seen() = targets_available();
  if (name.empty()) return;
  for (const std::int64_t t : hwy::SupportedAndGeneratedTargets()) {
    if (strcasecmp(name.c_str(), hwy::TargetName(t)) == 0) { // avx2 is AVX2
      hwy::SetSupportedTargetsForTest(t);
      return;
    }
  }
  std::string available;
  for (const std::string& t : targets_available()) available += (available.empty() ? "" : ", ") + t;
  throw std::invalid_argument("simd: target '" + name +
                              "' is not compiled in or not supported by this CPU (" + available + ")");
}

void target_from_environment() {
  if (const char* name = std::getenv("RUBBLE_SIMD"); name != nullptr && *name != '\0') target_force(name);
}

} // namespace rubble::simd
