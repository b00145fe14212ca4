#include "solver/simulation.hpp"

#include "solver/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace rubble {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

} // namespace

Simulation::Simulation(Particles particles, SimulationConfig config)
    : p_(std::move(particles)), cfg_(std::move(config)) {
  const std::size_t n = p_.size();
  if (!(cfg_.dt > 0.0)) throw SolverError("simulation: time step must be positive");
  if (cfg_.gravity_every < 1) throw SolverError("simulation: gravity_every must be >= 1");
  double r_max = 0.0;
  for (double r : p_.radius) r_max = std::max(r_max, r);
  if (cfg_.skin <= 0.0) cfg_.skin = 0.2 * r_max;
  if (cfg_.gravity.softening <= 0.0) cfg_.gravity.softening = 2.0 * r_max;

  effects_ = contact_effects_for(cfg_.material, p_.mass);
  kernel_ = contacts_kernel_select(effects_);
  nl_.skin = cfg_.skin;
  nl_.keep_tangential = effects_.tangential;
  nl_.keep_rolling = effects_.rolling;
  nl_.keep_twisting = effects_.twisting;

  inv_mass_.resize(n);
  inv_inertia_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    inv_mass_[i] = 1.0 / p_.mass[i];
    inv_inertia_[i] = 1.0 / (0.4 * p_.mass[i] * p_.radius[i] * p_.radius[i]);
  }
  acc_grav_.resize(n);
  vel_pred_ = p_.vel;
  spin_pred_ = p_.spin;
  const auto t0 = Clock::now();
  neighbours_build(nl_, p_);
  times_.neighbours += seconds_since(t0);
  contacts_evaluate();
  gravity_evaluate();
}

void Simulation::contacts_evaluate() {
  const auto t0 = Clock::now();
  last_totals_ = kernel_(p_, vel_pred_, spin_pred_, nl_, cfg_.material, cfg_.dt, ws_, force_, torque_);
  dissipated_ += last_totals_.dissipated;
  times_.contacts += seconds_since(t0);
  if (last_totals_.max_overlap > max_overlap_) {
    max_overlap_ = last_totals_.max_overlap;
    max_overlap_step_ = step_;
  }
}

void Simulation::gravity_evaluate() {
  if (!cfg_.gravity_on) {
    potential_ = 0.0;
    return;
  }
  const auto t0 = Clock::now();
  potential_ = gravity::compute(p_.pos, p_.mass, cfg_.gravity, acc_grav_);
  times_.gravity += seconds_since(t0);
}

void Simulation::kick_contacts(double h) {
  const std::size_t n = p_.size();
  const bool spins = effects_.tangential || effects_.rolling;
#pragma omp parallel for schedule(static) num_threads(threads_for(n))
  for (std::size_t i = 0; i < n; ++i) {
    const double a = h * inv_mass_[i];
    p_.vel.x[i] += a * force_.x[i];
    p_.vel.y[i] += a * force_.y[i];
    p_.vel.z[i] += a * force_.z[i];
    if (spins) {
      const double b = h * inv_inertia_[i];
      p_.spin.x[i] += b * torque_.x[i];
      p_.spin.y[i] += b * torque_.y[i];
      p_.spin.z[i] += b * torque_.z[i];
    }
  }
}

void Simulation::kick_gravity(double h) {
  if (!cfg_.gravity_on) return;
  const std::size_t n = p_.size();
#pragma omp parallel for schedule(static) num_threads(threads_for(n))
  for (std::size_t i = 0; i < n; ++i) {
    p_.vel.x[i] += h * acc_grav_.x[i];
    p_.vel.y[i] += h * acc_grav_.y[i];
    p_.vel.z[i] += h * acc_grav_.z[i];
  }
}

// Drift by h, then predict the velocities at the new time from the half-step ones and the last contact force
// (v + F/m h/2): dashpots and friction then see velocities accurate to second order, not half a step late.
void Simulation::drift_and_predict(double h) {
  const std::size_t n = p_.size();
  const bool spins = effects_.tangential || effects_.rolling;
#pragma omp parallel for schedule(static) num_threads(threads_for(n))
  for (std::size_t i = 0; i < n; ++i) {
    p_.pos.x[i] += h * p_.vel.x[i];
    p_.pos.y[i] += h * p_.vel.y[i];
    p_.pos.z[i] += h * p_.vel.z[i];
    const double a = 0.5 * h * inv_mass_[i];
    vel_pred_.x[i] = p_.vel.x[i] + a * force_.x[i];
    vel_pred_.y[i] = p_.vel.y[i] + a * force_.y[i];
    vel_pred_.z[i] = p_.vel.z[i] + a * force_.z[i];
    if (spins) {
      const double b = 0.5 * h * inv_inertia_[i];
      spin_pred_.x[i] = p_.spin.x[i] + b * torque_.x[i];
      spin_pred_.y[i] = p_.spin.y[i] + b * torque_.y[i];
      spin_pred_.z[i] = p_.spin.z[i] + b * torque_.z[i];
    }
  }
}

void Simulation::overlap_check() {
  if (last_totals_.max_overlap > cfg_.overlap_fail) {
    throw SolverError(fmt::format(
        "overlap of {:.1f}% of the particle radius between particles {} and {} at step {} (t = {:.6g} s) "
        "exceeds the {:.0f}% limit: the contacts are too soft for this impact. Raise v_max_mps (stiffer k_n) "
        "or lower x_max_frac, and keep steps_per_contact >= 20.",
        100.0 * last_totals_.max_overlap, last_totals_.max_i, last_totals_.max_j, step_, time_,
        100.0 * cfg_.overlap_fail));
  }
  if (!warned_overlap_ && last_totals_.max_overlap > cfg_.overlap_warn) {
    warned_overlap_ = true;
    warnings_.push_back(fmt::format("overlap of {:.1f}% of r (particles {} and {}) at step {} (t = {:.6g} s) "
                                    "exceeds the {:.0f}% warning level",
                                    100.0 * last_totals_.max_overlap, last_totals_.max_i, last_totals_.max_j,
                                    step_, time_, 100.0 * cfg_.overlap_warn));
  }
}

// Called after the drift, before contacts spread a bad value to neighbours: the particle named is the one
// that went bad first. Any non-finite state shows in the sum of everything; only then look for where.
void Simulation::finite_check() {
  const std::size_t n = p_.size();
  double sum = 0.0;
#pragma omp parallel for reduction(+ : sum) schedule(static) num_threads(threads_for(n))
  for (std::size_t i = 0; i < n; ++i)
    sum += p_.pos.x[i] + p_.pos.y[i] + p_.pos.z[i] + p_.vel.x[i] + p_.vel.y[i] + p_.vel.z[i] + p_.spin.x[i] +
           p_.spin.y[i] + p_.spin.z[i];
  if (!std::isfinite(sum)) {
    for (std::size_t i = 0; i < n; ++i) {
      const double v[9] = {p_.pos.x[i], p_.pos.y[i],  p_.pos.z[i],  p_.vel.x[i], p_.vel.y[i],
                           p_.vel.z[i], p_.spin.x[i], p_.spin.y[i], p_.spin.z[i]};
      for (double x : v)
        if (!std::isfinite(x))
          throw SolverError(fmt::format("non-finite state of particle {} at step {} (t = {:.6g} s): position "
                                        "({}, {}, {}), velocity ({}, {}, {})",
                                        i, step_, time_, v[0], v[1], v[2], v[3], v[4], v[5]));
    }
    throw SolverError(fmt::format("non-finite state sum at step {} (t = {:.6g} s)", step_, time_));
  }
}

void Simulation::block_advance() {
  const double dt = cfg_.dt;
  const int n = cfg_.gravity_every;
  auto t0 = Clock::now();
  kick_gravity(0.5 * n * dt);
  times_.integrate += seconds_since(t0);
  for (int k = 0; k < n; ++k) {
    t0 = Clock::now();
    kick_contacts(0.5 * dt);
    drift_and_predict(dt);
    times_.integrate += seconds_since(t0);
    finite_check();
    t0 = Clock::now();
    if (neighbours_stale(nl_, p_)) neighbours_build(nl_, p_);
    times_.neighbours += seconds_since(t0);
    ++step_;
    time_ += dt;
    contacts_evaluate();
    t0 = Clock::now();
    kick_contacts(0.5 * dt);
    times_.integrate += seconds_since(t0);
    overlap_check();
  }
  gravity_evaluate();
  t0 = Clock::now();
  kick_gravity(0.5 * n * dt);
  times_.integrate += seconds_since(t0);
}

EnergyLedger Simulation::ledger() const {
  EnergyLedger e;
  const std::size_t n = p_.size();
  double kin = 0.0, rot = 0.0;
#pragma omp parallel for reduction(+ : kin, rot) schedule(static) num_threads(threads_for(n))
  for (std::size_t i = 0; i < n; ++i) {
    const double m = p_.mass[i];
    kin += 0.5 * m * (p_.vel.x[i] * p_.vel.x[i] + p_.vel.y[i] * p_.vel.y[i] + p_.vel.z[i] * p_.vel.z[i]);
    rot += 0.5 * 0.4 * m * p_.radius[i] * p_.radius[i] *
           (p_.spin.x[i] * p_.spin.x[i] + p_.spin.y[i] * p_.spin.y[i] + p_.spin.z[i] * p_.spin.z[i]);
  }
  e.kinetic = kin;
  e.rotational = rot;
  e.gravitational = potential_;
  e.spring = last_totals_.spring_energy;
  e.dissipated = dissipated_;
  return e;
}

Vec3 Simulation::angular_momentum() const {
  Vec3 l = Vec3::Zero();
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const double m = p_.mass[i];
    l += m * p_.pos.get(i).cross(p_.vel.get(i)) + 0.4 * m * p_.radius[i] * p_.radius[i] * p_.spin.get(i);
  }
  return l;
}

Vec3 Simulation::momentum() const {
  Vec3 q = Vec3::Zero();
  for (std::size_t i = 0; i < p_.size(); ++i) q += p_.mass[i] * p_.vel.get(i);
  return q;
}

} // namespace rubble
