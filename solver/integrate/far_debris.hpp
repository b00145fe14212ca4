// Far-flung debris pays nothing (docs/solver.md, "Retiring escaped debris"): a particle that has escaped for
// good is retired from the contact search and from the particle-particle gravity sum. A retired particle
// still moves, in the field of the active particles expanded about their centre of mass (monopole and
// quadrupole), and the active particles feel the reaction: a uniform acceleration plus the retired cloud's
// tidal field. Both come from one potential, so momentum and angular momentum stay exact and the energy of the
// modified system is conserved. Retired particles do not
// attract one another: once receding and unbound beyond the retirement distance, their mutual pull cannot
// bring them back into the outcome.
//
// Escaped for good, all at once, in several frames: that of the active particles (centre of mass X_a, mean
// velocity V_a) and that of every clump of two or more touching active particles with 1% of their mass or
// more (the remnants' cores, X_c, V_c; in a hit-and-run they move away from X_a, and a grain at rest beside
// one would look unbound from X_a). With the whole active mass M_a (an upper bound on any remnant's):
//   no contact force and |x - X_a| > distance; in every frame, receding, (x - X).(v - V) > 0, and unbound,
//   |v - V|^2 / 2 > G M_a / |x - X|.
// The test is two-body: the active mass is not a point, so the distance (a scene key, in target radii) is
// what keeps its error small; docs/performance.md measures what it changes in M_LR/M_tot.
#pragma once

#include "solver/contact/neighbours.hpp"
#include "solver/core/particles.hpp"
#include "solver/gravity/gravity.hpp"

#include <cstdint>
#include <vector>

namespace rubble {

struct RetireEvent {
  std::int64_t step = 0;
  double time = 0.0;      // s
  std::int32_t count = 0; // particles retired at this check
};

class FarDebris {
public:
  FarDebris() = default;
  // distance in m; 0 never retires anything.
  FarDebris(double distance, std::size_t n) : distance_(distance), retired_(n, 0) {}

  bool enabled() const { return distance_ > 0.0; }
  double distance() const { return distance_; }
  std::size_t retired_count() const { return retired_total_; }
  // One flag per particle, 1 = retired (empty when retirement is off).
  const std::vector<std::uint8_t>& retired() const { return retired_; }
  const std::vector<RetireEvent>& events() const { return events_; }

  // Retires the active particles that have escaped for good (the test above), with velocities `vel` and
  // contact forces `force` of the same instant; the clumps come from the pairs of `nl` that touch. Returns
  // how many it retired (an event is logged if any).
  std::size_t retire(const Particles& p, const Vec3Array& vel, const Vec3Array& force,
                     const NeighbourList& nl, std::int64_t step, double time);

  // Gravity with retired particles (see the top of this file): accelerations of every particle into acc and
  // the potential energy (J): the active pairs' sum plus each retired particle against the active monopole.
  // The active sum is computed by the method in opt (tree reused between calls).
  double gravity(const Particles& p, const gravity::Options& opt, gravity::Tree& tree, Vec3Array& acc);

  // Checkpoint restore: the flags and the event log of a saved run (sizes are checked by the caller).
  void restore(std::vector<std::uint8_t> retired, std::vector<RetireEvent> events);

private:
  double distance_ = 0.0;
  std::vector<std::uint8_t> retired_;
  std::size_t retired_total_ = 0;
  std::vector<RetireEvent> events_;
  // Compact copies of the active particles for the gravity sum, reused between calls.
  std::vector<std::int32_t> active_;
  Vec3Array pos_active_, acc_active_;
  std::vector<double> mass_active_;
};

} // namespace rubble
