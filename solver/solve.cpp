#include "solver/solve.hpp"

#include "solver/contact/material.hpp"
#include "solver/core/physics.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/core/version.hpp"
#include "solver/gravity/gravity.hpp"
#include "solver/gravity/gravity_cost.hpp"
#include "solver/integrate/checkpoint.hpp"
#include "solver/integrate/progress.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/io/atomic_file.hpp"
#include "solver/io/hdf5_io.hpp"
#include "solver/io/json_number.hpp"
#include "solver/io/result_io.hpp"
#include "solver/io/xdmf.hpp"
#include "solver/outcome/outcome.hpp"
#include "solver/scene/pile_builder.hpp"
#include "solver/scene/replica.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/scene/scene_physics.hpp"
#include "solver/scene/scene_setup.hpp"
#include "solver/scene/spin_relax.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <fmt/format.h>
#include <iostream>
#include <limits>
#include <omp.h>
#include <optional>
#include <xxhash.h>

namespace rubble {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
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

// Signals during the step loop (solve_stop_signals_install): the loop polls the flag at block ends.
volatile std::sig_atomic_t g_stop_signal = 0;
volatile std::sig_atomic_t g_in_step_loop = 0;

void on_stop_signal(int sig) {
  if (!g_in_step_loop || g_stop_signal) { // not in the loop, or asked twice: the default action, now
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_stop_signal = sig;
}

// Marks the step loop for the signal handler; leaving it by any path unmarks it.
struct StepLoopScope {
  StepLoopScope() { g_in_step_loop = 1; }
  ~StepLoopScope() { g_in_step_loop = 0; }
};

// The smallest surface gap between a target and a projectile grain as placed (negative: they overlap).
// O(N_t N_p), once per run: 1e7 distances at the study's size.
double bodies_gap(const Particles& p) {
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.body[i] != static_cast<std::int32_t>(Body::Target)) continue;
    for (std::size_t j = 0; j < p.size(); ++j)
      if (p.body[j] == static_cast<std::int32_t>(Body::Projectile))
        gap = std::min(gap, (p.pos.get(j) - p.pos.get(i)).norm() - p.radius[i] - p.radius[j]);
  }
  return gap;
}

// A resumed run continues the earlier sessions' series: their frames up to the checkpoint's step are copied
// into the new file (a stopped session may have gone past its checkpoint; the resumed run writes those frames
// again, so none is doubled). A series that cannot be read is kept aside, the resumed frames start a new one.
template <class Say>
void snapshots_carry_over(const std::filesystem::path& path, std::int64_t upto_step, const Particles& now,
                          SnapshotWriter& out, std::vector<XdmfFrame>& frames, const Say& say) {
  try {
    const std::size_t n = snapshots_count_h5(path);
    Particles p = now; // the per-particle constants never change; the frames hold the rest
    for (std::size_t i = 1; i <= n; ++i) {
      Snapshot f = snapshot_read_h5(path, i);
      if (f.step > upto_step) break;
      p.pos = std::move(f.pos);
      p.vel = std::move(f.vel);
      p.spin = std::move(f.spin);
      out.append(f.step, f.time_s, p);
      frames.push_back({f.step, f.time_s});
    }
  } catch (const std::exception& e) {
    const auto aside = path.parent_path() / fmt::format("snapshots.to-step-{}.h5", upto_step);
    say(fmt::format("warning: cannot continue the snapshot series ({}); kept as {}", e.what(),
                    aside.string()));
    std::error_code ec;
    std::filesystem::rename(path, aside, ec);
  }
}

// How `gravity: auto` chose (result.json numerics.gravity_choice): the rule, the N below which it uses direct
// summation, and the cost model's one-thread estimates for this N (only when the rule is the model).
nlohmann::json gravity_choice_to_json(GravityMethod method, const gravity::MethodChoice& c, std::size_t n) {
  if (method != GravityMethod::Auto) return {{"rule", "scene"}};
  nlohmann::json j{{"rule", c.rule}, {"direct_below", c.direct_below}};
  const gravity::CostModel m = gravity::gravity_cost_model(simd::target_name());
  const bool model = c.rule == "cost_model";
  if (model) { // absent otherwise: a number there is always an estimate (no null for a scan to trip over)
    j["cost_direct_s"] = json_number(gravity::gravity_cost_direct_s(n, m));
    j["cost_tree_s"] = json_number(gravity::gravity_cost_tree_s(n, m));
  }
  return j;
}

nlohmann::json ledger_to_json(const EnergyLedger& e) {
  return {{"kinetic", e.kinetic}, {"rotational", e.rotational}, {"gravitational", e.gravitational},
          {"spring", e.spring},   {"dissipated", e.dissipated}, {"retirement", e.retirement},
          {"total", e.total()}};
}

// Far-flung debris (far_debris.hpp): the distance, how many were retired, and each check that retired any.
nlohmann::json retirement_to_json(const FarDebris& d, double R_t) {
  nlohmann::json step = nlohmann::json::array(), time = nlohmann::json::array(),
                 count = nlohmann::json::array();
  for (const RetireEvent& e : d.events()) {
    step.push_back(e.step);
    time.push_back(e.time);
    count.push_back(e.count);
  }
  return {{"beyond_Rt", d.distance() / R_t},
          {"retired", d.retired_count()},
          {"event_step", step},
          {"event_time_s", time},
          {"event_count", count}};
}

// Relax-while-spinning (spin_relax.hpp): {"t_tdyn": 0} when no relaxation ran (the target was spun up rigidly
// at t = 0, or does not spin). Each round is the body's state at the end of one correction interval, before
// its rotation was restored.
nlohmann::json spin_relax_to_json(const std::optional<SpinRelaxReport>& r, const SceneParams& s) {
  if (!r) return {{"t_tdyn", 0.0}};
  auto round_json = [](const SpinRelaxRound& x) {
    return nlohmann::json{{"t_s", x.t_s},
                          {"period_h", json_number(x.period_h)},
                          {"c_over_a", x.c_over_a},
                          {"b_over_a", x.b_over_a}};
  };
  nlohmann::json rounds = nlohmann::json::array();
  for (const auto& x : r->rounds) rounds.push_back(round_json(x));
  return {{"t_tdyn", s.spin_relax_tdyn},
          {"round_tdyn", s.spin_relax_round_tdyn},
          {"t_s", r->t_relax_s},
          {"steps", r->steps},
          {"shed", r->shed},
          {"settled", r->settled},
          {"start", round_json(r->start)},
          {"rounds", rounds}};
}

} // namespace

void solve_stop_signals_install() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

std::string checkpoint_scene_key(const SceneParams& params) {
  nlohmann::json j = scene_to_json(params);
  // Output-only keys a resumed run may change. Not scene_keys_non_physics(): this list is older, and widening
  // it would change the key of every existing checkpoint (which then would not resume).
  for (const char* output_only : {"pile_cache", "snapshot_every"}) j.erase(output_only);
  scene_json_as_before(j); // keys added later: checkpoints from before resume
  const std::string text = j.dump();
  return fmt::format("{:016x}", static_cast<unsigned long long>(XXH3_64bits(text.data(), text.size())));
}

ScenePiles scene_piles_obtain(const SceneParams& s, int threads) {
  const int n_t = s.N_t, n_p = scene_projectile_count(s);
  const BodiesNominal nominal = scene_bodies_nominal(s);
  const double m = nominal.m_particle_kg, r_guess = nominal.r_particle_m;
  const auto cache = s.pile_cache.empty() ? pile_cache_default() : std::filesystem::path(s.pile_cache);
  ScenePiles piles;
  const ContactLaw law = scene_contact_law(s);
  piles.target = pile_obtain({n_t, m, r_guess, s.R_t_m, s.seed, threads, s.pile_collapse_mu_s, law}, cache);
  piles.projectile = pile_obtain(
      {n_p, m, piles.target.particles.radius[0], 0.0, s.seed + 1000003, threads, s.pile_collapse_mu_s, law},
      cache);
  return piles;
}

nlohmann::json solve_run(const SceneParams& s, const SolveOptions& opt) {
  const auto t_start = Clock::now();
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  std::vector<std::string> warnings = scene_validate(s);
  scene_limits_check(s, opt.limits);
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
  const double omega_crit = physics::omega_crit(M_t, R_t);
  const double omega = physics::omega_from_period_h(s.P_spin_h);
  // A period below break-up is allowed; scene_validate has already warned about it.

  const StepChoice step = step_choose(s, m, r);
  step_check(step);
  const double t_dyn = physics::t_dyn(s.density_kgm3);
  const double t_end = s.t_end_tdyn * t_dyn;

  t0 = Clock::now();
  SimulationConfig cfg;
  cfg.material = material_make({.k_n = step.k_n,
                                .kt_over_kn = s.kt_over_kn,
                                .eps_n = s.eps_n,
                                .eps_t = s.eps_t,
                                .mu_s = s.mu_s,
                                .mu_r = s.mu_r,
                                .mu_t = s.mu_t,
                                .beta = s.beta,
                                .m = m,
                                .r = r,
                                .law = scene_contact_law(s)});
  cfg.dt = step.dt;
  const std::size_t n = static_cast<std::size_t>(n_t) + static_cast<std::size_t>(n_p);
  // auto: an explicit gravity_direct_below wins, else the cost model of the dispatched target
  // (deterministic).
  auto gravity_choose = [&](std::size_t count) {
    return gravity::gravity_method_choose(count, s.gravity_direct_below, simd::target_name());
  };
  auto tree_for = [&](const gravity::MethodChoice& c) {
    return s.gravity == GravityMethod::Tree ||
           (s.gravity == GravityMethod::Auto && c.method == gravity::Method::Tree);
  };
  const gravity::MethodChoice choice = gravity_choose(n);
  const bool tree = tree_for(choice);
  cfg.gravity.method = tree ? gravity::Method::Tree : gravity::Method::Direct;
  cfg.gravity.theta = s.theta;
  cfg.gravity_every = s.gravity_every;
  cfg.skin = s.skin_frac * r;
  cfg.retire_beyond = s.retire_beyond_Rt * R_t;
  // Relax-while-spinning (spin_relax.hpp): the target alone, spinning, before the collision; its gravity is
  // chosen for its own size.
  std::optional<SpinRelaxReport> relax;
  if (s.spin_relax_tdyn > 0.0 && omega > 0.0) {
    SimulationConfig relax_cfg = cfg;
    relax_cfg.gravity.method =
        tree_for(gravity_choose(n_t)) ? gravity::Method::Tree : gravity::Method::Direct;
    relax = target_spin_relax(piles.target.particles, omega, R_t, s.spin_relax_tdyn * t_dyn,
                              s.spin_relax_round_tdyn * t_dyn, relax_cfg);
    const SpinRelaxRound& last = relax->rounds.back();
    say(fmt::format("spin relaxation: {} t_dyn in {} rounds, {} steps in {:.1f} s; before the last "
                    "restore P = {:.3f} h, c/a = {:.3f} (rigid start: c/a = {:.3f}); {} particles shed",
                    s.spin_relax_tdyn, relax->rounds.size(), relax->steps, relax->seconds, last.period_h,
                    last.c_over_a, relax->start.c_over_a, relax->shed));
    if (!relax->settled)
      warnings.push_back(fmt::format(
          "spin_relax_tdyn: the target did not settle at P_spin_h = {}: its last round changed c/a from "
          "{:.3f} "
          "to {:.3f} and slowed it to P = {:.3f} h; at this spin the pile keeps spreading (beyond its spin "
          "limit, docs/measurements.md 4c)",
          s.P_spin_h, relax->before_last().c_over_a, last.c_over_a, last.period_h));
  }

  SceneState scene;
  try {
    scene = scene_assemble(target, projectile, s.b, s.delta_deg, s.P_spin_h, s.v_imp_mps,
                           s.start_distance_Rt * R_t, /*target_carries_spin=*/relax.has_value());
  } catch (const std::invalid_argument& e) { // a bound orbit that never reaches the start: the scene's fault
    throw ConfigError(fmt::format("scene: key 'v_imp_mps': {}", e.what()));
  }
  contact_before_end_check(s, scene.approach.time_to_contact, "the built piles' bulk radii");
  // scene_validate checked the start distance against the requested bulk radii; outer grains reach further.
  if (const double gap = bodies_gap(scene.particles); !(gap > 0.0))
    throw ConfigError(fmt::format(
        "scene: key 'start_distance_Rt': at {} R_t the piles' outer grains overlap by {:.4g} m at the start "
        "(the check with the bulk radii {:.4g} m and {:.4g} m passed); set start_distance_Rt above {:.4g}",
        s.start_distance_Rt, -gap, R_t, R_p, s.start_distance_Rt + (2.0 * r - gap) / R_t));
  Simulation sim(std::move(scene.particles), cfg);
  const double t_spin_relax = relax ? relax->seconds : 0.0;
  const double t_setup = seconds_since(t0) - t_spin_relax;

  std::vector<std::string> effects = sim.effects().names();
  if (omega > 0.0) effects.push_back("spin");
  effects.push_back(tree ? "gravity:tree" : "gravity:direct");
  if (s.gravity_every > 1) effects.push_back(fmt::format("gravity_every:{}", s.gravity_every));
  if (s.early_stop) effects.push_back("early_stop");
  if (s.retire_beyond_Rt > 0.0) effects.push_back("retire_debris");
  if (relax) effects.push_back("spin_relax");
  say(fmt::format("scene: N={} ({}+{}), effects [{}], k_n={:.3g} kg/s^2, dt={:.4g} s ({}), t_end={:.4g} s "
                  "({} t_dyn), first contact at t={:.1f} s",
                  n, n_t, n_p, fmt::join(effects, ", "), step.k_n, step.dt, step.limited_by, t_end,
                  s.t_end_tdyn, scene.approach.time_to_contact));

  // Loop state, from a checkpoint when resuming (solver/integrate/checkpoint.hpp), else from step 0.
  SolveLoopState loop;
  const std::string scene_key = checkpoint_scene_key(s);
  const auto checkpoint_path = opt.out_dir / "checkpoint.bin";
  std::int64_t resumed_from_step = 0;
  if (opt.resume && std::filesystem::exists(checkpoint_path)) {
    try {
      RunCheckpoint c = checkpoint_read(checkpoint_path);
      if (c.scene_key != scene_key) {
        say(fmt::format("warning: {} is of another scene ({} vs {}); starting from step 0",
                        checkpoint_path.string(), c.scene_key, scene_key));
      } else {
        if (c.threads != omp_get_max_threads())
          say(fmt::format("warning: resuming on {} threads a run checkpointed on {}: the result equals an "
                          "uninterrupted run only to round-off",
                          omp_get_max_threads(), c.threads));
        sim.state_restore(std::move(c.sim));
        loop = std::move(c.loop);
        resumed_from_step = sim.step();
        say(fmt::format("resumed from {} at step {} (t = {:.6g} s)", checkpoint_path.string(), sim.step(),
                        sim.time()));
      }
    } catch (const std::exception& e) {
      say(fmt::format("warning: {}; starting from step 0", e.what()));
    }
  }
  if (resumed_from_step == 0) {
    loop.e0 = sim.ledger();
    loop.L0 = sim.angular_momentum();
    loop.e_scale = energy_scale(loop.e0);
    loop.l_scale = angmom_scale(sim.particles());
    // Early stop (docs/solver.md): from half a t_dyn after first contact, the outcome is computed every
    // early_stop_check_tdyn; the run stops once three successive M_LR/M_tot agree within early_stop_tol.
    loop.next_check = scene.approach.time_to_contact + 0.5 * t_dyn;
    loop.next_record = scene.approach.time_to_contact + s.outcome_every_tdyn * t_dyn;
  }

  // Cadence: snapshot_every steps, else about snapshot_frames frames over t_end (a movie by default; the
  // cost, measured in docs/result.md, is a fraction of a percent of the run). Frames go to DIR/snapshots.h5
  // (committed at the end, on failure and on a stop). A resumed run continues the series.
  std::int64_t snapshot_every = s.snapshot_every;
  if (snapshot_every == 0 && s.snapshot_frames > 0)
    snapshot_every = std::max<std::int64_t>(1, std::llround(t_end / step.dt / s.snapshot_frames));
  const auto snapshots_path = opt.out_dir / "snapshots.h5";
  std::unique_ptr<SnapshotWriter> snapshots;
  std::vector<XdmfFrame> frames;
  double t_snapshots = 0.0;
  const auto snapshot_take = [&] {
    const auto ts = Clock::now();
    snapshots->append(sim.step(), sim.time(), sim.particles());
    frames.push_back({sim.step(), sim.time()});
    t_snapshots += seconds_since(ts);
  };
  if (snapshot_every > 0) {
    snapshots = std::make_unique<SnapshotWriter>(snapshots_path); // a temporary file until close()
    if (resumed_from_step == 0)
      snapshot_take();
    else if (std::filesystem::exists(snapshots_path))
      snapshots_carry_over(snapshots_path, resumed_from_step, sim.particles(), *snapshots, frames, say);
  }

  const bool checkpointing = opt.checkpoint_every_steps > 0 || opt.checkpoint_every_s > 0;
  std::int64_t last_checkpoint_step = sim.step();
  auto last_checkpoint_time = Clock::now();
  auto checkpoint_save = [&] {
    ++loop.checkpoints;
    RunCheckpoint c{scene_key, static_cast<std::int64_t>(omp_get_max_threads()), code_version(), sim.state(),
                    loop};
    c.loop.wall_before_s += seconds_since(t_start);
    checkpoint_write(checkpoint_path, c);
    last_checkpoint_step = sim.step();
    last_checkpoint_time = Clock::now();
  };

  std::string stop_reason = "t_end";
  ProgressLine progress(opt.progress, t_end, t_dyn, "t_dyn");
  try {
    const StepLoopScope in_loop;
    while (sim.time() < t_end) {
      sim.block_advance();
      progress.update(sim.time(), sim.step());
      if (snapshots && sim.step() - loop.last_snapshot >= snapshot_every) {
        snapshot_take();
        loop.last_snapshot = sim.step();
      }
      if (s.outcome_every_tdyn > 0.0 && sim.time() >= loop.next_record) {
        loop.next_record += s.outcome_every_tdyn * t_dyn;
        const auto tc = Clock::now();
        loop.history_t.push_back(sim.time());
        loop.history_m.push_back(outcome_compute(sim.particles(), scene.origins).M_LR_over_M_tot);
        loop.t_outcome += seconds_since(tc);
      }
      if (s.early_stop && sim.time() >= loop.next_check) {
        loop.next_check += s.early_stop_check_tdyn * t_dyn;
        const auto tc = Clock::now();
        loop.recent.push_back(outcome_compute(sim.particles(), scene.origins).M_LR_over_M_tot);
        loop.t_outcome += seconds_since(tc);
        if (loop.recent.size() > 3) loop.recent.erase(loop.recent.begin());
        const auto& rc = loop.recent;
        if (rc.size() == 3 && std::abs(rc[0] - rc[1]) <= s.early_stop_tol &&
            std::abs(rc[1] - rc[2]) <= s.early_stop_tol && std::abs(rc[0] - rc[2]) <= s.early_stop_tol) {
          stop_reason = "converged";
          break;
        }
      }
      const int stop_signal = g_stop_signal;
      const bool due =
          (opt.checkpoint_every_steps > 0 &&
           sim.step() - last_checkpoint_step >= opt.checkpoint_every_steps) ||
          (opt.checkpoint_every_s > 0 && seconds_since(last_checkpoint_time) >= opt.checkpoint_every_s);
      if ((checkpointing && due) || stop_signal) {
        checkpoint_save();
        if (opt.halt_after_checkpoints > 0 && loop.checkpoints >= opt.halt_after_checkpoints) {
          if (snapshots) snapshots->close();
          throw RunStopped(fmt::format("stopped after checkpoint {} at step {} (test option)",
                                       loop.checkpoints, sim.step()),
                           75);
        }
      }
      if (stop_signal) {
        if (snapshots) snapshots->close();
        throw RunStopped(fmt::format("stopped by signal {} at step {} (t = {:.6g} s); state saved in {}: "
                                     "`rubble solve ... --resume` continues",
                                     stop_signal, sim.step(), sim.time(), checkpoint_path.string()),
                         128 + stop_signal);
      }
    }
  } catch (const SolverError&) {
    // Keep what the failed run wrote and its last state, so the failure can be looked at.
    try {
      particles_write_h5(
          opt.out_dir / "failed.h5", sim.particles(),
          {{"rubble_version", std::string(code_version())}, {"time_s", sim.time()}, {"step", sim.step()}});
      if (snapshots) snapshots->close();
    } catch (const std::exception& e) {
      say(fmt::format("warning: the failed run's state could not be kept: {}", e.what()));
    }
    throw; // the instability is the answer (exit 3), not the write
  }
  progress.finish();
  const EnergyLedger& e0 = loop.e0;
  const Vec3& L0 = loop.L0;
  const double e_scale = loop.e_scale, l_scale = loop.l_scale;
  double t_outcome = loop.t_outcome;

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
        {"gravity_choice", gravity_choice_to_json(s.gravity, choice, n)},
        {"theta", s.theta},
        {"gravity_every", s.gravity_every},
        {"simd_target", simd::target_name()},
        {"cpu_target", simd::cpu_target_name()},
        {"neighbour_builds", sim.neighbour_builds()},
        {"retirement", retirement_to_json(sim.debris(), R_t)},
        {"spin_relax", spin_relax_to_json(relax, s)},
        {"stop_reason", stop_reason}}},
      {"outcome", outcome_to_json(outcome)},
      {"diagnostics",
       {{"energy_drift_rel", std::abs(e1.total() - e0.total()) / e_scale},
        {"angmom_drift_rel", (L1 - L0).norm() / l_scale},
        {"max_overlap_frac", sim.max_overlap()},
        {"max_overlap_step", sim.max_overlap_step()},
        {"energy_ledger_J", {{"start", ledger_to_json(e0)}, {"end", ledger_to_json(e1)}}},
        {"warnings", warnings}}}};

  if (s.outcome_every_tdyn > 0.0) {
    // The records during the run, then the final outcome as the last point.
    std::vector<double> ts = loop.history_t, ms = loop.history_m;
    ts.push_back(sim.time());
    ms.push_back(outcome.M_LR_over_M_tot);
    std::vector<double> tdyn(ts.size());
    for (std::size_t k = 0; k < ts.size(); ++k) tdyn[k] = ts[k] / t_dyn;
    result["outcome"]["history"] = {{"t_s", ts}, {"t_tdyn", tdyn}, {"M_LR_over_M_tot", ms}};
  }

  t0 = Clock::now();
  H5Attributes attrs{{"rubble_version", std::string(code_version())},
                     {"time_s", sim.time()},
                     {"step", sim.step()},
                     {"M_LR_over_M_tot", outcome.M_LR_over_M_tot}};
  particles_write_h5(opt.out_dir / "final.h5", sim.particles(), attrs, &outcome.in_LR);
  xdmf_particles_write(opt.out_dir / "final.h5", sim.particles().size(), true);
  double t_snapshot_close = 0.0;
  if (snapshots) {
    const auto ts = Clock::now();
    snapshots->close();
    xdmf_snapshots_write(opt.out_dir / "snapshots.h5", sim.particles().size(), frames);
    t_snapshots += seconds_since(ts);
    t_snapshot_close = seconds_since(ts);
  }
  const double t_output = seconds_since(t0) - t_snapshot_close; // snapshots are their own phase
  result["timing"] = {{"wall_s", seconds_since(t_start) + loop.wall_before_s},
                      {"resumed_from_step", resumed_from_step},
                      {"phases_s",
                       {{"pile", t_pile},
                        {"setup", t_setup},
                        {"spin_relax", t_spin_relax},
                        {"neighbours", pt.neighbours},
                        {"contacts", pt.contacts},
                        {"gravity", pt.gravity},
                        {"integrate", pt.integrate},
                        {"outcome", t_outcome},
                        {"output", t_output},
                        {"snapshots", t_snapshots}}},
                      {"particle_steps_per_s", wall_run > 0 ? particle_steps / wall_run : 0.0},
                      {"threads", omp_get_max_threads()}};
  result_write(opt.out_dir, result);
  std::filesystem::remove(checkpoint_path); // the run is done: nothing to resume
  say(fmt::format("done: M_LR/M_tot = {:.4f}, {} steps in {:.1f} s ({:.3g} particle-steps/s), energy drift "
                  "{:.2e}, max overlap {:.2f}% r",
                  outcome.M_LR_over_M_tot, sim.step(), seconds_since(t_start),
                  result["timing"]["particle_steps_per_s"].get<double>(),
                  result["diagnostics"]["energy_drift_rel"].get<double>(), 100.0 * sim.max_overlap()));
  for (const auto& w : warnings) say("warning: " + w);
  return result;
}

} // namespace rubble
