// The contact kernel's pair terms in SIMD lanes, one pair per lane (run-time dispatch like the gravity
// kernels: solver/core/simd_target.hpp), for the study's contact law: normal spring-dashpot, and the
// tangential spring with history and Coulomb cap when asked (no rolling or twisting: those scenes take the
// scalar rows of contacts_rows.inc).
//
// The pairs of a stretch of the list are computed side by side, in double, with the branches of the scalar
// rows (separated, slipping, history to rotate) turned into lane selects; each pair's force and torques go
// to per-pair scratch, which the caller then adds to the particles in list order, as the scalar rows do.
// The formulas are those of contacts.hpp.
#pragma once

#include <cstddef>
#include <cstdint>

namespace rubble::contact_simd {

struct ParticleView {
  const double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz, *radius, *mass;
};

struct PairConstants {
  double k_n, C_n, k_t, inv_k_t, C_t, mu_s, mu_ref, dt, half_k_t;
  double uniform_dscale; // the damping scale of every pair when all masses are equal
};

// Per pair k: the force on j (minus on i), the torques on i and j, and the overlap s / min(r_i, r_j) (0 when
// separated).
struct PairForces {
  double *fx, *fy, *fz, *tix, *tiy, *tiz, *tjx, *tjy, *tjz, *overlap;
};

struct PairSums {
  double spring_energy = 0.0, dissipated = 0.0;
  std::int64_t n_contacts = 0;
};

// Pairs [0, n) with first particle row[k] and second partner[k]: writes out[k] and the new tangential
// history (hx, hy, hz, live: read and written in place; ignored without tangential friction), and adds
// the pairs' spring energy, dissipation and contact count to sums.
void pairs_compute(bool tangential, bool uniform_mass, const ParticleView& p, const PairConstants& c,
                   const std::int32_t* row, const std::int32_t* partner, double* hx, double* hy, double* hz,
                   std::uint8_t* live, std::size_t n, const PairForces& out, PairSums& sums);

} // namespace rubble::contact_simd
