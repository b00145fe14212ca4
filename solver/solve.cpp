#include "solver/solve.hpp"

#include "solver/atomic_file.hpp"
#include "solver/gravity.hpp"
#include "solver/hdf5_io.hpp"
#include "solver/material.hpp"
#include "solver/outcome.hpp"
#include "solver/pile_builder.hpp"
#include "solver/progress.hpp"
#include "solver/replica.hpp"
#include "solver/result_io.hpp"
#include "solver/scene_config.hpp"
#include "solver/scene_setup.hpp"
#include "solver/simd_target.hpp"
#include "solver/simulation.hpp"
#include "solver/version.hpp"

#include <chrono>
#include <cmath>
#include <deque>
#include <fmt/format.h>
#include <iostream>
#include <numbers>
#include <omp.h>

namespace rubble {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The run's time step and why (Spheral's habit: every limit names itself).
struct StepChoice {
  double k_n = 0, tau = 0, dt = 0;
  std::string limited_by;
};

StepChoice step_choose(const SceneParams& s, double m, double r) {
  StepChoice c;
  c.k_n = s.k_n ? *s.k_n : stiffness_from_speed(m, s.v_max_mps, s.x_max_frac * r);
  c.tau = contact_duration(c.k_n, 0.5 * m);
  if (s.dt_s) {
    c.dt = *s.dt_s;
    c.limited_by = "dt_s as given";
  } else {
    c.dt = c.tau / s.steps_per_contact;
    c.limited_by =
        fmt::format("contact duration tau / steps_per_contact = {:.4g} s / {}", c.tau, s.steps_per_contact);
  }
  if (c.dt > c.tau / 5.0)
    throw ConfigError(fmt::format(
        "time step {:.4g} s is above tau/5 = {:.4g} s (contact duration tau = pi sqrt(mu/k_n) = {:.4g} s for "
        "k_n = {:.4g} kg/s^2): a contact would span fewer than 5 steps and the spring would gain energy. Set "
        "dt_s <= {:.4g}, or steps_per_contact >= 5, or leave dt_s unset",
        c.dt, c.tau / 5.0, c.tau, c.k_n, c.tau / 5.0));
  return c;
}

// Scale for relative drifts: the sum of the magnitudes of the energy terms at the start.
double energy_scale(const EnergyLedger& e) {
  return e.kinetic + e.rotational + std::abs(e.gravitational) + e.spring;
}

// Scale for angular-momentum drift: sum of |m x x v| + I |w| (nonzero even when the total is zero).
double angmom_scale(const Particles& p) {
  double s = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    s += p.mass[i] * p.pos.get(i).cross(p.vel.get(i)).norm() +
         0.4 * p.mass[i] * p.radius[i] * p.radius[i] * p.spin.get(i).norm();
  return s;
}

nlohmann::json ledger_to_json(const EnergyLedger& e) {
  return {{"kinetic", e.kinetic}, {"rotational", e.rotational}, {"gravitational", e.gravitational},
          {"spring", e.spring},   {"dissipated", e.dissipated}, {"total", e.total()}};
}

} // namespace

ScenePiles scene_piles_obtain(const SceneParams& s, int threads) {
  const int n_t = s.N_t, n_p = scene_projectile_count(s);
  const double M_t = s.density_kgm3 * 4.0 / 3.0 * std::numbers::pi * std::pow(s.R_t_m, 3);
  const double m = M_t / n_t;
  const double r_guess = s.R_t_m * std::cbrt(s.packing_fraction / n_t);
  const auto cache = s.pile_cache.empty() ? pile_cache_default() : std::filesystem::path(s.pile_cache);
  ScenePiles piles;
  piles.target = pile_obtain({n_t, m, r_guess, s.R_t_m, s.seed, threads}, cache);
  piles.projectile =
      pile_obtain({n_p, m, piles.target.particles.radius[0], 0.0, s.seed + 1000003, threads}, cache);
  return piles;
}

nlohmann::json solve_run(const SceneParams& s, const SolveOptions& opt) {
  const auto t_start = Clock::now();
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  std::vector<std::string> warnings = scene_validate(s);
  // Fail before hours of simulation, not after: the output directory must exist and take a file.
  std::filesystem::create_directories(opt.out_dir);
  file_write_atomic(opt.out_dir / ".rubble-write-probe", "");
  std::filesystem::remove(opt.out_dir / ".rubble-write-probe");
  auto say = [&](const std::string& line) {
    if (opt.log) std::cerr << line << "\n";
  };

  auto t0 = Clock::now();
  ScenePiles piles = scene_piles_obtain(s, opt.threads);
  // A replica is the same pile in another orientation: statistically independent impact site and packing
  // seen by the projectile, no new collapse (docs/sweep.md, replicas).
  if (s.replica > 0) pile_rotate(piles.target, replica_rotation(s.seed, s.replica));
  const Pile& target = piles.target;
  const Pile& projectile = piles.projectile;
  const int n_t = s.N_t, n_p = scene_projectile_count(s);
  const double M_t = target.particles.total_mass(), m = target.particles.mass[0],
               r = target.particles.radius[0];
  const double t_pile = seconds_since(t0);
  say(fmt::format(
      "piles: target N={} R={:.1f} m phi={:.3f} ({}), projectile N={} R={:.1f} m ({}) in {:.1f} s", n_t,
      target.measure.bulk_radius, target.measure.packing_fraction, target.from_cache ? "cached" : "built",
      n_p, projectile.measure.bulk_radius, projectile.from_cache ? "cached" : "built", t_pile));

  const double R_t = target.measure.bulk_radius, R_p = projectile.measure.bulk_radius;
  const double M_p = projectile.particles.total_mass();
  const double omega_crit = std::sqrt(gravity::G * M_t / std::pow(R_t, 3));
  const double omega = std::isfinite(s.P_spin_h) ? 2.0 * std::numbers::pi / (s.P_spin_h * 3600.0) : 0.0;
  // A period below break-up is allowed; scene_validate has already warned about it.

  const StepChoice step = step_choose(s, m, r);
  const double t_dyn = 1.0 / std::sqrt(gravity::G * s.density_kgm3);
  const double t_end = s.t_end_tdyn * t_dyn;

  t0 = Clock::now();
  SceneState scene = scene_assemble(target, projectile, s.b, s.delta_deg, s.P_spin_h, s.v_imp_mps,
                                    s.start_distance_Rt * R_t);
  SimulationConfig cfg;
  cfg.material =
      material_make(step.k_n, s.kt_over_kn, s.eps_n, s.eps_t, s.mu_s, s.mu_r, s.mu_t, s.beta, m, r);
  cfg.dt = step.dt;
  const std::size_t n = scene.particles.size();
  const bool tree = s.gravity == GravityMethod::Tree ||
                    (s.gravity == GravityMethod::Auto && static_cast<int>(n) >= s.gravity_direct_below);
  cfg.gravity.method = tree ? gravity::Method::Tree : gravity::Method::Direct;
  cfg.gravity.theta = s.theta;
  cfg.gravity_every = s.gravity_every;
  cfg.skin = s.skin_frac * r;
  Simulation sim(std::move(scene.particles), cfg);
  const double t_setup = seconds_since(t0);

  std::vector<std::string> effects = sim.effects().names();
  if (omega > 0.0) effects.push_back("spin");
  effects.push_back(tree ? "gravity:tree" : "gravity:direct");
  if (s.gravity_every > 1) effects.push_back(fmt::format("gravity_every:{}", s.gravity_every));
  if (s.early_stop) effects.push_back("early_stop");
  say(fmt::format("scene: N={} ({}+{}), effects [{}], k_n={:.3g} kg/s^2, dt={:.4g} s ({}), t_end={:.4g} s "
                  "({} t_dyn), first contact at t={:.1f} s",
                  n, n_t, n_p, fmt::join(effects, ", "), step.k_n, step.dt, step.limited_by, t_end,
                  s.t_end_tdyn, scene.approach.time_to_contact));

  const EnergyLedger e0 = sim.ledger();
  const Vec3 L0 = sim.angular_momentum();
  const double e_scale = energy_scale(e0), l_scale = angmom_scale(sim.particles());

  std::unique_ptr<SnapshotWriter> snapshots;
  if (s.snapshot_every > 0) {
    snapshots = std::make_unique<SnapshotWriter>(opt.out_dir / "snapshots.h5");
    snapshots->append(0, 0.0, sim.particles());
  }

  // Early stop (docs/solver.md): from half a t_dyn after first contact, the outcome is computed every
  // early_stop_check_tdyn; the run stops once three successive M_LR/M_tot agree within early_stop_tol.
  std::deque<double> recent;
  double next_check = scene.approach.time_to_contact + 0.5 * t_dyn;
  std::string stop_reason = "t_end";
  double t_outcome = 0.0;
  ProgressLine progress(opt.progress, t_end, t_dyn, "t_dyn");
  std::int64_t last_snapshot = 0;
  while (sim.time() < t_end) {
    sim.block_advance();
    progress.update(sim.time(), sim.step());
    if (snapshots && sim.step() - last_snapshot >= s.snapshot_every) {
      snapshots->append(sim.step(), sim.time(), sim.particles());
      last_snapshot = sim.step();
    }
    if (s.early_stop && sim.time() >= next_check) {
      next_check += s.early_stop_check_tdyn * t_dyn;
      const auto tc = Clock::now();
      recent.push_back(outcome_compute(sim.particles(), scene.origins).M_LR_over_M_tot);
      t_outcome += seconds_since(tc);
      if (recent.size() > 3) recent.pop_front();
      if (recent.size() == 3 && std::abs(recent[0] - recent[1]) <= s.early_stop_tol &&
          std::abs(recent[1] - recent[2]) <= s.early_stop_tol &&
          std::abs(recent[0] - recent[2]) <= s.early_stop_tol) {
        stop_reason = "converged";
        break;
      }
    }
  }
  progress.finish();

  t0 = Clock::now();
  const Outcome outcome = outcome_compute(sim.particles(), scene.origins);
  t_outcome += seconds_since(t0);

  const EnergyLedger e1 = sim.ledger();
  const Vec3 L1 = sim.angular_momentum();
  for (const auto& w : sim.warnings()) warnings.push_back(w);
  const PhaseTimes& pt = sim.times();
  const double wall_run = pt.neighbours + pt.contacts + pt.gravity + pt.integrate;
  const double particle_steps = static_cast<double>(n) * static_cast<double>(sim.step());

  nlohmann::json result = {
      {"rubble_version", code_version()},
      {"physics_version", kPhysicsVersion},
      {"scene", scene_to_json(s)},
      {"seed", s.seed},
      {"replica", s.replica},
      {"effects", effects},
      {"bodies",
       {{"N_t", n_t},
        {"N_p", n_p},
        {"M_t_kg", M_t},
        {"M_p_kg", M_p},
        {"R_t_m", R_t},
        {"R_p_m", R_p},
        {"r_particle_m", r},
        {"m_particle_kg", m},
        {"density_t_kgm3", target.measure.bulk_density},
        {"packing_fraction_t", target.measure.packing_fraction},
        {"omega_crit_rad_s", omega_crit},
        {"omega_rad_s", omega},
        {"t_dyn_s", t_dyn},
        {"pile_key_t", target.key},
        {"pile_key_p", projectile.key}}},
      {"numerics",
       {{"k_n_kg_s2", step.k_n},
        {"k_t_kg_s2", cfg.material.k_t},
        {"tau_s", step.tau},
        {"dt_s", step.dt},
        {"dt_limited_by", step.limited_by},
        {"steps", sim.step()},
        {"t_end_s", t_end},
        {"t_sim_s", sim.time()},
        {"t_contact_s", scene.approach.time_to_contact},
        {"gravity_method", tree ? "tree" : "direct"},
        {"theta", s.theta},
        {"gravity_every", s.gravity_every},
        {"simd_target", simd::target_name()},
        {"neighbour_builds", sim.neighbour_builds()},
        {"stop_reason", stop_reason}}},
      {"outcome", outcome_to_json(outcome)},
      {"diagnostics",
       {{"energy_drift_rel", std::abs(e1.total() - e0.total()) / e_scale},
        {"angmom_drift_rel", (L1 - L0).norm() / l_scale},
        {"max_overlap_frac", sim.max_overlap()},
        {"max_overlap_step", sim.max_overlap_step()},
        {"energy_ledger_J", {{"start", ledger_to_json(e0)}, {"end", ledger_to_json(e1)}}},
        {"warnings", warnings}}}};

  t0 = Clock::now();
  H5Attributes attrs{{"rubble_version", std::string(code_version())},
                     {"time_s", sim.time()},
                     {"step", sim.step()},
                     {"M_LR_over_M_tot", outcome.M_LR_over_M_tot}};
  particles_write_h5(opt.out_dir / "final.h5", sim.particles(), attrs, &outcome.in_LR);
  if (snapshots) snapshots->close();
  const double t_output = seconds_since(t0);
  result["timing"] = {{"wall_s", seconds_since(t_start) + 0.0},
                      {"phases_s",
                       {{"pile", t_pile},
                        {"setup", t_setup},
                        {"neighbours", pt.neighbours},
                        {"contacts", pt.contacts},
                        {"gravity", pt.gravity},
                        {"integrate", pt.integrate},
                        {"outcome", t_outcome},
                        {"output", t_output}}},
                      {"particle_steps_per_s", wall_run > 0 ? particle_steps / wall_run : 0.0},
                      {"threads", omp_get_max_threads()}};
  result_write(opt.out_dir, result);
  say(fmt::format("done: M_LR/M_tot = {:.4f}, {} steps in {:.1f} s ({:.3g} particle-steps/s), energy drift "
                  "{:.2e}, max overlap {:.2f}% r",
                  outcome.M_LR_over_M_tot, sim.step(), seconds_since(t_start),
                  result["timing"]["particle_steps_per_s"].get<double>(),
                  result["diagnostics"]["energy_drift_rel"].get<double>(), 100.0 * sim.max_overlap()));
  for (const auto& w : warnings) say("warning: " + w);
  return result;
}

} // namespace rubble
