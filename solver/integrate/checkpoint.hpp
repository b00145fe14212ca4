// Checkpoint files of one run (`rubble solve --checkpoint-every`, `--resume`; docs/solver.md).
//
// A checkpoint holds the simulation state at a block boundary (SimulationState) and the solve loop's own
// bookkeeping (initial ledger and angular momentum, early-stop history, snapshot and checkpoint counters), so
// a resumed run ends bit-identical to an uninterrupted one at the same thread count.
//
// Format (version kCheckpointFormat): the 8 bytes "RBLCKPT\n", u32 format version, u32 byte-order mark
// 0x01020304 (files are native little-endian; another order is refused), u64 section count, then sections:
// u32 name length, name, u8 type (1 f64, 2 i64, 3 i32, 4 u8, 5 text), u64 element count, the elements; last
// an u64 XXH3-64 of everything before it. Sections are found by name, so a new field is a new section:
// readers of an older file see it missing and use the default, no version bump needed. Bump the version only
// when a section changes meaning; a reader refuses a newer version.
#pragma once

#include "solver/integrate/simulation.hpp"

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace rubble {

constexpr std::uint32_t kCheckpointFormat = 1;

// solve_run's loop state between blocks (solver/solve.cpp).
struct SolveLoopState {
  EnergyLedger e0;        // ledger at step 0 (drifts are against it)
  Vec3 L0 = Vec3::Zero(); // angular momentum at step 0
  double e_scale = 0, l_scale = 0;
  std::vector<double> recent;               // last early-stop M_LR/M_tot values
  double next_check = 0;                    // next early-stop check, s
  std::vector<double> history_t, history_m; // outcome history (outcome_every_tdyn): time (s), M_LR/M_tot
  double next_record = 0;                   // next outcome-history record, s
  std::int64_t last_snapshot = 0;
  std::int64_t snapshots_written = 0;
  double t_outcome = 0;         // s spent in early-stop checks and outcome-history records
  double wall_before_s = 0;     // wall time of the sessions before this one
  std::int64_t checkpoints = 0; // checkpoints written so far
};

struct RunCheckpoint {
  std::string scene_key; // checkpoint_scene_key of the scene: a checkpoint resumes only its own scene
  std::int64_t threads = 0;
  std::string code_version;
  SimulationState sim;
  SolveLoopState loop;
};

// Writes atomically (solver/io/atomic_file.hpp). Throws std::runtime_error naming the path.
void checkpoint_write(const std::filesystem::path& path, const RunCheckpoint& c);

// Reads and verifies (magic, version, byte order, checksum, sizes). Throws std::runtime_error naming the path
// and the reason.
RunCheckpoint checkpoint_read(const std::filesystem::path& path);

} // namespace rubble
