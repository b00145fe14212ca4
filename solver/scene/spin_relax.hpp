// Relax-while-spinning set-up (scene key spin_relax_tdyn, docs/scene.md). A pile settled without spin and
// then given rigid rotation is not in equilibrium at a fast spin: at P = 3 h it flattens and slows down
// during the run (docs/measurements.md, 4a), so the collision would meet a body that is still settling and
// spinning slower than asked. This integrates the target alone, spinning about +z, and every correction
// interval puts its rotation back to the requested rate, so that the collision meets a target settled at its
// spin.
#pragma once

#include "solver/core/particles.hpp"
#include "solver/integrate/simulation.hpp"

#include <cstdint>
#include <vector>

namespace rubble {

// Settling thresholds per correction interval (measured at N_t = 200, rounds of t_dyn / 2: a pile that holds
// its spin at P = 4 h changes c/a by 0.001 and its period by 0.05% in its last round; one beyond its limit at
// P = 3 h by 0.05 and 7%).
constexpr double kSettledShape = 0.01, kSettledPeriod = 0.01;

// The target's rotation and shape at the end of one correction interval, before the correction.
struct SpinRelaxRound {
  double t_s = 0.0;
  double period_h = 0.0; // 2 pi / |I^-1 L| of the body
  double c_over_a = 1.0, b_over_a = 1.0;
};

struct SpinRelaxReport {
  double t_relax_s = 0.0;
  SpinRelaxRound start;               // the rigidly spun-up pile
  std::vector<SpinRelaxRound> rounds; // one per correction interval
  int shed = 0;                       // particles beyond 1.5 R_bulk at the end: not counted in the body
  // The last round changed c/a by less than kSettledShape and the period by less than kSettledPeriod: the
  // body is near an equilibrium at this spin. Not settled: beyond the pile's spin limit, it keeps spreading
  // each time its spin is restored (docs/measurements.md, 4c).
  bool settled = false;

  // The state the last round started from: the round before it, or the rigid start when there is one round.
  const SpinRelaxRound& before_last() const { return rounds.size() > 1 ? rounds[rounds.size() - 2] : start; }
  std::int64_t steps = 0;
  double seconds = 0.0; // wall time
};

// target: a pile at rest with its centre of mass at the origin (Pile::particles). On return it carries the
// relaxed positions, velocities and spins, centre of mass at the origin and at rest, body rotating at omega
// (rad/s) about +z. The body is every particle within 1.5 bulk_radius of the centre of mass; its rotation
// I^-1 L is restored to (0, 0, omega) every round_s of simulated time (the last round ends at t_relax_s) by a
// rigid-rotation change of its particles' velocities and spins. cfg: the run's material, step and gravity.
SpinRelaxReport target_spin_relax(Particles& target, double omega, double bulk_radius, double t_relax_s,
                                  double round_s, SimulationConfig cfg);

} // namespace rubble
