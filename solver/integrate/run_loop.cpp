#include "solver/integrate/run_loop.hpp"

#include "solver/core/stop_signals.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <fmt/format.h>
#include <limits>

namespace rubble {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Signals during the step loop (solve_stop_signals_install): the loop polls the flag at block ends.
volatile std::sig_atomic_t g_stop_signal = 0;
volatile std::sig_atomic_t g_in_step_loop = 0;

void on_stop_signal(int sig) {
  if (!g_in_step_loop || g_stop_signal) { // not in the loop, or asked twice: the default action, now
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_stop_signal = sig;
}

// Marks the step loop for the signal handler; leaving it by any path unmarks it.
struct StepLoopScope {
  StepLoopScope() { g_in_step_loop = 1; }
  ~StepLoopScope() { g_in_step_loop = 0; }
};

// Three successive values within tol of each other.
bool converged(const std::vector<double>& rc, double tol) {
  return rc.size() == 3 && std::abs(rc[0] - rc[1]) <= tol && std::abs(rc[1] - rc[2]) <= tol &&
         std::abs(rc[0] - rc[2]) <= tol;
}

} // namespace

void solve_stop_signals_install() {
  stop_signals_handle(on_stop_signal);
}

std::string run_loop(Simulation& sim, SolveLoopState& loop, const RunLoopSchedule& s,
                     const RunLoopActions& act, ProgressLine& progress) {
  const bool checkpointing = s.checkpoint_every_steps > 0 || s.checkpoint_every_s > 0;
  std::int64_t last_checkpoint_step = sim.step();
  auto last_checkpoint_time = Clock::now();
  const auto checkpoint = [&] {
    ++loop.checkpoints;
    act.checkpoint();
    last_checkpoint_step = sim.step();
    last_checkpoint_time = Clock::now();
  };
  const StepLoopScope in_loop;
  bool nan_injected = false;
  while (sim.time() < s.t_end) {
    sim.block_advance();
    progress.update(sim.time(), sim.step());
    if (s.snapshot_every > 0 && sim.step() - loop.last_snapshot >= s.snapshot_every) {
      act.snapshot();
      loop.last_snapshot = sim.step();
    }
    if (s.outcome_every_tdyn > 0.0 && sim.time() >= loop.next_record) {
      loop.next_record += s.outcome_every_tdyn * s.t_dyn;
      const auto tc = Clock::now();
      loop.history_t.push_back(sim.time());
      loop.history_m.push_back(act.outcome());
      loop.t_outcome += seconds_since(tc);
    }
    if (s.early_stop && sim.time() >= loop.next_check) {
      loop.next_check += s.early_stop_check_tdyn * s.t_dyn;
      const auto tc = Clock::now();
      loop.recent.push_back(act.outcome());
      loop.t_outcome += seconds_since(tc);
      if (loop.recent.size() > 3) loop.recent.erase(loop.recent.begin());
      if (converged(loop.recent, s.early_stop_tol)) return "converged";
    }
    const int stop_signal = g_stop_signal;
    const bool due =
        (s.checkpoint_every_steps > 0 && sim.step() - last_checkpoint_step >= s.checkpoint_every_steps) ||
        (s.checkpoint_every_s > 0 && seconds_since(last_checkpoint_time) >= s.checkpoint_every_s);
    if ((checkpointing && due) || stop_signal) {
      checkpoint();
      if (s.halt_after_checkpoints > 0 && loop.checkpoints >= s.halt_after_checkpoints) {
        act.snapshots_close();
        throw RunStopped(
            fmt::format("stopped after checkpoint {} at step {} (test option)", loop.checkpoints, sim.step()),
            75);
      }
    }
    if (stop_signal) {
      act.snapshots_close();
      throw RunStopped(fmt::format("stopped by signal {} at step {} (t = {:.6g} s); state saved in {}: "
                                   "`rubble solve ... --resume` continues",
                                   stop_signal, sim.step(), sim.time(), act.checkpoint_path),
                       128 + stop_signal);
    }
    if (s.nan_at_step > 0 && !nan_injected && sim.step() >= s.nan_at_step) {
      sim.particles_mutable().vel.x[0] = std::numeric_limits<double>::quiet_NaN();
      nan_injected = true;
    }
  }
  return "t_end";
}

} // namespace rubble
