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
#include <cstdint>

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

// The tree walk's view of one internal node: its (up to) eight children side by side, so that one group is
// tested against all of them in a few vector operations. Unused lanes have open2 = -1 and no flags (far and
// nothing to record).
constexpr int kFanout = 8;
struct alignas(64) ChildBlock {
  double x[kFanout], y[kFanout], z[kFanout]; // centre of mass
  double open2[kFanout];       // accepted as a cell when the group's box is farther than this (squared)
  double reach2[kFanout];      // (bmax + h)^2: within it a particle of the child may be closer than h
  double leaf_count[kFanout];  // particles of a leaf child (0 otherwise): the spline-candidate statistic
  std::int32_t node[kFanout];  // the child's node index
  std::int32_t block[kFanout]; // the child's own block if it is an internal node
  std::uint8_t multipole_bits; // children taken as a multipole when far
  std::uint8_t leaf_bits;      // leaf children (taken as particles when not a multipole)
  std::uint8_t internal_bits;  // internal children (entered when near)
};

// Walk of one group (its particles inside the box [lo, hi]) from blocks[root]: far children with a multipole
// go to cells, leaves that are near (or have no multipole) to leaves, near internal children are entered.
// cells and leaves need room for every node plus kFanout, stack for every block plus kFanout.
struct WalkResult {
  std::int32_t ncell = 0, nleaf = 0;
  double spline_candidates = 0.0; // particles in leaves reaching within h of the box
};
WalkResult group_walk(const ChildBlock* blocks, std::int32_t root, const double lo[3], const double hi[3],
                      std::int32_t* cells, std::int32_t* leaves, std::int32_t* stack);

} // namespace rubble::gravity::simd
