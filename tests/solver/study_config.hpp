// The scenes' stiffness and step rule for tests that build a Simulation by hand: k_n from v_max = 10 m/s at
// 1% overlap (METHOD 2), 30 steps per contact, direct gravity every `gravity_every` steps.
#pragma once

#include "solver/contact/material.hpp"
#include "solver/integrate/simulation.hpp"

namespace rubble {

// For particles like p's first; spec's k_n, m and r are set here, the rest of it is the material.
inline SimulationConfig study_step_config(const Particles& p, MaterialSpec spec, int gravity_every) {
  spec.m = p.mass[0];
  spec.r = p.radius[0];
  spec.k_n = stiffness_from_speed(spec.m, 10.0, 0.01 * spec.r);
  SimulationConfig cfg;
  cfg.material = material_make(spec);
  cfg.dt = contact_duration(spec.k_n, 0.5 * spec.m) / 30.0;
  cfg.gravity.method = gravity::Method::Direct;
  cfg.gravity_every = gravity_every;
  return cfg;
}

} // namespace rubble
