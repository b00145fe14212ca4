// Checkpoint/restart of the step loop (solver/integrate/checkpoint.hpp): a run checkpointed at block k,
// restored into a fresh Simulation and finished ends bit-identical to the uninterrupted run; a damaged file
// is refused.
#include "solver/contact/material.hpp"
#include "solver/integrate/checkpoint.hpp"
#include "solver/scene/pile_builder.hpp"
#include "tests/solver/study_config.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <numbers>

namespace rubble {
namespace {

namespace fs = std::filesystem;

// Two small piles about to collide, spinning: contacts with tangential history, spin and gravity all matter.
Particles scene() {
  const int n = 60;
  const double R = 1000.0, M = 2000.0 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
  const Pile pile = pile_build({n, M / n, R * std::cbrt(0.6 / n), R, 5, 0});
  Particles p = pile.particles, q = pile.particles;
  const std::size_t k = p.size();
  p.resize(2 * k);
  for (std::size_t i = 0; i < k; ++i) {
    const Vec3 x = q.pos.get(i);
    p.pos.set(i, x);
    p.pos.set(k + i, x + Vec3(2.02 * R, 0.3 * R, 0));
    p.vel.set(k + i, Vec3(-6.0, 0, 0));
    p.spin.set(i, Vec3(0, 0, 2e-4));
    for (std::size_t j : {i, k + i}) {
      p.mass[j] = q.mass[i];
      p.radius[j] = q.radius[i];
      p.body[j] = j < k ? 0 : 1;
      p.origin[j] = static_cast<std::int32_t>(i);
    }
  }
  return p;
}

SimulationConfig config(const Particles& p) {
  return study_step_config(p, {.mu_r = 0.1, .mu_t = 0.1}, 10);
}

bool same_bytes(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
bool same_bytes(const Vec3Array& a, const Vec3Array& b) {
  return same_bytes(a.x, b.x) && same_bytes(a.y, b.y) && same_bytes(a.z, b.z);
}

TEST(Checkpoint, ResumedRunIsBitIdenticalToTheUninterruptedOne) {
  const Particles start = scene();
  const SimulationConfig cfg = config(start);
  constexpr int kBlocks = 120, kCheckpointAt = 47;
  Simulation whole(start, cfg);
  for (int b = 0; b < kBlocks; ++b) whole.block_advance();
  ASSERT_GT(whole.neighbour_builds(), 1);

  const fs::path file = fs::temp_directory_path() / ("rubble_test_checkpoint_" + std::to_string(getpid()));
  {
    Simulation first(start, cfg);
    for (int b = 0; b < kCheckpointAt; ++b) first.block_advance();
    RunCheckpoint c;
    c.scene_key = "test";
    c.sim = first.state();
    checkpoint_write(file, c);
  } // the first process is gone
  Simulation second(start, cfg);
  RunCheckpoint c = checkpoint_read(file);
  EXPECT_EQ(c.scene_key, "test");
  second.state_restore(std::move(c.sim));
  EXPECT_EQ(second.step(), kCheckpointAt * cfg.gravity_every);
  for (int b = kCheckpointAt; b < kBlocks; ++b) second.block_advance();

  EXPECT_EQ(second.step(), whole.step());
  const double t1 = whole.time(), t2 = second.time();
  EXPECT_EQ(std::memcmp(&t1, &t2, sizeof(double)), 0);
  EXPECT_TRUE(same_bytes(whole.particles().pos, second.particles().pos));
  EXPECT_TRUE(same_bytes(whole.particles().vel, second.particles().vel));
  EXPECT_TRUE(same_bytes(whole.particles().spin, second.particles().spin));
  const auto e1 = whole.ledger(), e2 = second.ledger();
  EXPECT_EQ(std::memcmp(&e1, &e2, sizeof e1), 0);
  EXPECT_EQ(whole.max_overlap(), second.max_overlap());
  EXPECT_EQ(whole.neighbour_builds(), second.neighbour_builds());
  fs::remove(file);
}

TEST(Checkpoint, DamagedFileIsRefusedNamingTheReason) {
  const Particles start = scene();
  Simulation sim(start, config(start));
  sim.block_advance();
  RunCheckpoint c;
  c.sim = sim.state();
  const fs::path file =
      fs::temp_directory_path() / ("rubble_test_checkpoint_bad_" + std::to_string(getpid()));
  checkpoint_write(file, c);
  std::string bytes;
  {
    std::ifstream in(file, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  bytes[bytes.size() / 2] ^= 0x40;
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  try {
    checkpoint_read(file);
    FAIL() << "a flipped bit was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes.substr(0, 100);
  EXPECT_THROW(checkpoint_read(file), std::runtime_error);
  // A state of another run (other particle count) does not fit.
  Simulation other(scene(), config(start));
  SimulationState s = sim.state();
  s.particles.resize(3);
  EXPECT_THROW(other.state_restore(std::move(s)), SolverError);
  fs::remove(file);
}

} // namespace
} // namespace rubble
