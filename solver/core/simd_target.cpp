#include "solver/core/simd_target.hpp"

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <hwy/highway.h>
#include <hwy/targets.h>
#include <stdexcept>

namespace rubble::simd {
namespace {

// Mirrors Highway's dynamic dispatch: the best target both supported by the CPU (or the forced mask) and
// compiled in. Highway's HWY_TARGETS is the same set the kernels are compiled for (solver/CMakeLists.txt).
std::int64_t target_best() {
  const std::int64_t usable = hwy::SupportedTargets() & HWY_TARGETS;
  return usable & -usable; // lowest bit = best target in Highway's numbering
}

// The cached cpu_level(), -1 until computed (and after target_force).
std::atomic<int> cpu_level_cached{-1};

CpuLevel cpu_level_compute() {
#if RUBBLE_CPU_LEVELS
  // Highway numbers targets best first (lower bit = better): AVX3 and its successors are AVX-512, AVX2 the
  // level below. __builtin_cpu_supports checks the rest of each level's features (BMI, MOVBE, CD, ...).
  const std::int64_t best = target_best();
  __builtin_cpu_init();
  if (best <= HWY_AVX3 && __builtin_cpu_supports("x86-64-v4")) return CpuLevel::V4;
  if (best <= HWY_AVX2 && __builtin_cpu_supports("x86-64-v3")) return CpuLevel::V3;
#endif
  return CpuLevel::Baseline;
}

} // namespace

CpuLevel cpu_level() {
  int level = cpu_level_cached.load(std::memory_order_relaxed);
  if (level < 0) {
    level = static_cast<int>(cpu_level_compute());
    cpu_level_cached.store(level, std::memory_order_relaxed);
  }
  return static_cast<CpuLevel>(level);
}

std::string cpu_level_name(CpuLevel level) {
  switch (level) {
  case CpuLevel::V4:
    return "x86-64-v4";
  case CpuLevel::V3:
    return "x86-64-v3";
  case CpuLevel::Baseline:
    break;
  }
  return "baseline";
}

std::string target_name() {
  return hwy::TargetName(target_best());
}

std::vector<std::string> targets_available() {
  std::vector<std::string> names;
  for (const std::int64_t t : hwy::SupportedAndGeneratedTargets()) names.emplace_back(hwy::TargetName(t));
  return names;
}

void target_force(const std::string& name) {
  cpu_level_cached.store(-1, std::memory_order_relaxed);
  hwy::SetSupportedTargetsForTest(
      0); // back to the CPU's targets, so that one forced target can follow another
  if (name.empty()) return;
  for (const std::int64_t t : hwy::SupportedAndGeneratedTargets()) {
    if (name == hwy::TargetName(t)) {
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
