// Contact physics against analytical results: restitution, peak overlap, the friction limit, stick and slip,
// under the study's law (slip reset b = 0, published normal force, spring turned with the pair) and the
// Coulomb law (Cundall-Strack, clamped normal force).
#include "solver/contact/contacts.hpp"
#include "solver/contact/material.hpp"
#include "solver/core/simd_target.hpp"
#include "solver/integrate/simulation.hpp"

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

SimulationConfig contact_only_config(double eps_n, double mu_s, double v_max, double steps_per_contact,
                                     const ContactLaw& law = ContactLaw::coulomb()) {
  SimulationConfig c;
  const double k_n = stiffness_from_speed(kMass, v_max, 0.01 * kRadius);
  c.material =
      material_make({.k_n = k_n, .eps_n = eps_n, .mu_s = mu_s, .m = kMass, .r = kRadius, .law = law});
  c.dt = contact_duration(k_n, 0.5 * kMass) / steps_per_contact;
  c.gravity_on = false;
  return c;
}

struct Bounce {
  double restitution = 0, max_overlap_frac = 0;
};

Bounce head_on(double eps_n, double v, const ContactLaw& law = ContactLaw::coulomb(), double gap = 0.5) {
  Simulation sim(two_spheres(gap, v), contact_only_config(eps_n, 0.5, v, 30, law));
  const double tau = contact_duration(sim.config().material.k_n, 0.5 * kMass);
  while (sim.time() < 0.5 / v + 3.0 * tau) sim.block_advance();
  const auto& p = sim.particles();
  return {(p.vel.x[1] - p.vel.x[0]) / v, sim.max_overlap()};
}

// Every contact test runs once per compiled SIMD target the CPU supports (the contact rows are dispatched
// by it: solver/core/simd_target.hpp), so each version of the kernel meets the analytical results.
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

TEST_P(Contacts, PublishedNormalForceGivesRequestedRestitution) {
  // Equation 16 unclamped with C_n from equation 15: the linear oscillator's rebound speed is exactly eps.
  // Unclamped, the force jumps from the dashpot's pull to zero when the spheres part, somewhere inside a
  // step: one collision's error is first order in dt/tau and depends on where in its step the contact ends
  // (up to 3% at eps 0.2 with 30 steps). Averaged over 8 start gaps spread across one step of approach, that
  // phase error cancels and the leapfrog's O((dt/tau)^2) ~ 1e-3 is left: 1% (the bound) is strict.
  const double dt = contact_only_config(0.5, 0.5, 10.0, 30).dt;
  for (double eps : {0.2, 0.5, 0.8, 1.0}) {
    double mean = 0.0;
    for (int k = 0; k < 8; ++k)
      mean += head_on(eps, 10.0, ContactLaw{}, 0.5 + 10.0 * dt * k / 8.0).restitution / 8;
    EXPECT_NEAR(mean, eps, 0.01 * eps) << "eps_n = " << eps;
  }
  // The oscillator's C_n under the clamp returns faster than asked (why the clamped law has its own C_n).
  ContactLaw clamped_oscillator;
  clamped_oscillator.normal_clamp = true;
  SimulationConfig cfg = contact_only_config(0.2, 0.5, 10.0, 30, clamped_oscillator);
  EXPECT_GT(cfg.material.C_n, damping_from_restitution(0.2, cfg.material.k_n, 0.5 * kMass));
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
  for (const ContactLaw& law : {ContactLaw::coulomb(), ContactLaw{}}) {
    Simulation sim(two_spheres(0.5, 10.0), contact_only_config(0.5, 0.5, 10.0, 30, law));
    const double e0 = sim.ledger().total();
    const double tau = contact_duration(sim.config().material.k_n, 0.5 * kMass);
    while (sim.time() < 0.05 + 3.0 * tau) sim.block_advance();
    const auto e = sim.ledger();
    // Three quarters of the energy is dissipated (eps^2 = 0.25); the ledger must account for it to within the
    // integrator's O((dt/tau)^2) error, with the pulling dashpot's work booked under the published law.
    EXPECT_NEAR(e.dissipated / e0, 0.75, 0.02) << "clamp " << law.normal_clamp;
    EXPECT_LT(std::abs(e.total() - e0) / e0, 5e-3) << "clamp " << law.normal_clamp;
  }
}

// The contact kernel on a fixed pair list with its history, called step by step by hand (no integrator).
struct PairKernel {
  ContactKernel kernel;
  NeighbourList nl;
  ContactWorkspace ws;
  Vec3Array f, t; // force and torque of the last call
  PairKernel(const Particles& p, const ContactMaterial& mat)
      : kernel(contacts_kernel_select(contact_effects_for(mat))) {
    nl.skin = 0.2 * kRadius;
    nl.keep_tangential = true;
    neighbours_build(nl, p);
  }
  void eval(const Particles& p, const ContactMaterial& mat, double dt) {
    kernel(p, p.vel, p.spin, nl, mat, dt, ws, f, t);
  }
};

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
  PairKernel pk(p, mat);
  Vec3Array& f = pk.f;
  const double push = push_over_cap * mat.mu_s * load;
  Push out;
  for (int step = 0; step < kPushSteps; ++step) {
    pk.eval(p, mat, cfg.dt);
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

// Two spheres at a fixed overlap (normal force = load exactly: no normal motion) whose relative tangential
// velocity is held at u along +y, positions frozen so the geometry cannot change: the contact law alone.
struct DrivenSlide {
  double mean_ft = 0, max_ft = 0, cap = 0, dt = 0, k_t = 0;
};

DrivenSlide driven_slide(double u, const ContactLaw& law, double eps_t, int steps) {
  SimulationConfig cfg = contact_only_config(0.5, 0.5, 10.0, 30, law);
  const double load = kMass * 1e-2; // N
  cfg.material = material_make({.k_n = cfg.material.k_n,
                                .eps_n = 0.5,
                                .eps_t = eps_t,
                                .mu_s = 0.5,
                                .m = kMass,
                                .r = kRadius,
                                .law = law});
  const ContactMaterial& mat = cfg.material;
  Particles p = two_spheres(-load / mat.k_n, 0.0);
  p.vel.set(1, {0, u, 0});
  PairKernel pk(p, mat);
  Vec3Array& f = pk.f;
  DrivenSlide out{.dt = cfg.dt, .k_t = mat.k_t};
  double sum = 0.0;
  for (int step = 0; step < steps; ++step) {
    pk.eval(p, mat, cfg.dt);
    // The limit from the force the kernel saw (the overlap's round-off moves it ~1e-10 from the load).
    out.cap = mat.mu_s * std::abs(f.x[1]);
    const double ft = std::hypot(f.y[1], f.z[1]);
    sum += ft;
    out.max_ft = std::max(out.max_ft, ft);
  }
  out.mean_ft = sum / steps;
  return out;
}

TEST_P(Contacts, SlidingFrictionAgainstSpeedFollowsTheLaw) {
  const int steps = 20000;
  const DrivenSlide probe = driven_slide(1e-3, ContactLaw{}, 1.0, 1);
  const double u_star = probe.cap / (probe.k_t * probe.dt); // one step's stretch reaches the cap
  for (double ratio : {0.013, 0.103, 0.37, 0.8, 1.5, 10.0}) {
    const double u = ratio * u_star;
    // b = 1 (Cundall-Strack): the force sits at the cap while sliding. The first N steps load the spring, so
    // the mean over 20000 steps is below the cap by N/2 of 20000 at most (N = 1/ratio < 80: 0.2%).
    const DrivenSlide cs = driven_slide(u, ContactLaw::coulomb(), 1.0, steps);
    EXPECT_NEAR(cs.mean_ft / cs.cap, 1.0, 0.003) << "b = 1, u / u* = " << ratio;
    // b = 0, no dashpot: a sawtooth. The spring grows by k_t u dt a step for N = floor(u* / u) steps, and the
    // step after resets it to zero with zero force: mean k_t u dt N / 2 over each period of N + 1 steps,
    // exactly; 1% covers the unfinished last period (N + 1 <= 78 steps of 20000: 0.4%).
    const DrivenSlide st = driven_slide(u, ContactLaw{}, 1.0, steps);
    const double n = std::floor(1.0 / ratio);
    const double expected = st.k_t * u * st.dt * n / 2.0;
    if (ratio > 1.0)
      EXPECT_EQ(st.mean_ft, 0.0) << "above u* a sliding contact feels no friction";
    else
      EXPECT_NEAR(st.mean_ft, expected, 0.01 * expected) << "b = 0, u / u* = " << ratio;
    EXPECT_LE(st.max_ft, st.cap * (1.0 + 1e-12));
    // b = 0.5: resets to half the cap, so the mean lies between the sawtooth's and the cap.
    ContactLaw half;
    half.slip_reset_b = 0.5;
    const DrivenSlide hf = driven_slide(u, half, 1.0, steps);
    EXPECT_GE(hf.mean_ft, st.mean_ft);
    EXPECT_LE(hf.max_ft, hf.cap * (1.0 + 1e-12));
  }
  // With a dashpot (eps_t = 0.5) fast enough to exceed the limit alone, the spring stays at zero and the
  // force is the dashpot's, capped at the limit: exactly the cap every step (round-off).
  const DrivenSlide dash = driven_slide(50.0 * u_star, ContactLaw{}, 0.5, 200);
  EXPECT_NEAR(dash.mean_ft / dash.cap, 1.0, 1e-12);
  EXPECT_NEAR(dash.max_ft / dash.cap, 1.0, 1e-12);
}

TEST_P(Contacts, SpringTurnsWithThePairAboutTheNormal) {
  // Two spheres stacked along x, both spinning about x (the normal) at w: rigid rotation of the pair, no
  // relative velocity at the contact. A stretch along +y must turn with the pair by w t about x; with the
  // transport off it stays put (and the same force then points the wrong way in the pair's frame).
  for (const bool rotate : {true, false}) {
    ContactLaw law;
    law.spring_rotation = rotate;
    SimulationConfig cfg = contact_only_config(0.5, 0.5, 10.0, 30, law);
    const ContactMaterial& mat = cfg.material;
    const double load = kMass * 1e-2;
    Particles p = two_spheres(-load / mat.k_n, 0.0);
    const double w = 1e-2; // rad/s: 0.01 rad over 1 s
    for (int i = 0; i < 2; ++i) p.spin.set(i, {w, 0, 0});
    PairKernel pk(p, mat);
    ASSERT_EQ(pk.nl.history.tangential.size(), 1u);
    const double s0 = 0.1 * mat.mu_s * load / mat.k_t; // a tenth of the limit: it sticks
    pk.nl.history.tangential.set(0, {0, s0, 0});
    const int steps = 1000;
    for (int step = 0; step < steps; ++step) pk.eval(p, mat, cfg.dt);
    const Vec3 s = pk.nl.history.tangential.get(0);
    const double angle = std::atan2(s.z(), s.y());
    // The turn is exact up to the series' remainder and round-off; its length is kept.
    EXPECT_NEAR(angle, rotate ? w * steps * cfg.dt : 0.0, 1e-9) << "rotate " << rotate;
    EXPECT_NEAR(s.norm() / s0, 1.0, 1e-9);
  }
}

TEST_P(Contacts, KernelMatchesEffects) {
  ContactMaterial m = material_make({.k_n = 1e8, .mu_s = 0.0, .m = kMass, .r = kRadius});
  EXPECT_EQ(contact_effects_for(m).names(), (std::vector<std::string>{"normal", "normal_clamp:false"}));
  m.mu_s = 0.5;
  EXPECT_EQ(contact_effects_for(m).names(),
            (std::vector<std::string>{"normal", "tangential", "normal_clamp:false", "slip_reset_b:0",
                                      "spring_rotation"}));
  m.mu_r = 0.1;
  m.mu_t = 0.1;
  m.law = ContactLaw::coulomb();
  EXPECT_EQ(contact_effects_for(m).names(),
            (std::vector<std::string>{"normal", "tangential", "rolling", "twisting", "normal_clamp:true",
                                      "slip_reset_b:1"}));
}

INSTANTIATE_TEST_SUITE_P(Targets, Contacts, ::testing::ValuesIn(simd::targets_available()),
                         [](const auto& info) { return info.param; });

} // namespace
} // namespace rubble
