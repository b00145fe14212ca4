// The SIMD instruction set the hot kernels run on, chosen at run time (Google Highway's dynamic dispatch):
// one portable binary uses AVX-512 where the CPU has it, AVX2 + FMA where not, and SSE4 / scalar code on
// anything older. Every hot loop goes through it: the gravity kernels (written in Highway's vector ops) and
// the contact kernel's and integrator's rows (plain C++ that g++ vectorises, compiled once per target by
// foreach_target). FMA contraction on the AVX2 and AVX-512 targets makes results differ in the last bits
// between targets. Tests and benchmarks can force a compiled target to compare them.
#pragma once

#include <string>
#include <vector>

namespace rubble::simd {

// Name of the target the dispatched kernels use now, e.g. "AVX3" (AVX-512), "AVX2", "SSE4", "EMU128".
std::string target_name();

// Every target compiled into this binary that the CPU can run, best first.
std::vector<std::string> targets_available();

// Every target compiled in that the CPU runs, as before any target_force (targets_available() is capped by
// one): what RUBBLE_SIMD may name.
std::vector<std::string> targets_of_cpu();

// Restrict dispatch to the named target (one of targets_of_cpu(), in any case); "" restores the CPU's best.
// Throws std::invalid_argument for a name not available. Not thread-safe: call between runs.
void target_force(const std::string& name);

// Applies $RUBBLE_SIMD (a target name, e.g. AVX2 to measure an AVX2-only machine on an AVX-512 one) if set;
// an unknown name is an std::invalid_argument naming the available ones.
void target_from_environment();

} // namespace rubble::simd
