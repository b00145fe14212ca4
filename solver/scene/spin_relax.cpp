#include "solver/scene/spin_relax.hpp"

#include "solver/outcome/outcome_shape.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace rubble {
namespace {

// Mass-weighted means of positions and velocities.
std::pair<Vec3, Vec3> centre_of_mass(const Particles& p) {
  double M = 0.0;
  Vec3 MX = Vec3::Zero(), MV = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    M += p.mass[i];
    MX += p.mass[i] * p.pos.get(i);
    MV += p.mass[i] * p.vel.get(i);
  }
  return {MX / M, MV / M};
}

// Body membership: particles within 1.5 bulk radii of the centre of mass of all. A grain shed near break-up
// carries angular momentum away; counting it would make the correction spin the body up.
std::vector<std::uint8_t> body_members(const Particles& p, double bulk_radius) {
  const Vec3 X = centre_of_mass(p).first;
  const double r2 = 2.25 * bulk_radius * bulk_radius;
  std::vector<std::uint8_t> member(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) member[i] = (p.pos.get(i) - X).squaredNorm() < r2;
  return member;
}

SpinRelaxRound round_measure(const Particles& p, const std::vector<std::uint8_t>& member, double t) {
  const RemnantRotation rot = remnant_rotation(p, member);
  return {t, rot.spin_period_h, rot.c_over_a, rot.b_over_a};
}

// Adds the rigid rotation (0, 0, omega) - I^-1 L about the body's centre of mass to its particles.
void rotation_restore(Particles& p, const std::vector<std::uint8_t>& member, double omega) {
  const RemnantRotation rot = remnant_rotation(p, member);
  const Vec3 dw = Vec3(0.0, 0.0, omega) - rot.omega;
  double M = 0.0;
  Vec3 MX = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i)
    if (member[i]) {
      M += p.mass[i];
      MX += p.mass[i] * p.pos.get(i);
    }
  const Vec3 X = MX / M;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!member[i]) continue;
    p.vel.set(i, p.vel.get(i) + dw.cross(p.pos.get(i) - X));
    p.spin.set(i, p.spin.get(i) + dw);
  }
}

// Centre of mass to the origin and at rest (the scene places the target by its centre of mass).
void centre(Particles& p) {
  const auto [X, V] = centre_of_mass(p);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.pos.set(i, p.pos.get(i) - X);
    p.vel.set(i, p.vel.get(i) - V);
  }
}

} // namespace

SpinRelaxReport target_spin_relax(Particles& target, double omega, double bulk_radius, double t_relax_s,
                                  double round_s, SimulationConfig cfg) {
  if (!(t_relax_s > 0.0) || !(round_s > 0.0) || !(bulk_radius > 0.0))
    throw std::invalid_argument("target_spin_relax: t_relax_s, round_s and bulk_radius must be > 0");
  const auto t0 = std::chrono::steady_clock::now();
  SpinRelaxReport report;
  report.t_relax_s = t_relax_s;
  // Rigid rotation at t = 0, as scene_assemble would give the unrelaxed target.
  const Vec3 w(0.0, 0.0, omega);
  for (std::size_t i = 0; i < target.size(); ++i) {
    target.vel.set(i, w.cross(target.pos.get(i)));
    target.spin.set(i, w);
  }
  report.start = round_measure(target, body_members(target, bulk_radius), 0.0);

  cfg.retire_beyond = 0.0; // the target alone: nothing to retire
  Simulation sim(target, cfg);
  // Round k ends at k round_s, the last at t_relax_s (counted, not summed: a sum of round_s could fall an ulp
  // short of t_relax_s and add an empty round).
  const auto rounds = static_cast<int>(std::ceil(t_relax_s / round_s * (1.0 - 1e-12)));
  for (int k = 1; k <= rounds; ++k) {
    const double t_stop = k == rounds ? t_relax_s : k * round_s;
    while (sim.time() < t_stop) sim.block_advance();
    Particles& p = sim.particles_mutable();
    const std::vector<std::uint8_t> member = body_members(p, bulk_radius);
    report.rounds.push_back(round_measure(p, member, sim.time()));
    rotation_restore(p, member, omega);
  }
  const SpinRelaxRound& last = report.rounds.back();
  report.settled = std::abs(last.c_over_a - report.before_last().c_over_a) < kSettledShape &&
                   std::abs(last.period_h / report.start.period_h - 1.0) < kSettledPeriod;
  report.steps = sim.step();
  target = sim.particles();
  centre(target);
  const std::vector<std::uint8_t> member = body_members(target, bulk_radius);
  for (const auto m : member) report.shed += m ? 0 : 1;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

} // namespace rubble
