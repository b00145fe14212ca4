// The gravity pair kernels in mixed precision with run-time SIMD dispatch (solver/core/simd_target.hpp).
//
// Sinks sit in the SIMD lanes and sources are broadcast one at a time ("i-parallel"), so each lane's sum is
// a plain running sum over the sources in their given order: reproducible for a given target. Pair terms are
// evaluated in float from coordinates relative to a nearby origin chosen by the caller (the direct sum's box
// centre or a tree group's centre), so the differences x_j - x_i lose nothing to large absolute coordinates;
// each lane sums kChunk sources in float, then adds that partial sum to a double accumulator. 1/r is the
// hardware reciprocal square root plus one Newton step (~1e-7 relative). The force error this gives against
// a double sum is ~1e-6 relative (tests/solver/test_gravity_simd.cpp); the spline softening
// (gravity_kernel.hpp) is evaluated for the few pairs closer than h, and pairs at r >= h are exactly
// Newtonian.
#pragma once

#include <cstddef>

namespace rubble::gravity::simd {

// Sink arrays must be readable (not necessarily meaningful) up to the next multiple of kSinkPad.
constexpr std::size_t kSinkPad = 16;

struct Sinks {
  const float *x, *y, *z;     // padded to a multiple of kSinkPad
  std::size_t n;              // real sinks
  double *ax, *ay, *az, *phi; // n entries each, added to (G applied by the caller)
};

struct Sources {
  const float *x, *y, *z, *m;
  std::size_t n;
};

// Monopole + traceless quadrupole (xx, xy, xz, yy, yz, zz) cells about their centres of mass.
struct Cells {
  const float *x, *y, *z, *m, *q0, *q1, *q2, *q3, *q4, *q5;
  std::size_t n;
};

// Particle sources, spline-softened with length h (h = 0: unsoftened). A source at the sink's own position
// (r = 0) is taken to be the sink itself and adds nothing, so sinks may be among the sources.
void near_field(const Sinks& sinks, const Sources& sources, float h);

// Far-field cells (multipole expansion, Newtonian).
void far_field(const Sinks& sinks, const Cells& cells, bool quadrupole);

} // namespace rubble::gravity::simd
