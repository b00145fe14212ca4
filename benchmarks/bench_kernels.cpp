// Contact kernel, neighbour-list build and integrator block on packed configurations (bench_pack.hpp: a
// jittered FCC ball with the reference scene's particles and material). Arguments: {N, threads}.
// Counters: particle-steps/s (N per step, as a rate) and contacts per particle. Run (docs/performance.md):
//   build/benchmarks/bench_kernels --benchmark_filter='Contacts|Neighbour|Block' --benchmark_repetitions=3
#include "benchmarks/bench_pack.hpp"
#include "solver/contact/contacts.hpp"
#include "solver/contact/neighbours.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/gravity/gravity_cost.hpp"
#include "solver/integrate/simulation.hpp"

#include <benchmark/benchmark.h>

namespace {

using rubble::bench::Pack;
using rubble::bench::PackOrder;
using rubble::bench::PackThreads;

void counters_set(benchmark::State& state, double particles_per_iteration, double contacts_per_particle) {
  state.counters["particle-steps/s"] =
      benchmark::Counter(particles_per_iteration, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["contacts/p"] = contacts_per_particle;
}

// One contact evaluation on a fixed configuration (the tangential history still advances every call).
void contacts_bench(benchmark::State& state, double mu_s, PackOrder order, const rubble::ContactLaw& law = {},
                    double spin_sd = 0.0) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const Pack pack = rubble::bench::pack_make(n, order, 1, mu_s, law, spin_sd);
  const PackThreads threads(static_cast<int>(state.range(1)));
  const rubble::ContactEffects effects = rubble::contact_effects_for(pack.material, pack.particles.mass);
  const rubble::ContactKernel kernel = rubble::contacts_kernel_select(effects);
  rubble::NeighbourList nl;
  nl.skin = 0.2 * pack.particles.radius[0];
  nl.keep_tangential = effects.tangential;
  rubble::neighbours_build(nl, pack.particles);
  rubble::ContactWorkspace ws;
  rubble::Vec3Array force, torque;
  rubble::ContactTotals tot;
  for (auto _ : state) {
    tot = kernel(pack.particles, pack.particles.vel, pack.particles.spin, nl, pack.material, pack.dt, ws,
                 force, torque);
    benchmark::DoNotOptimize(force.x.data());
  }
  counters_set(state, static_cast<double>(n),
               2.0 * static_cast<double>(tot.n_contacts) / static_cast<double>(n));
  state.counters["pairs/p"] = static_cast<double>(nl.pairs()) / static_cast<double>(n);
}

void BM_ContactsTangential(benchmark::State& state) {
  contacts_bench(state, 0.5, PackOrder::Lattice);
}
// The Coulomb law (Cundall-Strack, clamped normal force, no spring turn): the kernel's cost up to physics
// version 2, on the same pack.
void BM_ContactsTangentialCoulomb(benchmark::State& state) {
  contacts_bench(state, 0.5, PackOrder::Lattice, rubble::ContactLaw::coulomb());
}
// The study's law with every particle spinning (1e-3 rad/s per component, a 1.7 h period: a fast rotator's
// order), so every live spring is turned about its normal each step.
void BM_ContactsTangentialSpinning(benchmark::State& state) {
  contacts_bench(state, 0.5, PackOrder::Lattice, {}, 1e-3);
}
void BM_ContactsNormalOnly(benchmark::State& state) {
  contacts_bench(state, 0.0, PackOrder::Lattice);
}
// Particles in random memory order (as the collapse builder leaves a pile): the cost of poor locality.
void BM_ContactsTangentialRandomOrder(benchmark::State& state) {
  contacts_bench(state, 0.5, PackOrder::Random);
}
// Particles sorted along a Morton curve: what re-sorting at neighbour-list rebuilds would give.
void BM_ContactsTangentialMortonOrder(benchmark::State& state) {
  contacts_bench(state, 0.5, PackOrder::Morton);
}

// A full rebuild of the Verlet list (cell hashing, pair search, history carried over).
void BM_NeighbourBuild(benchmark::State& state) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  const Pack pack = rubble::bench::pack_make(n);
  const PackThreads threads(static_cast<int>(state.range(1)));
  rubble::NeighbourList nl;
  nl.skin = 0.2 * pack.particles.radius[0];
  nl.keep_tangential = true;
  for (auto _ : state) {
    rubble::neighbours_build(nl, pack.particles);
    benchmark::DoNotOptimize(nl.partner.data());
  }
  state.counters["builds/s"] = benchmark::Counter(1.0, benchmark::Counter::kIsRate);
  state.counters["pairs/p"] = static_cast<double>(nl.pairs()) / static_cast<double>(n);
}

// Simulation::block_advance: 10 contact steps per block (kicks, drift, staleness check and rebuilds,
// contacts, health checks), gravity off or once per block; time per step = reported time / 10. Gravity as the
// solver chooses by default: the cost model's choice for the dispatched target (gravity_cost.hpp), tree at
// theta 0.5. The pack evolves over the
// iterations (it relaxes and, without gravity, slowly expands), as a real run does.
void block_bench(benchmark::State& state, bool gravity_on) {
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  Pack pack = rubble::bench::pack_make(n);
  const PackThreads threads(static_cast<int>(state.range(1)));
  rubble::SimulationConfig cfg;
  cfg.material = pack.material;
  cfg.dt = pack.dt;
  cfg.gravity_on = gravity_on;
  cfg.gravity_every = 10;
  cfg.gravity.method = rubble::gravity::gravity_method_choose(n, -1, rubble::simd::target_name()).method;
  rubble::Simulation sim(std::move(pack.particles), cfg);
  // Phase times and builds since the start of the timed loop (the constructor's first build excluded).
  const rubble::PhaseTimes t0 = sim.times();
  const std::int64_t builds0 = sim.neighbour_builds();
  for (auto _ : state) sim.block_advance();
  state.counters["particle-steps/s"] =
      benchmark::Counter(10.0 * static_cast<double>(n), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["builds/kstep"] =
      1e3 * static_cast<double>(sim.neighbour_builds() - builds0) / static_cast<double>(sim.step());
  const rubble::PhaseTimes& t = sim.times();
  const double contacts = t.contacts - t0.contacts, gravity = t.gravity - t0.gravity,
               neighbours = t.neighbours - t0.neighbours, integrate = t.integrate - t0.integrate;
  const double total = contacts + gravity + neighbours + integrate;
  state.counters["frac_contacts"] = contacts / total;
  state.counters["frac_gravity"] = gravity / total;
  state.counters["frac_neighbours"] = neighbours / total;
  state.counters["frac_integrate"] = integrate / total;
}

void BM_BlockGravityOff(benchmark::State& state) {
  block_bench(state, false);
}
void BM_BlockGravityEvery10(benchmark::State& state) {
  block_bench(state, true);
}

BENCHMARK(BM_ContactsTangential)
    ->ArgsProduct({{1100, 11000, 100000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ContactsTangentialCoulomb)
    ->ArgsProduct({{1100, 11000, 100000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ContactsTangentialSpinning)
    ->ArgsProduct({{1100, 11000, 100000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ContactsNormalOnly)
    ->ArgsProduct({{1100, 11000, 100000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ContactsTangentialRandomOrder)
    ->ArgsProduct({{1100, 11000, 100000}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ContactsTangentialMortonOrder)
    ->ArgsProduct({{1100, 11000, 100000}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_NeighbourBuild)
    ->ArgsProduct({{1100, 11000, 100000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_BlockGravityOff)
    ->ArgsProduct({{1100, 11000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_BlockGravityEvery10)
    ->ArgsProduct({{1100, 11000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

} // namespace
