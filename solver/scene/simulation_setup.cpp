#include "solver/scene/simulation_setup.hpp"

#include "solver/contact/material.hpp"
#include "solver/core/simd_target.hpp"

namespace rubble {

GravityPlan scene_gravity_plan(const SceneParams& s, std::size_t n) {
  GravityPlan plan;
  plan.choice = gravity::gravity_method_choose(n, s.gravity_direct_below, simd::target_name());
  plan.tree = s.gravity == GravityMethod::Tree ||
              (s.gravity == GravityMethod::Auto && plan.choice.method == gravity::Method::Tree);
  return plan;
}

SimulationConfig scene_simulation_config(const SceneParams& s, const StepChoice& step, double m, double r,
                                         double R_t, std::size_t n) {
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
  cfg.gravity.method = scene_gravity_plan(s, n).tree ? gravity::Method::Tree : gravity::Method::Direct;
  cfg.gravity.theta = s.theta;
  cfg.gravity_every = s.gravity_every;
  cfg.skin = s.skin_frac * r;
  cfg.retire_beyond = s.retire_beyond_Rt * R_t;
  return cfg;
}

} // namespace rubble
