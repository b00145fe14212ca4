#include "solver/solve.hpp"

#include "solver/contact/material.hpp"
#include "solver/core/physics.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/core/version.hpp"
#include "solver/gravity/gravity.hpp"
#include "solver/gravity/gravity_cost.hpp"
#include "solver/integrate/checkpoint.hpp"
#include "solver/integrate/progress.hpp"
#include "solver/integrate/run_loop.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/io/atomic_file.hpp"
#include "solver/io/hdf5_io.hpp"
#include "solver/io/json_number.hpp"
#include "solver/io/result_io.hpp"
#include "solver/io/xdmf.hpp"
#include "solver/outcome/outcome.hpp"
#include "solver/scene/pile_builder.hpp"
#include "solver/scene/pile_file.hpp"
#include "solver/scene/replica.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/scene/scene_physics.hpp"
#include "solver/scene/scene_setup.hpp"
#include "solver/scene/simulation_setup.hpp"
#include "solver/scene/spin_relax.hpp"
#include "solver/solve_result.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <functional>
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
// A frame written before frames carried fragment ids gets them computed from its state.
template <class Say>
void snapshots_carry_over(const std::filesystem::path& path, std::int64_t upto_step, const Particles& now,
                          const TargetOrigins& origins, SnapshotWriter& out, std::vector<XdmfFrame>& frames,
                          const Say& say) {
  try {
    const std::size_t n = snapshots_count_h5(path);
    Particles p = now; // the per-particle constants never change; the frames hold the rest
    for (std::size_t i = 1; i <= n; ++i) {
      Snapshot f = snapshot_read_h5(path, i);
      if (f.step > upto_step) break;
      p.pos = std::move(f.pos);
      p.vel = std::move(f.vel);
      p.spin = std::move(f.spin);
      if (f.fragment.size() != p.size()) f.fragment = outcome_compute(p, origins).fragment;
      out.append(f.step, f.time_s, p, &f.fragment);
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

using Say = std::function<void(const std::string&)>;

// Fail before hours of simulation, not after: the output directory must exist and take a file. Temporary
// files an earlier session of this run left (killed with SIGKILL before it could remove them) go: a case
// folder belongs to one run.
void output_dir_probe(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  file_write_atomic(dir / ".rubble-write-probe", "");
  std::filesystem::remove(dir / ".rubble-write-probe");
  atomic_temps_remove(dir);
  // An earlier run's result in this folder must not stand beside this run's files (a failed run's
  // failed.h5 next to an old result.json, show reading another run's frames): the outcome files go now, and
  // are written again at the end. A resumed run has none (they are written only when a run ends).
  for (const char* name : {"result.json", "final.h5", "final.xdmf", "failed.h5"}) {
    std::error_code ec;
    std::filesystem::remove(dir / name, ec);
    if (ec)
      throw std::runtime_error(
          fmt::format("{}: cannot remove an earlier run's file: {}", (dir / name).string(), ec.message()));
  }
}

// The piles, a replica's target turned: the same pile in another orientation is a statistically independent
// impact site and packing seen by the projectile, with no new collapse (docs/sweep.md, replicas).
ScenePiles run_piles(const SceneParams& s, int threads, const Say& say) {
  const auto t0 = Clock::now();
  ScenePiles piles = scene_piles_obtain(s, threads);
  if (s.replica > 0) pile_rotate(piles.target, replica_rotation(s.seed, s.replica));
  const Pile &target = piles.target, &projectile = piles.projectile;
  const auto how = [](const Pile& p) {
    return p.from_file ? "from " + p.cache_file.string() : std::string(p.from_cache ? "cached" : "built");
  };
  say(fmt::format(
      "piles: target N={} R={:.1f} m phi={:.3f} ({}), projectile N={} R={:.1f} m ({}) in {:.1f} s", s.N_t,
      target.measure.bulk_radius, target.measure.packing_fraction, how(target), scene_projectile_count(s),
      projectile.measure.bulk_radius, how(projectile), seconds_since(t0)));
  return piles;
}

// What follows from the piles before anything runs: the step (refused above tau / 5), the times, the gravity
// method for the run's size.
RunSetup run_setup(const SceneParams& s, const Pile& target, const Pile& projectile) {
  const std::size_t n = static_cast<std::size_t>(s.N_t) + static_cast<std::size_t>(scene_projectile_count(s));
  const StepChoice step = step_choose(s, grain_extremes(target.particles, projectile.particles));
  step_check(step);
  const double t_dyn = physics::t_dyn(s.density_kgm3);
  return {.scene = &s,
          .target = &target,
          .projectile = &projectile,
          .M_t = target.particles.total_mass(),
          .step = step,
          .gravity = scene_gravity_plan(s, n),
          .n = n,
          .t_dyn = t_dyn,
          .t_end = s.t_end_tdyn * t_dyn};
}

// Relax-while-spinning (spin_relax.hpp): the target alone, spinning, before the collision, its gravity chosen
// for its own size. None when the scene asks for none or does not spin.
std::optional<SpinRelaxReport> run_spin_relax(const SceneParams& s, Pile& target, const SimulationConfig& cfg,
                                              double t_dyn, std::vector<std::string>& warnings,
                                              const Say& say) {
  const double omega = physics::omega_from_period_h(s.P_spin_h);
  if (!(s.spin_relax_tdyn > 0.0 && omega > 0.0)) return std::nullopt;
  SimulationConfig relax_cfg = cfg;
  relax_cfg.gravity.method = scene_gravity_plan(s, static_cast<std::size_t>(s.N_t)).tree
                                 ? gravity::Method::Tree
                                 : gravity::Method::Direct;
  SpinRelaxReport relax =
      target_spin_relax(target.particles, omega, target.measure.bulk_radius, s.spin_relax_tdyn * t_dyn,
                        s.spin_relax_round_tdyn * t_dyn, relax_cfg);
  const SpinRelaxRound& last = relax.rounds.back();
  say(fmt::format("spin relaxation: {} t_dyn in {} rounds, {} steps in {:.1f} s; before the last "
                  "restore P = {:.3f} h, c/a = {:.3f} (rigid start: c/a = {:.3f}); {} particles shed",
                  s.spin_relax_tdyn, relax.rounds.size(), relax.steps, relax.seconds, last.period_h,
                  last.c_over_a, relax.start.c_over_a, relax.shed));
  if (!relax.settled)
    warnings.push_back(fmt::format(
        "spin_relax_tdyn: the target did not settle at P_spin_h = {}: its last round changed c/a from "
        "{:.3f} "
        "to {:.3f} and slowed it to P = {:.3f} h; at this spin the pile keeps spreading (beyond its spin "
        "limit, docs/measurements.md 4c)",
        s.P_spin_h, relax.before_last().c_over_a, last.c_over_a, last.period_h));
  return relax;
}

// The two bodies at their start, checked: they must meet before t_end, and not overlap as placed.
SceneState run_scene_place(const SceneParams& s, const Pile& target, const Pile& projectile,
                           bool target_spun) {
  const double R_t = target.measure.bulk_radius, R_p = projectile.measure.bulk_radius;
  SceneState scene;
  try {
    scene = scene_assemble(target, projectile, s.b, s.delta_deg, s.P_spin_h, s.v_imp_mps,
                           s.start_distance_Rt * R_t, /*target_carries_spin=*/target_spun);
  } catch (const std::invalid_argument& e) { // a bound orbit that never reaches the start: the scene's fault
    throw ConfigError(fmt::format("scene: key 'v_imp_mps': {}", e.what()));
  }
  contact_before_end_check(s, scene.approach.time_to_contact, "the built piles' bulk radii");
  // scene_validate checked the start distance against the requested bulk radii; outer grains reach further.
  if (const double gap = bodies_gap(scene.particles); !(gap > 0.0))
    throw ConfigError(fmt::format(
        "scene: key 'start_distance_Rt': at {} R_t the piles' outer grains overlap by {:.4g} m at the start "
        "(the check with the bulk radii {:.4g} m and {:.4g} m passed); set start_distance_Rt above {:.4g}",
        s.start_distance_Rt, -gap, R_t, R_p,
        s.start_distance_Rt + (2.0 * grain_extremes(target.particles).r_max - gap) / R_t));
  return scene;
}

// The loop state from a checkpoint of this scene when resuming (solver/integrate/checkpoint.hpp), else from
// step 0. Returns the step resumed from (0: a fresh start).
std::int64_t run_loop_start(Simulation& sim, SolveLoopState& loop, const SceneParams& s,
                            const SolveOptions& opt, const std::string& scene_key,
                            const std::filesystem::path& checkpoint_path, double t_contact, double t_dyn,
                            const Say& say) {
  std::int64_t resumed_from_step = 0;
  if (opt.resume && std::filesystem::exists(checkpoint_path)) {
    try {
      RunCheckpoint c = checkpoint_read(checkpoint_path);
      const auto id_of = [](const std::string& key) { return key.substr(0, key.find('@')); };
      // A checkpoint from before keys named the target (no '@'): its target is unknown, and resuming
      // another target's pile would give that pile's outcome under this target's name: not resumed.
      if (c.scene_key.find('@') == std::string::npos && c.scene_key == id_of(scene_key)) {
        say(fmt::format("warning: {} was written before checkpoints named their SIMD target: its pile may "
                        "be another target's; starting from step 0",
                        checkpoint_path.string()));
      } else if (c.scene_key != scene_key && id_of(c.scene_key) == id_of(scene_key)) {
        // Another target's state continues another target's pile: the result would be neither's.
        const std::string theirs = c.scene_key.substr(c.scene_key.find('@') + 1);
        say(fmt::format("warning: {} was written on SIMD target {}, this machine runs {}: its state is of "
                        "another target's pile; starting from step 0 (RUBBLE_SIMD={} resumes it)",
                        checkpoint_path.string(), theirs, simd::target_name(), theirs));
      } else if (c.scene_key != scene_key) {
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
    loop.next_check = t_contact + 0.5 * t_dyn;
    loop.next_record = t_contact + s.outcome_every_tdyn * t_dyn;
  }
  return resumed_from_step;
}

// The run's snapshot series, DIR/snapshots.h5 (a temporary file until closed): every `every` steps, else
// about snapshot_frames frames over t_end (a movie by default; the cost, measured in docs/show.md, is a
// fraction of a percent of the run). Each frame carries every particle's fragment at that time, found as the
// outcome finds final.h5's. Committed at the end, on failure and on a stop; a resumed run continues the
// series.
class SnapshotSeries {
public:
  static std::int64_t cadence(const SceneParams& s, double t_end, double dt) {
    if (s.snapshot_every != 0 || s.snapshot_frames <= 0) return s.snapshot_every;
    return std::max<std::int64_t>(1, std::llround(t_end / dt / s.snapshot_frames));
  }
  SnapshotSeries(const std::filesystem::path& path, std::int64_t every, const TargetOrigins& origins)
      : path_(path), origins_(origins) {
    if (every > 0) writer_ = std::make_unique<SnapshotWriter>(path);
  }
  // The first frame (a fresh run) or the earlier sessions' frames (a resumed one).
  void open(const Simulation& sim, std::int64_t resumed_from_step, const Say& say) {
    if (!writer_) { // no frames asked for: an earlier run's series in this folder is not this run's
      std::error_code ec;
      std::filesystem::remove(path_, ec);
      std::filesystem::remove(std::filesystem::path(path_).replace_extension(".xdmf"), ec);
      return;
    }
    if (resumed_from_step == 0)
      take(sim);
    else if (std::filesystem::exists(path_))
      snapshots_carry_over(path_, resumed_from_step, sim.particles(), origins_, *writer_, frames_, say);
  }
  void take(const Simulation& sim) {
    const auto ts = Clock::now();
    const std::vector<std::int32_t> fragment = outcome_compute(sim.particles(), origins_).fragment;
    fragment_seconds_ += seconds_since(ts);
    writer_->append(sim.step(), sim.time(), sim.particles(), &fragment);
    frames_.push_back({sim.step(), sim.time()});
    seconds_ += seconds_since(ts);
  }
  void close() {
    if (writer_) writer_->close();
  }
  // Closes and writes the XDMF sidecar; returns the seconds this took.
  double finish(std::size_t n) {
    if (!writer_) return 0.0;
    const auto ts = Clock::now();
    writer_->close();
    xdmf_snapshots_write(path_, n, frames_, /*has_fragment=*/true); // every frame has its ids (take)
    const double t = seconds_since(ts);
    seconds_ += t;
    return t;
  }
  double seconds() const { return seconds_; }
  // The part of seconds() spent finding the frames' fragments.
  double fragment_seconds() const { return fragment_seconds_; }

private:
  std::filesystem::path path_;
  const TargetOrigins& origins_;
  std::unique_ptr<SnapshotWriter> writer_;
  std::vector<XdmfFrame> frames_;
  double seconds_ = 0.0, fragment_seconds_ = 0.0;
};

// The block loop; an unstable run keeps what it wrote and its last state (DIR/failed.h5) so the failure can
// be looked at, and the instability is the answer (exit 3), not a failed write.
std::string run_blocks(Simulation& sim, SolveLoopState& loop, const RunLoopSchedule& schedule,
                       const RunLoopActions& actions, SnapshotSeries& snapshots, const SolveOptions& opt,
                       const Say& say) {
  ProgressLine progress(opt.progress, schedule.t_end, schedule.t_dyn, "t_dyn");
  std::string stop_reason;
  try {
    stop_reason = run_loop(sim, loop, schedule, actions, progress);
  } catch (const SolverError&) {
    try {
      particles_write_h5(
          opt.out_dir / "failed.h5", sim.particles(),
          {{"rubble_version", std::string(code_version())}, {"time_s", sim.time()}, {"step", sim.step()}});
      snapshots.close();
    } catch (const std::exception& e) {
      say(fmt::format("warning: the failed run's state could not be kept: {}", e.what()));
    }
    throw;
  }
  progress.finish();
  return stop_reason;
}

// $RUBBLE_TEST_NAN_AT_STEP (TEST ONLY, RunLoopSchedule::nan_at_step): 0 when unset or not a positive number.
std::int64_t test_nan_at_step() {
  const char* v = std::getenv("RUBBLE_TEST_NAN_AT_STEP");
  if (!v || !*v) return 0;
  char* end = nullptr;
  const long long n = std::strtoll(v, &end, 10);
  return end && *end == '\0' && n > 0 ? n : 0;
}

// When the loop acts: the scene's cadences and the run's checkpoint options.
RunLoopSchedule run_schedule(const SceneParams& s, const SolveOptions& opt, const RunSetup& setup) {
  return {.t_end = setup.t_end,
          .t_dyn = setup.t_dyn,
          .snapshot_every = SnapshotSeries::cadence(s, setup.t_end, setup.step.dt),
          .outcome_every_tdyn = s.outcome_every_tdyn,
          .early_stop = s.early_stop,
          .early_stop_check_tdyn = s.early_stop_check_tdyn,
          .early_stop_tol = s.early_stop_tol,
          .checkpoint_every_steps = opt.checkpoint_every_steps,
          .checkpoint_every_s = opt.checkpoint_every_s,
          .halt_after_checkpoints = opt.halt_after_checkpoints,
          .nan_at_step = test_nan_at_step()};
}

// DIR/final.h5 (with in_LR) and its XDMF sidecar, and the snapshot series committed. Returns the seconds of
// the final state's files (the series' are the snapshots phase).
double run_final_write(const std::filesystem::path& dir, const Simulation& sim, const Outcome& outcome,
                       SnapshotSeries& snapshots) {
  const auto t0 = Clock::now();
  H5Attributes attrs{{"rubble_version", std::string(code_version())},
                     {"time_s", sim.time()},
                     {"step", sim.step()},
                     {"M_LR_over_M_tot", outcome.M_LR_over_M_tot}};
  particles_write_h5(dir / "final.h5", sim.particles(), attrs, &outcome.in_LR, &outcome.fragment);
  xdmf_particles_write(dir / "final.h5", sim.particles().size(), true, true);
  const double t_snapshot_close = snapshots.finish(sim.particles().size());
  return seconds_since(t0) - t_snapshot_close;
}

} // namespace

std::string checkpoint_scene_key(const SceneParams& params) {
  return scene_case_id(scene_to_json(params)) + "@" + simd::target_name();
}

ScenePiles scene_piles_obtain(const SceneParams& s, int threads) {
  const int n_t = s.N_t, n_p = scene_projectile_count(s);
  const BodiesNominal nominal = scene_bodies_nominal(s);
  const double m = nominal.m_particle_kg, r_guess = nominal.r_particle_m;
  const auto cache = s.pile_cache.empty() ? pile_cache_default() : std::filesystem::path(s.pile_cache);
  ScenePiles piles;
  const ContactLaw law = scene_collapse_law(s);
  // A body from a file (pile_file) is read and its particles checked against the scene's hash: a changed
  // file is bad input, as a bad key is.
  const auto from_file = [](const PileFileBody& body) {
    try {
      return pile_file_load(body);
    } catch (const PileFileError& e) {
      throw ConfigError(fmt::format("scene: key 'pile_file': {}", e.what()));
    }
  };
  piles.target =
      s.pile_file.target.set()
          ? from_file(s.pile_file.target)
          : pile_obtain({n_t, m, r_guess, s.R_t_m, s.seed, threads, s.pile_collapse_mu_s, law, s.size_dist},
                        cache);
  if (s.pile_file.projectile.set()) {
    piles.projectile = from_file(s.pile_file.projectile);
    return piles;
  }
  // The projectile's grains are the target's as built: the same mean-volume radius (radius[0] for equal
  // spheres), mean mass and grain density, radii from its own seed. A target from a file gives its own grain
  // mass (its mean when its grains differ: a cached pile of equal grains gives the mass it was built with).
  const std::vector<double>& mass_t = piles.target.particles.mass;
  const bool equal_t = std::all_of(mass_t.begin(), mass_t.end(), [&](double x) { return x == mass_t[0]; });
  const double m_p = !s.pile_file.target.set() ? m
                     : equal_t                 ? mass_t[0]
                                               : piles.target.particles.total_mass() / n_t;
  piles.projectile = pile_obtain({n_p, m_p, radius_mean_volume(piles.target.particles), 0.0, s.seed + 1000003,
                                  threads, s.pile_collapse_mu_s, law, s.size_dist},
                                 cache);
  return piles;
}

nlohmann::json solve_run(const SceneParams& s, const SolveOptions& opt) {
  const auto t_start = Clock::now();
  if (opt.threads > 0) omp_set_num_threads(opt.threads);
  std::vector<std::string> warnings = scene_validate(s);
  scene_limits_check(s, opt.limits);
  output_dir_probe(opt.out_dir);
  const Say say = [&](const std::string& line) {
    if (opt.log) std::cerr << line << "\n";
  };
  SolvePhases phases;

  // Stage 1: the piles and what follows from them (the step, the times, the gravity method).
  auto t0 = Clock::now();
  ScenePiles piles = run_piles(s, opt.threads, say);
  phases.pile = seconds_since(t0);
  const Pile &target = piles.target, &projectile = piles.projectile;
  RunSetup setup = run_setup(s, target, projectile);
  const StepChoice& step = setup.step;
  const double t_dyn = setup.t_dyn;
  const std::size_t n = setup.n;

  // Stage 2: the set-up: relaxed while spinning if asked, placed, the simulation built.
  t0 = Clock::now();
  const GrainExtremes grains = grain_extremes(target.particles, projectile.particles);
  const SimulationConfig cfg =
      scene_simulation_config(s, step, grains.m_min, grains.r_min, target.measure.bulk_radius, n);
  const std::optional<SpinRelaxReport> relax = run_spin_relax(s, piles.target, cfg, t_dyn, warnings, say);
  setup.relax = &relax;
  SceneState scene = run_scene_place(s, target, projectile, relax.has_value());
  setup.t_contact = scene.approach.time_to_contact;
  Simulation sim(std::move(scene.particles), cfg);
  phases.spin_relax = relax ? relax->seconds : 0.0;
  phases.setup = seconds_since(t0) - phases.spin_relax;
  const std::vector<std::string> effects = run_effects(setup, sim);
  say(fmt::format("scene: N={} ({}+{}), effects [{}], k_n={:.3g} kg/s^2, dt={:.4g} s ({}), t_end={:.4g} s "
                  "({} t_dyn), first contact at t={:.1f} s",
                  n, s.N_t, scene_projectile_count(s), fmt::join(effects, ", "), step.k_n, step.dt,
                  step.limited_by, setup.t_end, s.t_end_tdyn, setup.t_contact));

  // Stage 3: the block loop, from a checkpoint when resuming.
  SolveLoopState loop;
  const std::string scene_key = checkpoint_scene_key(s);
  const auto checkpoint_path = opt.out_dir / "checkpoint.bin";
  const std::int64_t resumed_from_step =
      run_loop_start(sim, loop, s, opt, scene_key, checkpoint_path, setup.t_contact, t_dyn, say);
  const RunLoopSchedule schedule = run_schedule(s, opt, setup);
  SnapshotSeries snapshots(opt.out_dir / "snapshots.h5", schedule.snapshot_every, scene.origins);
  snapshots.open(sim, resumed_from_step, say);
  const RunLoopActions actions{
      .outcome = [&] { return outcome_compute(sim.particles(), scene.origins).M_LR_over_M_tot; },
      .snapshot = [&] { snapshots.take(sim); },
      .checkpoint =
          [&] {
            RunCheckpoint c{scene_key, static_cast<std::int64_t>(omp_get_max_threads()), code_version(),
                            sim.state(), loop};
            c.loop.wall_before_s += seconds_since(t_start);
            checkpoint_write(checkpoint_path, c);
          },
      .snapshots_close = [&] { snapshots.close(); },
      .checkpoint_path = checkpoint_path.string()};
  const std::string stop_reason = run_blocks(sim, loop, schedule, actions, snapshots, opt, say);

  // Stage 4: the outcome and the files.
  t0 = Clock::now();
  const Outcome outcome = outcome_compute(sim.particles(), scene.origins);
  phases.outcome = loop.t_outcome + seconds_since(t0);
  for (const auto& w : sim.warnings()) warnings.push_back(w);
  // expect_contact: false lets a run end before the bodies meet: its "outcome" is the target alone, and the
  // analysis must not fit it (Store::outcomes leaves such runs out by this same test).
  if (setup.t_contact > sim.time())
    warnings.push_back(
        fmt::format("{}the bodies never touched: first contact at t = {:.6g} s, the run ended at "
                    "t = {:.6g} s (expect_contact: false); the outcome is no collision's, and "
                    "rubble analyze leaves this run out",
                    kNoCollisionWarning, setup.t_contact, sim.time()));
  nlohmann::json result = solve_result_document(setup, sim, loop, outcome, effects, stop_reason, warnings);
  try { // all or nothing: a run whose result.json cannot be written leaves no final.h5 either
    phases.output = run_final_write(opt.out_dir, sim, outcome, snapshots);
    phases.snapshots = snapshots.seconds();
    phases.snapshot_fragments = snapshots.fragment_seconds();
    result["timing"] =
        solve_timing_json(phases, sim, n, seconds_since(t_start) + loop.wall_before_s, resumed_from_step);
    result_write(opt.out_dir, result);
  } catch (...) {
    std::error_code ec;
    for (const char* name : {"final.h5", "final.xdmf", "result.json"})
      std::filesystem::remove(opt.out_dir / name, ec);
    throw;
  }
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
