// Compiles the file named by RUBBLE_CPU_LEVEL_BODY once per CPU level, into namespaces cpu_v4 (x86-64-v4,
// AVX-512), cpu_v3 (x86-64-v3, AVX2 + FMA) and cpu_base (the build's own flags) of the including namespace;
// RUBBLE_CPU_DISPATCH (solver/core/simd_target.hpp) calls the one for simd::cpu_level(). No include guard:
// include it once per body, after every header the body needs (headers included inside a target region would
// be compiled for that target, and their inline functions could then be linked into baseline code).
//
// The body is plain C++ that g++ vectorises; `#pragma GCC target` compiles every function it defines
// (templates and lambdas included) for the level, as g++'s target_clones did before (which tests could not
// force).
#ifndef RUBBLE_CPU_LEVEL_BODY
#error "define RUBBLE_CPU_LEVEL_BODY (the file to compile per CPU level) before including cpu_levels.hpp"
#endif

#if RUBBLE_CPU_LEVELS
#pragma GCC push_options
#pragma GCC target("arch=x86-64-v4")
namespace cpu_v4 {
#include RUBBLE_CPU_LEVEL_BODY
} // namespace cpu_v4
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("arch=x86-64-v3")
namespace cpu_v3 {
#include RUBBLE_CPU_LEVEL_BODY
} // namespace cpu_v3
#pragma GCC pop_options

namespace cpu_base {
#include RUBBLE_CPU_LEVEL_BODY
} // namespace cpu_base
#else
namespace cpu_base {
#include RUBBLE_CPU_LEVEL_BODY
} // namespace cpu_base
namespace cpu_v4 = cpu_base;
namespace cpu_v3 = cpu_base;
#endif

#undef RUBBLE_CPU_LEVEL_BODY
