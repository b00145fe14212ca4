// Soft-sphere contacts (METHOD 2): normal spring-dashpot, tangential spring with history and a static
// friction limit, rolling and twisting spring-dashpot-sliders. The law (ContactLaw, material.hpp) follows
// Schwartz, Richardson & Michel (2012), equation numbers theirs.
//
// The kernel is compiled once per combination of effects and chosen once per run (contacts_kernel_select):
// a scene without friction runs normal-only, one without rolling/twisting never touches their history. The
// law's choices are run-time constants (one predictable branch each).
//
// Normal force on j (minus on i), eq. 16:     F_n = (k_n s + C_n u_c) n, or max(0, ...) with normal_clamp
// Tangential force on j, eq. 17:              F_t = -k_t S - C_t u_t, limited to mu_s |F_n|; on a slip S is
//                                             reset to b mu_s |F_n| / k_t along S (eq. 18-19; b = 1:
//                                             Cundall-Strack, force held at the limit)
// Lever arms l_i = r_i - s/2, l_j = r_j - s/2 (l_i + l_j = |x_j - x_i|): tangential torques then conserve
// total angular momentum exactly.
// Energy ledger: every contact reports its stored spring energy, and the energy its dashpots and sliders
// dissipate over the step: (work the pair does on the contact) - (change of the contact's spring energy). A
// reset spring's energy is dissipated; a pulling normal dashpot's work (C_n u_c^2 dt) is too.
#pragma once

#include "solver/contact/material.hpp"
#include "solver/contact/neighbours.hpp"
#include "solver/core/particles.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace rubble {

struct ContactEffects {
  bool tangential = false; // mu_s > 0
  bool rolling = false;    // mu_r > 0
  bool twisting = false;   // material_twisting(mu_s, mu_t) (material.hpp)
  // All particles have the same mass: the damping scale sqrt(mu / mu_ref) is the same for every pair and is
  // computed once per call (same value, bit for bit). Not an effect: names() leaves it out.
  bool uniform_mass = false;
  // The law the kernel applies (run-time constants, not a kernel choice); names() states it:
  // normal_clamp:true|false always, slip_reset_b:<b> and spring_rotation with the tangential spring.
  ContactLaw law = {};
  std::vector<std::string> names() const;
};

ContactEffects contact_effects_for(const ContactMaterial& m);
// The same, with uniform_mass set from the masses. A kernel chosen with uniform_mass must only be called on
// particles with these masses (the masses of a run never change).
ContactEffects contact_effects_for(const ContactMaterial& m, const std::vector<double>& mass);

struct ContactTotals {
  double spring_energy = 0.0; // J, stored in all springs after this evaluation
  double dissipated = 0.0;    // J, dissipated during this step
  double max_overlap = 0.0;   // largest s / min(r_i, r_j)
  std::int32_t max_i = -1, max_j = -1;
  std::int64_t n_contacts = 0;
};

// Per-thread force/torque buffers and totals, reused between steps (one thread needs none: the kernel then
// writes straight into the outputs).
struct ContactWorkspace {
  std::vector<Vec3Array> force, torque; // entry 0 unused: thread 0 accumulates into the outputs
  std::vector<ContactTotals> partial;
};

// Computes contact forces and torques (overwritten) from the positions, masses and radii of p and the given
// velocities and spins (the integrator passes its prediction at the force's time), advancing the per-pair
// history by dt.
using ContactKernel = ContactTotals (*)(const Particles& p, const Vec3Array& vel, const Vec3Array& spin,
                                        NeighbourList&, const ContactMaterial&, double dt, ContactWorkspace&,
                                        Vec3Array& force, Vec3Array& torque);

ContactKernel contacts_kernel_select(const ContactEffects& effects);

// The SIMD target (simd::target_name()'s names) the kernel's rows run on now: Highway dispatches them as it
// dispatches gravity, so this is the forced or best target.
std::string contacts_rows_target();

} // namespace rubble
