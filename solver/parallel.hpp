// Thread count for an O(N) kernel: below kParallelMinParticles a parallel region costs more than the work
// (and on a loaded machine far more), so small systems run on one thread.
#pragma once

#include <cstddef>
#include <omp.h>

namespace rubble {

constexpr std::size_t kParallelMinParticles = 1000;

inline int threads_for(std::size_t n) {
  return n < kParallelMinParticles ? 1 : omp_get_max_threads();
}

} // namespace rubble
