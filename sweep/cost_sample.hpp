// The data of the cost model (sweep/cost_model.hpp): what a case's cost depends on, and a finished run.
#pragma once

namespace rubble::sweep {

// What a case's cost depends on, known before it runs.
struct CostFeatures {
  double particle_steps = 0; // planned: (N_t + N_p) x t_end / dt (case_cost)
  double particles = 0;      // N_t + N_p
  double gravity_every = 1;  // steps between gravity evaluations
  bool early_stop = false;   // the run may stop before t_end
};

// One finished run, as the fit sees it.
struct CostSample {
  CostFeatures features;
  double steps_fraction = 1; // steps taken / planned steps
  double core_s = 0;         // (wall - pile building) x threads
  int threads = 1;           // the run's solver threads
};

} // namespace rubble::sweep
