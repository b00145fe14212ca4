// Thread count for an O(N) kernel. A step has several parallel regions; below kParallelMinParticles their
// barriers cost more than the work they split (on a loaded 2-core machine, 3-10x more: measured with gdb
// samples sitting in libgomp), so small systems run on one thread and a campaign runs cases side by side.
#pragma once

#include <cstddef>
#include <omp.h>

namespace rubble {

constexpr std::size_t kParallelMinParticles = 4000;

inline int threads_for(std::size_t n) {
  return n < kParallelMinParticles ? 1 : omp_get_max_threads();
}

} // namespace rubble
