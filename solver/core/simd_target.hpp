// The SIMD instruction set the hot kernels run on, chosen at run time (Google Highway's dynamic dispatch):
// one portable binary uses AVX-512 where the CPU has it, AVX2 + FMA where not, and SSE4 / scalar code on
// anything older. Tests and benchmarks can force a compiled target to compare them.
#pragma once

#include <string>
#include <vector>

// The scalar-written hot loops (contact kernel, integrator passes) are compiled three times by g++'s function
// multiversioning and picked by the CPU at load time: x86-64-v4 (AVX-512), v3 (AVX2 + FMA) and the baseline.
// Without it a portable build runs them as SSE2 code (measured 1.2x slower contacts on an AVX2 EPYC than a
// -march=native build). The pick follows the CPU, not RUBBLE_SIMD / target_force (those steer Highway's
// gravity kernels only). FMA contraction makes results differ in the last bits between these versions, as
// the gravity kernels' results differ between targets.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__AVX2__)
#define RUBBLE_CPU_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define RUBBLE_CPU_CLONES // a native build (or another compiler / architecture): one version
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

} // namespace rubble::simd
