// The step loop: leapfrog kick-drift-kick with spins (METHOD 4), contacts every step, gravity every
// `gravity_every` steps with r-RESPA impulses (half a gravity kick of n dt before and after the n contact
// steps), so that updating gravity less often stays symplectic and long runs stay stable.
//
// Health: the largest overlap is tracked every step; past `overlap_warn` a warning is recorded, past
// `overlap_fail` (or on any non-finite value) the run stops with a SolverError naming particles, step, time.
#pragma once

#include "solver/contact/contacts.hpp"
#include "solver/contact/material.hpp"
#include "solver/contact/neighbours.hpp"
#include "solver/core/particles.hpp"
#include "solver/gravity/gravity.hpp"
#include "solver/integrate/far_debris.hpp"

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace rubble {

struct PassArrays; // the integrator's array pointers (simulation.cpp)

struct SolverError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SimulationConfig {
  ContactMaterial material;
  double dt = 0.0; // s
  bool gravity_on = true;
  gravity::Options gravity; // softening is set from the particle radius when left at 0
  int gravity_every = 1;
  double skin = 0.0;                              // m; 0 = 0.2 r_max
  double overlap_warn = 0.05, overlap_fail = 0.5; // fractions of r
  double retire_beyond = 0.0;                     // m; escaped debris beyond this is retired (0: never)
};

struct EnergyLedger {
  double kinetic = 0, rotational = 0, gravitational = 0, spring = 0, dissipated = 0;
  // The potential energy the retirements took out of the gravity sum (far_debris.hpp): the sum's value just
  // before each retirement minus its value just after, so the total stays continuous.
  double retirement = 0;
  double total() const { return kinetic + rotational + gravitational + spring + dissipated + retirement; }
};

struct PhaseTimes {
  double neighbours = 0, contacts = 0, gravity = 0, integrate = 0;
};

// Everything the step loop carries from one block to the next. Restoring it into a Simulation built from the
// same particles and config continues the run bit for bit at the same thread count
// (solver/integrate/checkpoint.hpp writes it to a file). Simulation keeps its loop state in one member of
// this type, so a new piece of loop state is a field here and a section in checkpoint.cpp (bump
// kCheckpointFormat only if old files can no longer be read).
struct SimulationState {
  Particles particles;
  Vec3Array force, torque, acc_grav;        // last contact force/torque and gravity acceleration
  Vec3Array vel_pred, spin_pred;            // predicted velocities of the last contact evaluation
  NeighbourList neighbours;                 // pairs, contact history, positions at the last build
  ContactTotals last_totals;                // of the last contact evaluation (spring energy, overlap)
  double potential = 0.0, dissipated = 0.0; // ledger accumulators
  double retirement_energy = 0.0;
  // far_debris.hpp: one flag per particle (empty when retirement is off) and the retirements so far; held by
  // Simulation's FarDebris while the run goes, filled in by state().
  std::vector<std::uint8_t> retired;
  std::vector<RetireEvent> retire_events;
  double max_overlap = 0.0;
  std::int64_t max_overlap_step = 0;
  bool warned_overlap = false;
  std::vector<std::string> warnings;
  std::int64_t step = 0;
  double time = 0.0;
};

// The SIMD target the integrator's passes run on now (as contacts_rows_target()).
std::string integrate_rows_target();

class Simulation {
public:
  Simulation(Particles particles, SimulationConfig config);

  // Advances one block of gravity_every contact steps (the block is the unit at which the ledger is valid).
  void block_advance();

  EnergyLedger ledger() const;
  Vec3 angular_momentum() const;
  Vec3 momentum() const;

  const Particles& particles() const { return s_.particles; }
  Particles& particles_mutable() { return s_.particles; }
  std::int64_t step() const { return s_.step; }
  double time() const { return s_.time; }
  double dt() const { return cfg_.dt; }
  const SimulationConfig& config() const { return cfg_; }
  const ContactEffects& effects() const { return effects_; }
  double max_overlap() const { return s_.max_overlap; }
  std::int64_t max_overlap_step() const { return s_.max_overlap_step; }
  const std::vector<std::string>& warnings() const { return s_.warnings; }
  const PhaseTimes& times() const { return times_; }
  std::int64_t neighbour_builds() const { return s_.neighbours.builds; }
  const FarDebris& debris() const { return debris_; }
  double last_overlap() const { return s_.last_totals.max_overlap; }

  // Checkpoint/restart (block boundaries only). state_restore throws SolverError when the state does not
  // fit this simulation (particle count, masses).
  SimulationState state() const;
  void state_restore(SimulationState s);

private:
  struct StepPass {
    bool finite = true; // the state sum is finite
    bool stale = false; // the neighbour list needs a rebuild
  };
  void contacts_evaluate();
  void gravity_evaluate();
  void kick_contacts(double h);
  StepPass kick_drift_predict(double gravity_h, int contact_kicks);
  PassArrays pass_arrays();
  void kick_close(double gravity_h);
  void overlap_check();
  void debris_retire();
  void stale_limits_set();
  [[noreturn]] void finite_fail();

  SimulationState s_; // the loop state: what a checkpoint carries
  SimulationConfig cfg_;
  ContactEffects effects_;
  ContactKernel kernel_ = nullptr;
  ContactWorkspace ws_;
  gravity::Tree tree_;
  std::vector<double> inv_mass_, inv_inertia_;
  FarDebris debris_;
  std::vector<double> stale_limit2_; // per particle: neighbours_stale_distance2, infinite when retired
  PhaseTimes times_;
};

} // namespace rubble
