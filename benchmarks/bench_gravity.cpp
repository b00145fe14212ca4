// Self-gravity kernels: tree build, tree walk (theta 0.5) and direct summation on a uniform random ball
// shaped like the solver's bodies (R = 1000 m, h = 2 r, r = R (0.6/N)^(1/3)). Arguments: {N, threads}. Run:
// build/benchmarks/bench_kernels --benchmark_filter=Gravity
#include "solver/core/morton.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/gravity/gravity.hpp"

#include <benchmark/benchmark.h>
#include <cmath>
#include <omp.h>
#include <random>
#include <vector>

namespace {

// RUBBLE_SIMD=AVX2 (etc.) measures another compiled target; the dispatched one is in the JSON context.
const bool simd_chosen = [] {
  rubble::simd::target_from_environment();
  benchmark::AddCustomContext("simd_target", rubble::simd::target_name());
  return true;
}();

using rubble::Vec3;
using rubble::Vec3Array;
namespace gravity = rubble::gravity;

struct BenchBall {
  Vec3Array pos;
  std::vector<double> mass;
  gravity::Options opt;
};

BenchBall bench_ball(std::size_t n) {
  BenchBall b;
  const double radius = 1000.0;
  b.opt.theta = 0.5;
  b.opt.softening = 2.0 * radius * std::cbrt(0.6 / static_cast<double>(n));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-radius, radius);
  while (b.pos.size() < n) {
    const Vec3 p(u(rng), u(rng), u(rng));
    if (p.norm() > radius) continue;
    b.pos.push_back(p);
    b.mass.push_back(1.0e9);
  }
  return b;
}

// Sets the OpenMP thread count for one benchmark and restores it afterwards.
struct ThreadScope {
  int saved = omp_get_max_threads();
  explicit ThreadScope(int n) { omp_set_num_threads(n); }
  ~ThreadScope() { omp_set_num_threads(saved); }
};

void BM_GravityTreeBuild(benchmark::State& state) {
  const BenchBall b = bench_ball(static_cast<std::size_t>(state.range(0)));
  const ThreadScope threads(static_cast<int>(state.range(1)));
  gravity::Tree tree;
  for (auto _ : state) {
    tree.build(b.pos, b.mass, b.opt);
    benchmark::DoNotOptimize(tree.nodes().data());
  }
  state.counters["nodes"] = static_cast<double>(tree.nodes().size());
}

// Walks of one tree built from b, with the interactions per particle as counters.
void walk_measure(benchmark::State& state, const BenchBall& b) {
  gravity::Tree tree;
  tree.build(b.pos, b.mass, b.opt);
  Vec3Array acc;
  for (auto _ : state) benchmark::DoNotOptimize(tree.walk(acc));
  const double n = static_cast<double>(b.pos.size());
  state.counters["pairs/p"] = static_cast<double>(tree.walk_stats().particle_interactions) / n;
  state.counters["cells/p"] = static_cast<double>(tree.walk_stats().cell_interactions) / n;
  state.counters["spline/p"] = static_cast<double>(tree.walk_stats().spline_candidates) / n;
}

void BM_GravityTreeWalk(benchmark::State& state) {
  const BenchBall b = bench_ball(static_cast<std::size_t>(state.range(0)));
  const ThreadScope threads(static_cast<int>(state.range(1)));
  walk_measure(state, b);
}

// Cost against accuracy: N = 11000, one thread, theta = range(0) / 10.
void BM_GravityTreeWalkTheta(benchmark::State& state) {
  BenchBall b = bench_ball(11000);
  b.opt.theta = static_cast<double>(state.range(0)) / 10.0;
  const ThreadScope threads(1);
  walk_measure(state, b);
}

// Calls of a direct sum (direct_compute or its double reference) on b, with N (N - 1) pairs per call as the
// pairs/s counter; threads from the benchmark's second argument.
template <class DirectSum>
void direct_measure(benchmark::State& state, const BenchBall& b, DirectSum sum) {
  const ThreadScope threads(static_cast<int>(state.range(1)));
  Vec3Array acc;
  for (auto _ : state) benchmark::DoNotOptimize(sum(b.pos, b.mass, b.opt.softening, acc));
  const double n = static_cast<double>(b.pos.size());
  state.counters["pairs/s"] =
      benchmark::Counter(n * (n - 1.0), benchmark::Counter::kIsIterationInvariantRate);
}

// The double-precision direct sum the mixed-precision kernels are tested against, for scale.
void BM_GravityDirectReference(benchmark::State& state) {
  direct_measure(state, bench_ball(static_cast<std::size_t>(state.range(0))),
                 gravity::direct_compute_reference);
}

// Cost against group size (particles sharing one interaction list) and leaf size: N = 11000, one thread,
// theta 0.5. Arguments: {group_size, leaf_size}.
void BM_GravityTreeWalkGroup(benchmark::State& state) {
  BenchBall b = bench_ball(11000);
  b.opt.group_size = static_cast<int>(state.range(0));
  b.opt.leaf_size = static_cast<int>(state.range(1));
  const ThreadScope threads(1);
  walk_measure(state, b);
}

void BM_GravityDirect(benchmark::State& state) {
  direct_measure(state, bench_ball(static_cast<std::size_t>(state.range(0))), gravity::direct_compute);
}

// The same ball in Morton order, as a run's particles come since scene_assemble sorts them: each vector of
// sinks is a compact group, so fewer sources fall within the softening length of some lane (the spline pass).
void BM_GravityDirectMortonOrder(benchmark::State& state) {
  const BenchBall b = bench_ball(static_cast<std::size_t>(state.range(0)));
  BenchBall sorted = b;
  const std::vector<std::int32_t> order = rubble::morton_order(b.pos);
  for (std::size_t k = 0; k < order.size(); ++k)
    sorted.pos.set(k, b.pos.get(static_cast<std::size_t>(order[k])));
  direct_measure(state, sorted, gravity::direct_compute);
}

BENCHMARK(BM_GravityTreeBuild)
    ->ArgsProduct({{550, 1100, 2200, 4400, 11000, 100000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_GravityTreeWalk)
    ->ArgsProduct({{550, 1100, 2200, 4400, 11000, 100000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_GravityTreeWalkTheta)->DenseRange(3, 9, 2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GravityTreeWalkGroup)
    ->ArgsProduct({{32, 64, 128, 256}, {4, 8, 16, 32}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_GravityDirectReference)
    ->ArgsProduct({{1100}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_GravityDirect)
    ->ArgsProduct({{550, 1100, 2200, 4400, 11000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_GravityDirectMortonOrder)
    ->ArgsProduct({{1100, 11000}, {1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

} // namespace
