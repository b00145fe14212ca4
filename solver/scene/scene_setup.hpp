// One collision scene (METHOD 5): target spinning about +z, projectile on the two-body trajectory that
// reaches first contact with speed v_imp and sin(theta) = b, everything in the centre-of-mass frame.
//
// Frame: the projectile comes from u = (sin delta, 0, cos delta) and its initial relative velocity is along
// -u; the impact-parameter offset lies along +y for b > 0 (the prograde side for delta = 90).
#pragma once

#include "solver/core/particles.hpp"
#include "solver/outcome/outcome.hpp"
#include "solver/scene/pile_builder.hpp"

namespace rubble {

// Relative state (projectile minus target) at the start of a two-body approach.
struct Approach {
  Vec3 r = Vec3::Zero(), v = Vec3::Zero();
  double time_to_contact = 0.0; // s
};

// Integrates the relative Kepler orbit (gravitational parameter gm = G (M_t + M_p)) backwards from contact
// (centre distance r_contact, speed v_imp, sin(theta) = b) to centre distance d_start. Throws
// std::invalid_argument when the orbit never reaches d_start (bound orbit with apoapsis inside it).
Approach approach_compute(double gm, double r_contact, double v_imp, double b, double delta_deg,
                          double d_start);

struct SceneState {
  Particles particles;   // target first (body 0), then projectile (body 1)
  TargetOrigins origins; // per target particle
  Approach approach;
  double omega = 0.0; // target spin rate, rad/s (0 for P = inf)
};

// target_carries_spin: the target pile's own velocities and spins are its rotation (relaxed while spinning,
// spin_relax.hpp); otherwise the pile is at rest and is given rigid rotation at 2 pi / P_spin_h about +z.
SceneState scene_assemble(const Pile& target, const Pile& projectile, double b, double delta_deg,
                          double P_spin_h, double v_imp, double start_distance,
                          bool target_carries_spin = false);

} // namespace rubble
