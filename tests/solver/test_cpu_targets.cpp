// The scalar-written hot loops (contact kernel, integrator passes) under each SIMD target: the dispatched
// version follows the forced target, every version runs, results agree across versions to rounding-level
// differences and repeat bit for bit at a fixed version.
#include "benchmarks/bench_pack.hpp"
#include "solver/contact/contacts.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/integrate/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <string>
#include <vector>

namespace rubble {
namespace {

struct TargetsReset {
  ~TargetsReset() { simd::target_force(""); }
};

// Every compiled version of the contact rows and the integrator passes is the one dispatched when its target
// is forced (so the packed-run test below runs each of them), and the best returns with "".
TEST(CpuTargets, HotLoopsFollowForcedTarget) {
  const TargetsReset reset;
  for (const std::string& t : simd::targets_available()) {
    simd::target_force(t);
    EXPECT_EQ(contacts_rows_target(), t);
    EXPECT_EQ(integrate_rows_target(), t);
    EXPECT_EQ(simd::target_name(), t);
  }
  simd::target_force("");
  EXPECT_EQ(contacts_rows_target(), simd::targets_available().front());
  EXPECT_EQ(integrate_rows_target(), simd::targets_available().front());
}

// One contact evaluation on a packed ball (tangential friction, history from a few steps) and a run of
// blocks with direct gravity every 5 steps: positions, velocities, spins after the run, and the forces of
// the first evaluation.
struct PackRun {
  std::vector<double> force, state;
  double totals_energy = 0.0;
};

PackRun run_pack(int blocks) {
  bench::Pack pack = bench::pack_make(600);
  SimulationConfig cfg;
  cfg.material = pack.material;
  cfg.dt = pack.dt;
  cfg.gravity.method = gravity::Method::Direct;
  cfg.gravity_every = 5;
  Simulation sim(pack.particles, cfg);
  PackRun r;
  {
    NeighbourList nl;
    nl.keep_tangential = true;
    neighbours_build(nl, pack.particles);
    ContactWorkspace ws;
    Vec3Array f, tq;
    const ContactKernel k = contacts_kernel_select(contact_effects_for(pack.material, pack.particles.mass));
    const ContactTotals tot =
        k(pack.particles, pack.particles.vel, pack.particles.spin, nl, pack.material, pack.dt, ws, f, tq);
    r.totals_energy = tot.spring_energy;
    for (const auto* a : {&f.x, &f.y, &f.z, &tq.x, &tq.y, &tq.z})
      r.force.insert(r.force.end(), a->begin(), a->end());
  }
  for (int b = 0; b < blocks; ++b) sim.block_advance();
  const Particles& p = sim.particles();
  for (const auto* a :
       {&p.pos.x, &p.pos.y, &p.pos.z, &p.vel.x, &p.vel.y, &p.vel.z, &p.spin.x, &p.spin.y, &p.spin.z})
    r.state.insert(r.state.end(), a->begin(), a->end());
  return r;
}

// Largest |a - b| over each of the runs' quantities, relative to the largest |a| of that quantity.
double rel_diff(const std::vector<double>& a, const std::vector<double>& b, std::size_t begin,
                std::size_t end) {
  double d = 0.0, scale = 0.0;
  for (std::size_t i = begin; i < end; ++i) {
    d = std::max(d, std::abs(a[i] - b[i]));
    scale = std::max(scale, std::abs(a[i]));
  }
  return scale > 0.0 ? d / scale : d;
}

TEST(CpuTargets, PackedRunAgreesAcrossTargetsAndRepeats) {
  const TargetsReset reset;
  constexpr int kBlocks = 20; // 100 steps (3.3 contact durations), 20 gravity evaluations
  const std::vector<std::string> targets = simd::targets_available();
  simd::target_force(targets.back()); // the scalar fallback (SCALAR or EMU128)
  const PackRun ref = run_pack(kBlocks);
  const std::size_t n = ref.state.size() / 9;
  for (const std::string& t : targets) {
    simd::target_force(t);
    const PackRun a = run_pack(kBlocks), b = run_pack(kBlocks);
    // At a fixed target: bit for bit.
    EXPECT_EQ(a.force, b.force) << t;
    EXPECT_EQ(a.state, b.state) << t;
    // Across targets: FMA contraction (the AVX2 and AVX3 targets fuse a * b + c, the others round twice) and
    // the gravity kernels' target-specific float rounding (docs/gravity.md: force error <= 5e-6 against
    // double) differ in the last bits. The net forces of a packed ball are small differences of large contact
    // forces (measured 6e-13 of the largest net force between x86-64-v3 and the baseline on an AVX2 EPYC,
    // with the loops then compiled per CPU level), and the stiff contacts amplify differences over the run
    // (after 100 steps: positions 2e-14 of the largest coordinate, velocities 6e-11 and spins 1.6e-10 of
    // their largest values). The bounds leave a factor 15-60 of margin and stay far below any physical
    // effect.
    EXPECT_LT(rel_diff(a.force, ref.force, 0, a.force.size()), 1e-11) << t;
    EXPECT_NEAR(a.totals_energy, ref.totals_energy, 1e-11 * ref.totals_energy) << t;
    EXPECT_LT(rel_diff(a.state, ref.state, 0, 3 * n), 1e-12) << t;
    EXPECT_LT(rel_diff(a.state, ref.state, 3 * n, 6 * n), 1e-8) << t;
    EXPECT_LT(rel_diff(a.state, ref.state, 6 * n, 9 * n), 1e-8) << t;
  }
}

} // namespace
} // namespace rubble
