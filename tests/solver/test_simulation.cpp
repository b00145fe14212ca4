// The step loop on whole piles: conservation laws, the energy ledger, r-RESPA gravity kicks, health checks,
// determinism.
#include "solver/contact/material.hpp"
#include "solver/gravity/gravity.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/scene/pile_builder.hpp"
#include "tests/solver/study_config.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

namespace rubble {
namespace {

constexpr double kDensity = 2000.0;

const Pile& pile() {
  static const Pile p = [] {
    const int n = 200;
    const double R = 1000.0, M = kDensity * 4.0 / 3.0 * std::numbers::pi * R * R * R;
    return pile_build({n, M / n, R * std::cbrt(0.6 / n), R, 11, 0});
  }();
  return p;
}

SimulationConfig study_config(const Particles& p, double eps_n, double mu_s, int gravity_every = 1) {
  return study_step_config(p, {.eps_n = eps_n, .mu_s = mu_s}, gravity_every);
}

// The pile spinning rigidly about +z at a period of 4 h.
Particles spinning(const Particles& in, double period_h) {
  Particles p = in;
  const Vec3 w(0, 0, 2.0 * std::numbers::pi / (period_h * 3600.0));
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vel.set(i, w.cross(p.pos.get(i)));
    p.spin.set(i, w);
  }
  return p;
}

TEST(Simulation, SpinningPileConservesAngularMomentum) {
  Simulation sim(spinning(pile().particles, 4.0), study_config(pile().particles, 0.8, 0.5));
  const Vec3 L0 = sim.angular_momentum();
  const auto e0 = sim.ledger();
  while (sim.step() < 10000) sim.block_advance();
  // Contacts conserve L exactly by construction (lever arms sum to the centre distance) and direct gravity is
  // pairwise antisymmetric, so only round-off remains: 1e-8 (the bound) leaves a wide margin.
  EXPECT_LT((sim.angular_momentum() - L0).norm() / L0.norm(), 1e-8);
  const auto e1 = sim.ledger();
  // The ledger closes to 1e-3 of the kinetic energy scale (here the rotational kinetic energy of the pile).
  const double ke_scale = e0.kinetic + e0.rotational;
  EXPECT_LT(std::abs(e1.total() - e0.total()) / ke_scale, 1e-3);
}

TEST(Simulation, ElasticFrictionlessPileConservesEnergy) {
  // eps = 1, no friction: nothing dissipates; energy is conserved to integrator accuracy.
  Simulation sim(spinning(pile().particles, 4.0), study_config(pile().particles, 1.0, 0.0));
  const auto e0 = sim.ledger();
  while (sim.step() < 5000) sim.block_advance();
  const auto e1 = sim.ledger();
  EXPECT_EQ(e1.dissipated, 0.0);
  EXPECT_LT(std::abs(e1.total() - e0.total()) / (e0.kinetic + e0.rotational), 1e-3);
}

TEST(Simulation, GravityEveryTenKeepsConservation) {
  // r-RESPA with gravity every 10 steps: the outer kicks are symplectic too, so the same bounds as every step
  // hold (granular piles are chaotic, so trajectories themselves are not compared).
  Simulation sim(spinning(pile().particles, 4.0), study_config(pile().particles, 0.8, 0.5, 10));
  const Vec3 L0 = sim.angular_momentum();
  const auto e0 = sim.ledger();
  while (sim.step() < 10000) sim.block_advance();
  EXPECT_LT((sim.angular_momentum() - L0).norm() / L0.norm(), 1e-8);
  EXPECT_LT(std::abs(sim.ledger().total() - e0.total()) / (e0.kinetic + e0.rotational), 1e-3);
}

TEST(Simulation, SameInputSameOutput) {
  Simulation a(spinning(pile().particles, 4.0), study_config(pile().particles, 0.8, 0.5));
  Simulation b(spinning(pile().particles, 4.0), study_config(pile().particles, 0.8, 0.5));
  for (int k = 0; k < 300; ++k) {
    a.block_advance();
    b.block_advance();
  }
  for (std::size_t i = 0; i < pile().particles.size(); ++i)
    ASSERT_EQ(a.particles().pos.x[i], b.particles().pos.x[i]);
}

TEST(Simulation, ExcessiveOverlapStopsWithNamedError) {
  // Two particles thrown together far faster than the springs were sized for.
  Particles p;
  p.resize(2);
  for (int i = 0; i < 2; ++i) {
    p.mass[i] = 1e9;
    p.radius[i] = 50.0;
  }
  p.pos.set(0, {-51, 0, 0});
  p.pos.set(1, {51, 0, 0});
  p.vel.set(0, {500, 0, 0});
  p.vel.set(1, {-500, 0, 0});
  SimulationConfig cfg = study_config(p, 0.8, 0.5);
  cfg.gravity_on = false;
  Simulation sim(p, cfg);
  try {
    for (int k = 0; k < 10000; ++k) sim.block_advance();
    FAIL() << "no error";
  } catch (const SolverError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("particles 0 and 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("at step"), std::string::npos) << msg;
  }
}

TEST(Simulation, NonFiniteStateStopsWithNamedError) {
  Particles p = pile().particles;
  p.vel.x[17] = std::nan("");
  Simulation sim(p, study_config(p, 0.8, 0.5));
  try {
    sim.block_advance();
    FAIL() << "no error";
  } catch (const SolverError& e) {
    EXPECT_NE(std::string(e.what()).find("particle 17"), std::string::npos) << e.what();
  }
}

} // namespace
} // namespace rubble

#include "benchmarks/bench_pack.hpp"
#include "solver/core/parallel.hpp"

#include <omp.h>

namespace rubble {
namespace {

// Above kParallelMinParticles the kernels split work between threads; the per-thread force buffers are summed
// in a fixed order, so a thread count gives bit-identical runs, and a different thread count changes only the
// order of floating-point sums.
TEST(Simulation, ThreadCountChangesOnlyRoundOff) {
  const bench::Pack pack = bench::pack_make(5000);
  ASSERT_GE(pack.particles.size(), kParallelMinParticles);
  SimulationConfig cfg;
  cfg.material = pack.material;
  cfg.dt = pack.dt;
  cfg.gravity.method = gravity::Method::Tree;
  cfg.gravity_every = 10;
  auto run = [&](int threads) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(threads);
    Simulation sim(pack.particles, cfg);
    while (sim.step() < 200) sim.block_advance();
    omp_set_num_threads(saved);
    return sim.particles().pos;
  };
  const Vec3Array one = run(1), two = run(2), two_again = run(2);
  const double r = pack.particles.radius[0];
  double worst = 0.0;
  for (std::size_t i = 0; i < one.size(); ++i) {
    ASSERT_EQ(two.x[i], two_again.x[i]) << i; // same thread count: bit-identical
    worst = std::max(worst, (one.get(i) - two.get(i)).norm());
  }
  std::cout << "MEASURED threads 1 vs 2 after 200 steps: max position difference " << worst / r << " r\n";
  // Round-off (1e-16 relative) grows through the contact network over 200 steps but stays far below a
  // micro-radius: 1e-9 r bounds it with orders of magnitude to spare.
  EXPECT_LT(worst, 1e-9 * r);
}

} // namespace
} // namespace rubble
