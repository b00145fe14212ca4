// Contact physics against analytical results: restitution, peak overlap, Coulomb cap, stick and slip.
#include "solver/contact/contacts.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/scene/material.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

namespace rubble {
namespace {

constexpr double kMass = 1.0e9;  // kg, about a study particle's mass order
constexpr double kRadius = 50.0; // m

Particles two_spheres(double gap, double v_rel) {
  Particles p;
  p.resize(2);
  for (int i = 0; i < 2; ++i) {
    p.mass[i] = kMass;
    p.radius[i] = kRadius;
    p.origin[i] = i;
  }
  p.pos.set(0, {-kRadius - 0.5 * gap, 0, 0});
  p.pos.set(1, {kRadius + 0.5 * gap, 0, 0});
  p.vel.set(0, {0.5 * v_rel, 0, 0});
  p.vel.set(1, {-0.5 * v_rel, 0, 0});
  return p;
}

SimulationConfig contact_only_config(double eps_n, double mu_s, double v_max, double steps_per_contact) {
  SimulationConfig c;
  const double k_n = stiffness_from_speed(kMass, v_max, 0.01 * kRadius);
  c.material = material_make({.k_n = k_n, .eps_n = eps_n, .mu_s = mu_s, .m = kMass, .r = kRadius});
  c.dt = contact_duration(k_n, 0.5 * kMass) / steps_per_contact;
  c.gravity_on = false;
  return c;
}

struct Bounce {
  double restitution = 0, max_overlap_frac = 0;
};

Bounce head_on(double eps_n, double v) {
  Simulation sim(two_spheres(0.5, v), contact_only_config(eps_n, 0.5, v, 30));
  const double tau = contact_duration(sim.config().material.k_n, 0.5 * kMass);
  while (sim.time() < 0.5 / v + 3.0 * tau) sim.block_advance();
  const auto& p = sim.particles();
  return {(p.vel.x[1] - p.vel.x[0]) / v, sim.max_overlap()};
}

// Every contact test runs once per compiled SIMD target the CPU supports (the contact kernel's CPU level
// follows it: solver/core/simd_target.hpp), so each version of the kernel meets the analytical results.
class Contacts : public ::testing::TestWithParam<std::string> {
protected:
  void SetUp() override { simd::target_force(GetParam()); }
  void TearDown() override { simd::target_force(""); }
};

TEST_P(Contacts, RestitutionMatchesRequest) {
  for (double eps : {0.2, 0.5, 0.8, 1.0}) {
    const Bounce b = head_on(eps, 10.0);
    // 2%: the tolerance; with 30 steps per contact the leapfrog's damping error is well inside it.
    EXPECT_NEAR(b.restitution, eps, 0.02 * eps) << "eps_n = " << eps;
  }
}

TEST_P(Contacts, PeakOverlapAtDesignSpeed) {
  // k_n = m (v_max / x_max)^2 brings a particle of mass m to rest against a wall at overlap x_max; two equal
  // spheres (reduced mass m/2) at relative speed v_max peak at x_max / sqrt(2) without damping.
  const Bounce b = head_on(1.0, 10.0);
  EXPECT_NEAR(b.max_overlap_frac, 0.01 / std::numbers::sqrt2, 0.01 * 0.01); // 1% of x_max: time sampling
  // Damping only lowers the peak.
  EXPECT_LT(head_on(0.5, 10.0).max_overlap_frac, b.max_overlap_frac);
}

TEST_P(Contacts, ElasticBounceConservesEnergy) {
  Simulation sim(two_spheres(0.5, 10.0), contact_only_config(1.0, 0.0, 10.0, 30));
  const double e0 = sim.ledger().total();
  double worst = 0.0;
  while (sim.time() < 0.1) {
    sim.block_advance();
    worst = std::max(worst, std::abs(sim.ledger().total() - e0) / e0);
  }
  // Leapfrog energy error over a contact is O((dt/tau)^2) ~ 1e-3 at 30 steps; it returns to ~0 afterwards.
  EXPECT_LT(worst, 5e-3);
  EXPECT_LT(std::abs(sim.ledger().total() - e0) / e0, 1e-3);
}

TEST_P(Contacts, DampedBounceLedgerCloses) {
  Simulation sim(two_spheres(0.5, 10.0), contact_only_config(0.5, 0.5, 10.0, 30));
  const double e0 = sim.ledger().total();
  const double tau = contact_duration(sim.config().material.k_n, 0.5 * kMass);
  while (sim.time() < 0.05 + 3.0 * tau) sim.block_advance();
  const auto e = sim.ledger();
  // Three quarters of the energy is dissipated (eps^2 = 0.25); the ledger must account for it to within the
  // integrator's O((dt/tau)^2) error.
  EXPECT_NEAR(e.dissipated / e0, 0.75, 0.02);
  EXPECT_LT(std::abs(e.total() - e0) / e0, 5e-3);
}

// A sphere pressed onto a much heavier one by a constant normal load and pushed tangentially, spins frozen
// (a sliding block): it sticks while the push is below mu_s F_N and slides above it.
// Short enough that the slider moves < 1% of r: the contact geometry stays flat.
constexpr int kPushSteps = 2000;

struct Push {
  double slide_speed = 0, max_ratio = 0;
  double max_shift_over_static = 0; // largest tangential displacement / (push / k_t)
};

Push push_test(double push_over_cap) {
  SimulationConfig cfg = contact_only_config(0.5, 0.5, 10.0, 30);
  const ContactMaterial& mat = cfg.material;
  const double load = kMass * 1e-2;                // N
  Particles p = two_spheres(-load / mat.k_n, 0.0); // start at the equilibrium overlap
  p.mass[0] = 1e6 * kMass;
  ContactKernel kernel = contacts_kernel_select(contact_effects_for(mat));
  NeighbourList nl;
  nl.skin = 0.2 * kRadius;
  nl.keep_tangential = true;
  neighbours_build(nl, p);
  ContactWorkspace ws;
  Vec3Array f, t;
  const double push = push_over_cap * mat.mu_s * load;
  Push out;
  for (int step = 0; step < kPushSteps; ++step) {
    kernel(p, p.vel, p.spin, nl, mat, cfg.dt, ws, f, t);
    const Vec3 fj = f.get(1);
    const double fn = -fj.x(); // normal points from 0 to 1 along +x
    const double ft = std::hypot(fj.y(), fj.z());
    if (fn > 0) out.max_ratio = std::max(out.max_ratio, ft / (mat.mu_s * fn));
    // Particle 1 only (particle 0 is the anvil): external load toward -x, push along +y.
    p.vel.x[1] += cfg.dt * (fj.x() - load) / kMass;
    p.vel.y[1] += cfg.dt * (fj.y() + push) / kMass;
    p.pos.x[1] += cfg.dt * p.vel.x[1];
    p.pos.y[1] += cfg.dt * p.vel.y[1];
    out.max_shift_over_static = std::max(out.max_shift_over_static, std::abs(p.pos.y[1]) / (push / mat.k_t));
  }
  out.slide_speed = p.vel.y[1];
  return out;
}

TEST_P(Contacts, FrictionNeverExceedsCoulombCap) {
  for (double ratio : {0.5, 0.95, 1.5, 3.0}) {
    // Round-off only: the cap is applied exactly.
    EXPECT_LE(push_test(ratio).max_ratio, 1.0 + 1e-12) << "push / cap = " << ratio;
  }
}

TEST_P(Contacts, SticksBelowCapSlidesAbove) {
  const double t_total = kPushSteps * contact_only_config(0.5, 0.5, 10.0, 30).dt;
  const double a_slide = (2.0 - 1.0) * 0.5 * 1e-2; // (push - mu_s F_N) / m for push = 2 x cap
  // Below the cap the contact holds: the undamped tangential spring (eps_t = 1) answers the suddenly applied
  // push with at most twice its static stretch push / k_t (step response); 2% for time discretisation. The
  // push is 0.4 of the cap so that the overshoot (2 x push) stays below the cap too.
  EXPECT_LT(push_test(0.4).max_shift_over_static, 2.0 * 1.02);
  // Above it, the sphere accelerates at (push - mu_s F_N) / m; 2% covers the dashpot transient at onset.
  EXPECT_NEAR(push_test(2.0).slide_speed, a_slide * t_total, 0.02 * a_slide * t_total);
}

TEST_P(Contacts, KernelMatchesEffects) {
  ContactMaterial m = material_make({.k_n = 1e8, .mu_s = 0.0, .m = kMass, .r = kRadius});
  EXPECT_EQ(contact_effects_for(m).names(), std::vector<std::string>{"normal"});
  m.mu_s = 0.5;
  EXPECT_EQ(contact_effects_for(m).names(), (std::vector<std::string>{"normal", "tangential"}));
  m.mu_r = 0.1;
  m.mu_t = 0.1;
  EXPECT_EQ(contact_effects_for(m).names(),
            (std::vector<std::string>{"normal", "tangential", "rolling", "twisting"}));
}

INSTANTIATE_TEST_SUITE_P(Targets, Contacts, ::testing::ValuesIn(simd::targets_available()),
                         [](const auto& info) { return info.param; });

} // namespace
} // namespace rubble
