// Far-flung debris (solver/integrate/far_debris.hpp): which particles are retired, what a retired particle
// still feels, the conservation laws of the modified system, the neighbour list without it, checkpoints.
#include "solver/contact/material.hpp"
#include "solver/contact/neighbours.hpp"
#include "solver/integrate/checkpoint.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/scene/pile_builder.hpp"
#include "tests/solver/study_config.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <gtest/gtest.h>
#include <numbers>

namespace rubble {
namespace {

constexpr double kR = 1000.0; // pile radius, m

const Pile& pile() {
  static const Pile p = [] {
    const int n = 200;
    const double M = 2000.0 * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
    return pile_build({n, M / n, kR * std::cbrt(0.6 / n), kR, 11, 0});
  }();
  return p;
}

// The pile at rest plus five test particles at 3.5 R (retirement distance 3 R): A escapes (outward at twice
// the escape speed), B is bound (outward at half of it), C falls in fast, D and E escape together but press
// on each other (a contact force).
enum Probe : std::size_t { A = 200, B, C, D, E };

Particles scene() {
  Particles p = pile().particles;
  const std::size_t n0 = p.size();
  const double m = p.mass[0], r = p.radius[0], M = p.total_mass();
  const double d = 3.5 * kR, v_esc = std::sqrt(2.0 * gravity::G * M / d);
  p.resize(n0 + 5);
  for (std::size_t i = 0; i < n0; ++i) {
    p.pos.set(i, pile().particles.pos.get(i));
    p.mass[i] = m;
    p.radius[i] = pile().particles.radius[i];
  }
  const Vec3 ex(1, 0, 0), ey(0, 1, 0), ez(0, 0, 1);
  p.pos.set(A, d * ex);
  p.vel.set(A, 2.0 * v_esc * ex);
  p.pos.set(B, -d * ex);
  p.vel.set(B, -0.5 * v_esc * ex);
  p.pos.set(C, d * ey);
  p.vel.set(C, -2.0 * v_esc * ey);
  p.pos.set(D, d * ez);
  p.pos.set(E, d * ez + (2.0 * r - 0.005 * r) * ex); // overlapping by 0.5% of r
  p.vel.set(D, 2.0 * v_esc * ez);
  p.vel.set(E, 2.0 * v_esc * ez);
  for (std::size_t i = n0; i < n0 + 5; ++i) {
    p.mass[i] = m;
    p.radius[i] = r;
  }
  return p;
}

SimulationConfig config(const Particles& p, double retire_beyond) {
  SimulationConfig cfg = study_step_config(p, {.eps_n = 0.8, .mu_s = 0.5}, 5);
  cfg.retire_beyond = retire_beyond;
  return cfg;
}

TEST(FarDebris, RetiresOnlyWhatHasEscapedForGood) {
  Simulation sim(scene(), config(scene(), 3.0 * kR));
  sim.block_advance();
  const auto& retired = sim.debris().retired();
  ASSERT_EQ(retired.size(), scene().size());
  EXPECT_EQ(retired[A], 1);
  EXPECT_EQ(retired[B], 0) << "bound";
  EXPECT_EQ(retired[C], 0) << "falling in";
  EXPECT_EQ(retired[D], 0) << "in contact";
  EXPECT_EQ(retired[E], 0) << "in contact";
  for (std::size_t i = 0; i < A; ++i) ASSERT_EQ(retired[i], 0) << "pile particle " << i;
  EXPECT_EQ(sim.debris().retired_count(), 1u);
  ASSERT_EQ(sim.debris().events().size(), 1u);
  EXPECT_EQ(sim.debris().events()[0].count, 1);
  EXPECT_EQ(sim.debris().events()[0].step, sim.step());
}

TEST(FarDebris, AGrainBesideAMovingRemnantStays) {
  // Hit-and-run: the pile moves at +2 m/s, a lighter copy (half-mass grains) at -2 m/s 10 R away, so the
  // active centre of mass sits 3.3 R from the pile and moves at 2/3 m/s. A grain at rest beside the pile,
  // 3.5 R out on the far side, recedes from that centre, unbound from the whole mass (4/3 m/s of relative
  // speed at 6.8 R; escape takes 0.5 m/s), yet it rides with the pile: the pile's frame keeps it. So do the
  // lighter copy's loose surface grains (no contact force at that instant), unbound from the pile but not
  // from their own remnant.
  const Particles& one = pile().particles;
  const std::size_t n0 = one.size();
  Particles p;
  p.resize(2 * n0 + 1);
  const Vec3 shift(-10.0 * kR, 0, 0), v(2.0, 0, 0);
  for (std::size_t i = 0; i < n0; ++i) {
    p.pos.set(i, one.pos.get(i));
    p.vel.set(i, v);
    p.pos.set(n0 + i, one.pos.get(i) + shift);
    p.vel.set(n0 + i, -v);
    p.mass[i] = one.mass[i];
    p.mass[n0 + i] = 0.5 * one.mass[i];
    p.radius[i] = p.radius[n0 + i] = one.radius[i];
  }
  const std::size_t grain = 2 * n0;
  p.pos.set(grain, Vec3(3.5 * kR, 0, 0));
  p.vel.set(grain, v);
  p.mass[grain] = one.mass[0];
  p.radius[grain] = one.radius[0];
  Simulation sim(p, config(p, 3.0 * kR));
  sim.block_advance();
  EXPECT_EQ(sim.debris().retired()[grain], 0);
  EXPECT_EQ(sim.debris().retired_count(), 0u);
}

TEST(FarDebris, OffRetiresNothing) {
  Simulation sim(scene(), config(scene(), 0.0));
  for (int k = 0; k < 20; ++k) sim.block_advance();
  EXPECT_TRUE(sim.debris().retired().empty());
  EXPECT_EQ(sim.debris().retired_count(), 0u);
}

TEST(FarDebris, RetiredParticleFollowsTheFullTrajectory) {
  // A retired particle moves under the active mass's monopole. At 3.5-4 R from a nearly round pile the
  // dropped terms (quadrupole ~ (R/d)^2 of the pile's small asphericity, the four other probes' pulls) are
  // below 1e-3 of the monopole, so over 2000 steps its path departs from the exact one by far less than
  // 1e-3 of the distance it travelled.
  Simulation with(scene(), config(scene(), 3.0 * kR)), without(scene(), config(scene(), 0.0));
  while (with.step() < 2000) {
    with.block_advance();
    without.block_advance();
  }
  ASSERT_EQ(with.debris().retired()[A], 1);
  const Vec3 travelled = without.particles().pos.get(A) - scene().pos.get(A);
  const Vec3 diff = with.particles().pos.get(A) - without.particles().pos.get(A);
  EXPECT_GT(travelled.norm(), 10.0);
  EXPECT_LT(diff.norm(), 1e-3 * travelled.norm());
}

TEST(FarDebris, ConservationLawsHoldWithRetiredParticles) {
  // The monopole pull and its reaction are equal, opposite and along the line of centres, so they conserve
  // momentum and angular momentum exactly; what remains is the mixed-precision direct sum's (float pair
  // terms, ~1e-6 relative per pair, not exactly antisymmetric): the 1e-8 bound of the step-loop tests
  // (test_simulation). The ledger (with the energy moved out of the sum at retirement) closes to the
  // integrator's accuracy: 2e-4 under the Coulomb law, 1.1e-3 under the study's, whose unclamped normal force
  // drops from a pull to zero inside the step where a pair parts (a first-order error: 7.4e-4 at 60 steps per
  // contact, 1.5e-4 at 120, measured here). 2e-3 bounds it.
  Simulation sim(scene(), config(scene(), 3.0 * kR));
  const Vec3 P0 = sim.momentum(), L0 = sim.angular_momentum();
  const auto e0 = sim.ledger();
  double p_scale = 0.0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    p_scale += sim.particles().mass[i] * sim.particles().vel.get(i).norm();
  while (sim.step() < 4000) sim.block_advance();
  ASSERT_GE(sim.debris().retired_count(), 1u);
  EXPECT_NE(sim.ledger().retirement, 0.0);
  EXPECT_LT((sim.momentum() - P0).norm() / p_scale, 1e-8);
  EXPECT_LT((sim.angular_momentum() - L0).norm() / L0.norm(), 1e-8);
  EXPECT_LT(std::abs(sim.ledger().total() - e0.total()) / (e0.kinetic + e0.rotational), 2e-3);
}

TEST(FarDebris, FarFieldForcesMatchTheDirectSum) {
  // The pile active, the five probes (3.5 R out) retired: each side's far-field forces against the exact
  // pair sums. Measured here: retired accelerations within 1.0-1.7e-3 of exact (3.3-6.4e-3 with the monopole
  // alone, so the 3e-3 bound needs the quadrupole term); the pile's mean pull (the uniform reaction) within
  // 2.3e-3; the tidal part (pull minus its mean) with an rms error of 0.57 of itself (1.0 without the tidal
  // term: the bound 0.7 needs it). The tidal error is large because the probes are only 2.5 R from the pile's
  // near edge, where the next order of the expansion is ~(3/2) y/d ~ 0.4 of the first.
  const Particles p = scene();
  const std::size_t n = p.size();
  std::vector<std::uint8_t> flags(n);
  for (std::size_t i = 0; i < n; ++i) flags[i] = i >= A;
  FarDebris debris(3.0 * kR, n);
  debris.restore(flags, {});
  gravity::Options opt;
  opt.method = gravity::Method::Direct;
  opt.softening = 2.0 * p.radius[0];
  gravity::Tree tree;
  Vec3Array acc;
  debris.gravity(p, opt, tree, acc);
  // Exact: Newton between retired and active (no pair is closer than the softening length).
  const auto pull = [&](std::size_t on, std::size_t from) {
    const Vec3 d = p.pos.get(from) - p.pos.get(on);
    return Vec3(gravity::G * p.mass[from] / std::pow(d.norm(), 3) * d);
  };
  for (std::size_t i = A; i <= E; ++i) {
    Vec3 exact = Vec3::Zero();
    for (std::size_t j = 0; j < A; ++j) exact += pull(i, j);
    EXPECT_LT((acc.get(i) - exact).norm(), 3e-3 * exact.norm()) << "retired " << i;
  }
  Vec3Array pos_active;
  pos_active.resize(A);
  std::vector<double> mass_active(p.mass.begin(), p.mass.begin() + A);
  for (std::size_t j = 0; j < A; ++j) pos_active.set(j, p.pos.get(j));
  Vec3Array acc_active;
  gravity::direct_compute(pos_active, mass_active, opt.softening, acc_active);
  // The tidal part: the pull minus its mass-weighted mean over the pile.
  std::vector<Vec3> exact(A, Vec3::Zero()), modelled(A);
  Vec3 mean_exact = Vec3::Zero(), mean_modelled = Vec3::Zero();
  double mass = 0.0;
  for (std::size_t j = 0; j < A; ++j) {
    for (std::size_t i = A; i <= E; ++i) exact[j] += pull(j, i);
    modelled[j] = acc.get(j) - acc_active.get(j);
    mean_exact += p.mass[j] * exact[j];
    mean_modelled += p.mass[j] * modelled[j];
    mass += p.mass[j];
  }
  mean_exact /= mass;
  mean_modelled /= mass;
  EXPECT_LT((mean_modelled - mean_exact).norm(), 3e-3 * mean_exact.norm());
  double err2 = 0.0, tide2 = 0.0;
  for (std::size_t j = 0; j < A; ++j) {
    const Vec3 tide = exact[j] - mean_exact;
    err2 += (modelled[j] - mean_modelled - tide).squaredNorm();
    tide2 += tide.squaredNorm();
  }
  EXPECT_LT(std::sqrt(err2 / tide2), 0.7) << "rms";
}

TEST(FarDebris, NeighbourListLeavesSkippedParticlesOut) {
  Particles p = scene();
  NeighbourList all, some;
  all.skin = some.skin = 0.2 * p.radius[0];
  neighbours_build(all, p);
  std::vector<std::uint8_t> skip(p.size(), 0);
  skip[D] = 1; // D and E overlap: their pair must go
  skip[3] = 1; // a pile particle with neighbours
  neighbours_build(some, p, skip);
  ASSERT_EQ(some.row_start.size(), p.size() + 1);
  const auto has_pair = [](const NeighbourList& nl, std::size_t i) {
    for (std::size_t a = 0; a + 1 < nl.row_start.size(); ++a)
      for (auto k = nl.row_start[a]; k < nl.row_start[a + 1]; ++k)
        if (a == i || static_cast<std::size_t>(nl.partner[k]) == i) return true;
    return false;
  };
  EXPECT_TRUE(has_pair(all, D));
  EXPECT_TRUE(has_pair(all, 3));
  EXPECT_FALSE(has_pair(some, D));
  EXPECT_FALSE(has_pair(some, 3));
  // Every other pair is kept.
  std::size_t pairs_with_skipped = 0;
  for (std::size_t a = 0; a + 1 < all.row_start.size(); ++a)
    for (auto k = all.row_start[a]; k < all.row_start[a + 1]; ++k)
      pairs_with_skipped += skip[a] || skip[all.partner[k]];
  EXPECT_EQ(some.pairs(), all.pairs() - pairs_with_skipped);
}

bool same_bytes(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(FarDebris, CheckpointCarriesTheRetiredParticles) {
  // Saved after a retirement, written to a file, read and restored into a fresh Simulation: the rest of the
  // run is bit-identical to the uninterrupted one (retired flags, events and the ledger term included).
  const auto cfg = config(scene(), 3.0 * kR);
  Simulation a(scene(), cfg);
  while (a.step() < 500) a.block_advance();
  ASSERT_GE(a.debris().retired_count(), 1u); // A at once; D and E once they have separated
  const auto path = std::filesystem::temp_directory_path() / "rubble_far_debris_checkpoint.bin";
  checkpoint_write(path, RunCheckpoint{"scene", 1, "test", a.state(), {}});
  Simulation b(scene(), cfg);
  b.state_restore(checkpoint_read(path).sim);
  std::filesystem::remove(path);
  EXPECT_EQ(b.debris().retired(), a.debris().retired());
  ASSERT_EQ(b.debris().events().size(), a.debris().events().size());
  EXPECT_EQ(b.debris().events().back().step, a.debris().events().back().step);
  while (a.step() < 1500) {
    a.block_advance();
    b.block_advance();
  }
  EXPECT_TRUE(same_bytes(a.particles().pos.x, b.particles().pos.x));
  EXPECT_TRUE(same_bytes(a.particles().vel.z, b.particles().vel.z));
  EXPECT_EQ(a.ledger().retirement, b.ledger().retirement);
  EXPECT_EQ(a.debris().retired(), b.debris().retired());
}

} // namespace
} // namespace rubble
