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
// (solver/integrate/checkpoint.hpp writes it to a file). A new piece of loop state goes here, into
// state()/state_restore() and into checkpoint.cpp (a new section; bump kCheckpointFormat only if old files
// can no longer be read).
struct SimulationState {
  Particles particles;
  Vec3Array force, torque, acc_grav;        // last contact force/torque and gravity acceleration
  Vec3Array vel_pred, spin_pred;            // predicted velocities of the last contact evaluation
  NeighbourList neighbours;                 // pairs, contact history, positions at the last build
  ContactTotals last_totals;                // of the last contact evaluation (spring energy, overlap)
  double potential = 0.0, dissipated = 0.0; // ledger accumulators
  double retirement_energy = 0.0;
  std::vector<std::uint8_t> retired; // far_debris.hpp: one flag per particle, empty when retirement is off
  std::vector<RetireEvent> retire_events;
  double max_overlap = 0.0;
  std::int64_t max_overlap_step = 0;
  bool warned_overlap = false;
  std::vector<std::string> warnings;
  std::int64_t step = 0;
  double time = 0.0;
};

class Simulation {
public:
  Simulation(Particles particles, SimulationConfig config);

  // Advances one block of gravity_every contact steps (the block is the unit at which the ledger is valid).
  void block_advance();

  EnergyLedger ledger() const;
  Vec3 angular_momentum() const;
  Vec3 momentum() const;

  const Particles& particles() const { return p_; }
  Particles& particles_mutable() { return p_; }
  std::int64_t step() const { return step_; }
  double time() const { return time_; }
  double dt() const { return cfg_.dt; }
  const SimulationConfig& config() const { return cfg_; }
  const ContactEffects& effects() const { return effects_; }
  double max_overlap() const { return max_overlap_; }
  std::int64_t max_overlap_step() const { return max_overlap_step_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  const PhaseTimes& times() const { return times_; }
  std::int64_t neighbour_builds() const { return nl_.builds; }
  const FarDebris& debris() const { return debris_; }
  double last_overlap() const { return last_totals_.max_overlap; }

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

  Particles p_;
  SimulationConfig cfg_;
  ContactEffects effects_;
  ContactKernel kernel_ = nullptr;
  NeighbourList nl_;
  ContactWorkspace ws_;
  Vec3Array force_, torque_, acc_grav_;
  gravity::Tree tree_;
  Vec3Array vel_pred_, spin_pred_; // velocities predicted at the force evaluation time (second order)
  std::vector<double> inv_mass_, inv_inertia_;
  double potential_ = 0.0, dissipated_ = 0.0, retirement_energy_ = 0.0;
  FarDebris debris_;
  std::vector<double> stale_limit2_; // per particle: neighbours_stale_distance2, infinite when retired
  ContactTotals last_totals_;
  double max_overlap_ = 0.0;
  std::int64_t max_overlap_step_ = 0;
  bool warned_overlap_ = false;
  std::vector<std::string> warnings_;
  std::int64_t step_ = 0;
  double time_ = 0.0;
  PhaseTimes times_;
};

} // namespace rubble
