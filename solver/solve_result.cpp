#include "solver/solve_result.hpp"

#include "solver/core/physics.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/core/version.hpp"
#include "solver/io/json_number.hpp"
#include "solver/io/result_io.hpp"
#include "solver/scene/scene_config.hpp"
#include "solver/scene/scene_physics.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <omp.h>

namespace rubble {
namespace {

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

// The grains of both bodies as built (docs/materials.md): the distribution asked for, each body's measured
// radii, the mass extremes the step follows and the grain density.
nlohmann::json grains_to_json(const SceneParams& s, const Pile& target, const Pile& projectile) {
  const GrainExtremes g = grain_extremes(target.particles, projectile.particles);
  const double r = radius_mean_volume(target.particles);
  const double grain_density = target.particles.total_mass() / (static_cast<double>(target.particles.size()) *
                                                                4.0 / 3.0 * std::numbers::pi * r * r * r);
  nlohmann::json j = {{"size_dist", size_dist_json(s.size_dist)},
                      {"m_min_kg", g.m_min},
                      {"m_max_kg", g.m_max},
                      {"r_min_m", g.r_min},
                      {"r_max_m", g.r_max},
                      {"grain_density_kgm3", grain_density},
                      {"target", size_measure_json(target.particles)}};
  if (projectile.particles.size() > 0) j["projectile"] = size_measure_json(projectile.particles);
  return j;
}

} // namespace

std::vector<std::string> run_effects(const RunSetup& u, const Simulation& sim) {
  const SceneParams& s = *u.scene;
  std::vector<std::string> effects = sim.effects().names();
  if (physics::omega_from_period_h(s.P_spin_h) > 0.0) effects.push_back("spin");
  effects.push_back(u.gravity.tree ? "gravity:tree" : "gravity:direct");
  if (s.gravity_every > 1) effects.push_back(fmt::format("gravity_every:{}", s.gravity_every));
  if (s.early_stop) effects.push_back("early_stop");
  if (s.retire_beyond_Rt > 0.0) effects.push_back("retire_debris");
  if (u.relax->has_value()) effects.push_back("spin_relax");
  return effects;
}

nlohmann::json solve_result_document(const RunSetup& u, const Simulation& sim, const SolveLoopState& loop,
                                     const Outcome& outcome, const std::vector<std::string>& effects,
                                     const std::string& stop_reason,
                                     const std::vector<std::string>& warnings) {
  const SceneParams& s = *u.scene;
  const Pile &target = *u.target, &projectile = *u.projectile;
  const double M_t = u.M_t, R_t = target.measure.bulk_radius;
  const EnergyLedger e1 = sim.ledger();
  const Vec3 L1 = sim.angular_momentum();
  nlohmann::json result = {
      {"rubble_version", code_version()},
      {"physics_version", kPhysicsVersion},
      {"scene", scene_to_json(s)},
      {"seed", s.seed},
      {"replica", s.replica},
      {"effects", effects},
      {"bodies",
       {{"N_t", s.N_t},
        {"N_p", scene_projectile_count(s)},
        {"M_t_kg", M_t},
        {"M_p_kg", projectile.particles.total_mass()},
        {"R_t_m", R_t},
        {"R_p_m", projectile.measure.bulk_radius},
        {"r_particle_m", radius_mean_volume(target.particles)},
        {"m_particle_kg", s.size_dist.equal() && !s.pile_file.target.set()
                              ? target.particles.mass[0]
                              : M_t / static_cast<double>(target.particles.size())},
        {"density_t_kgm3", target.measure.bulk_density},
        {"packing_fraction_t", target.measure.packing_fraction},
        {"omega_crit_rad_s", physics::omega_crit(M_t, R_t)},
        {"omega_rad_s", physics::omega_from_period_h(s.P_spin_h)},
        {"t_dyn_s", u.t_dyn},
        {"pile_key_t", target.key},
        {"pile_key_p", projectile.key}}},
      {"grains", grains_to_json(s, target, projectile)},
      {"numerics",
       {{"k_n_kg_s2", u.step.k_n},
        {"k_t_kg_s2", sim.config().material.k_t},
        {"tau_s", u.step.tau},
        {"dt_s", u.step.dt},
        {"dt_limited_by", u.step.limited_by},
        {"steps", sim.step()},
        {"t_end_s", u.t_end},
        {"t_sim_s", sim.time()},
        {"t_contact_s", u.t_contact},
        {"gravity_method", u.gravity.tree ? "tree" : "direct"},
        {"gravity_choice", gravity_choice_to_json(s.gravity, u.gravity.choice, u.n)},
        {"theta", s.theta},
        {"gravity_every", s.gravity_every},
        {"simd_target", simd::target_name()},
        {"cpu_target", integrate_rows_target()},
        {"neighbour_builds", sim.neighbour_builds()},
        {"retirement", retirement_to_json(sim.debris(), R_t)},
        {"spin_relax", spin_relax_to_json(*u.relax, s)},
        {"stop_reason", stop_reason}}},
      {"outcome", outcome_to_json(outcome)},
      {"diagnostics",
       {{"energy_drift_rel", std::abs(e1.total() - loop.e0.total()) / loop.e_scale},
        {"angmom_drift_rel", (L1 - loop.L0).norm() / loop.l_scale},
        {"max_overlap_frac", sim.max_overlap()},
        {"max_overlap_step", sim.max_overlap_step()},
        {"energy_ledger_J", {{"start", ledger_to_json(loop.e0)}, {"end", ledger_to_json(e1)}}},
        {"warnings", warnings}}}};
  if (s.outcome_every_tdyn > 0.0) {
    // The records during the run, then the final outcome as the last point.
    std::vector<double> ts = loop.history_t, ms = loop.history_m;
    ts.push_back(sim.time());
    ms.push_back(outcome.M_LR_over_M_tot);
    std::vector<double> tdyn(ts.size());
    for (std::size_t k = 0; k < ts.size(); ++k) tdyn[k] = ts[k] / u.t_dyn;
    result["outcome"]["history"] = {{"t_s", ts}, {"t_tdyn", tdyn}, {"M_LR_over_M_tot", ms}};
  }
  return result;
}

nlohmann::json solve_timing_json(const SolvePhases& ph, const Simulation& sim, std::size_t n, double wall_s,
                                 std::int64_t resumed_from_step) {
  const PhaseTimes& pt = sim.times();
  const double wall_run = pt.neighbours + pt.contacts + pt.gravity + pt.integrate;
  const double particle_steps = static_cast<double>(n) * static_cast<double>(sim.step());
  return {{"wall_s", wall_s},
          {"resumed_from_step", resumed_from_step},
          {"phases_s",
           {{"pile", ph.pile},
            {"setup", ph.setup},
            {"spin_relax", ph.spin_relax},
            {"neighbours", pt.neighbours},
            {"contacts", pt.contacts},
            {"gravity", pt.gravity},
            {"integrate", pt.integrate},
            {"outcome", ph.outcome},
            {"output", ph.output},
            {"snapshots", ph.snapshots}}},
          {"snapshot_fragments_s", ph.snapshot_fragments},
          {"particle_steps_per_s", wall_run > 0 ? particle_steps / wall_run : 0.0},
          {"threads", omp_get_max_threads()}};
}

} // namespace rubble
