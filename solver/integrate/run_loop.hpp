// The block loop of one run and its control between blocks (docs/solver.md): snapshots, the outcome
// history, the early stop, checkpoints and stop signals, each at its own cadence, over the loop state a
// checkpoint carries (SolveLoopState).
#pragma once

#include "solver/integrate/checkpoint.hpp"
#include "solver/integrate/progress.hpp"
#include "solver/integrate/simulation.hpp"

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

namespace rubble {

// The run stopped before its end on request (SIGTERM/SIGINT, or the test option), its state saved in
// DIR/checkpoint.bin: `rubble solve --resume` continues it. exit_code: 128 + signal, or 75 for the test stop.
struct RunStopped : std::runtime_error {
  RunStopped(const std::string& what, int code) : std::runtime_error(what), exit_code(code) {}
  int exit_code;
};

// SIGTERM and SIGINT during the step loop: finish the block, write a checkpoint, keep the snapshots, exit
// (RunStopped). Outside the loop (piles, output) the signal keeps its default action.
void solve_stop_signals_install();

// When the loop acts, in simulated time (s), steps and wall seconds.
struct RunLoopSchedule {
  double t_end = 0, t_dyn = 0;
  std::int64_t snapshot_every = 0; // steps; 0: no snapshots
  double outcome_every_tdyn = 0;   // the outcome history; 0: none
  bool early_stop = false;         // stop once three successive checks agree within early_stop_tol
  double early_stop_check_tdyn = 0, early_stop_tol = 0;
  std::int64_t checkpoint_every_steps = 0; // 0: not by steps
  double checkpoint_every_s = 0;           // wall seconds; 0: not by time
  int halt_after_checkpoints = 0;          // TEST ONLY: RunStopped (exit 75) after this many checkpoints
  // TEST ONLY: a NaN put into particle 0's velocity at the first block end at or after this step, so the
  // tests of a failed run (exit 3, failed.h5, the runner's record) need no physics that happens to explode.
  // $RUBBLE_TEST_NAN_AT_STEP (an environment variable, so it reaches a campaign's solves too).
  std::int64_t nan_at_step = 0;
};

// What the loop asks of the run around it.
struct RunLoopActions {
  std::function<double()> outcome;       // M_LR/M_tot of the current state
  std::function<void()> snapshot;        // append the current state to the series
  std::function<void()> checkpoint;      // write loop and simulation state (loop.checkpoints counted)
  std::function<void()> snapshots_close; // commit the series before a stop
  std::string checkpoint_path;           // named in the stop message
};

// Advances block by block until t_end or the early stop; returns the stop reason, "t_end" or "converged".
// Throws RunStopped on a stop signal (after a checkpoint) and lets SolverError through.
std::string run_loop(Simulation& sim, SolveLoopState& loop, const RunLoopSchedule& schedule,
                     const RunLoopActions& actions, ProgressLine& progress);

} // namespace rubble
