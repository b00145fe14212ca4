// The SIMD instruction set the hot kernels run on, chosen at run time (Google Highway's dynamic dispatch):
// one portable binary uses AVX-512 where the CPU has it, AVX2 + FMA where not, and SSE4 / scalar code on
// anything older. Tests and benchmarks can force a compiled target to compare them.
#pragma once

#include <string>
#include <vector>

// The scalar-written hot loops (contact kernel, integrator passes) are compiled once per CPU level
// (solver/core/cpu_levels.hpp: x86-64-v4 = AVX-512, x86-64-v3 = AVX2 + FMA, and the baseline) and called
// through RUBBLE_CPU_DISPATCH with the level cpu_level() gives. Without it a portable build runs them as SSE2
// code (measured 1.2x slower contacts on an AVX2 EPYC than a -march=native build). The level follows the
// gravity kernels' Highway target, so RUBBLE_SIMD / target_force steer both: AVX3 -> x86-64-v4, AVX2 ->
// x86-64-v3, anything below -> the baseline. FMA contraction makes results differ in the last bits between
// levels, as the gravity kernels' results differ between targets.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define RUBBLE_CPU_LEVELS 1
#else
#define RUBBLE_CPU_LEVELS 0 // another compiler or architecture: the baseline version only
#endif

namespace rubble::simd {

// Name of the target the dispatched kernels use now, e.g. "AVX3" (AVX-512), "AVX2", "SSE4", "EMU128".
std::string target_name();

// Every target compiled into this binary that the CPU can run, best first.
std::vector<std::string> targets_available();

// Restrict dispatch to the named target (one of targets_available()); "" restores the CPU's best.
// Throws std::invalid_argument for a name not available. Not thread-safe: call between runs.
void target_force(const std::string& name);

// Applies $RUBBLE_SIMD (a target name, e.g. AVX2 to measure an AVX2-only machine on an AVX-512 one) if set;
// an unknown name is an std::invalid_argument naming the available ones.
void target_from_environment();

// The CPU level of the scalar hot loops (see RUBBLE_CPU_LEVELS): the best level at or below the dispatched
// Highway target that the CPU supports. Computed once, again after each target_force.
enum class CpuLevel { Baseline, V3, V4 };
CpuLevel cpu_level();

// Its name, as result.json records it: "x86-64-v4", "x86-64-v3" or "baseline".
std::string cpu_level_name(CpuLevel level);
inline std::string cpu_target_name() {
  return cpu_level_name(cpu_level());
}

} // namespace rubble::simd

// RUBBLE_CPU_DISPATCH(level, f<...>(args)) calls cpu_v4::f, cpu_v3::f or cpu_base::f (the versions
// solver/core/cpu_levels.hpp compiles) for the level; an expression, usable in return and ?: .
#define RUBBLE_CPU_DISPATCH(level, ...)                                                                      \
  ((level) == ::rubble::simd::CpuLevel::V4   ? cpu_v4::__VA_ARGS__                                           \
   : (level) == ::rubble::simd::CpuLevel::V3 ? cpu_v3::__VA_ARGS__                                           \
                                             : cpu_base::__VA_ARGS__)
