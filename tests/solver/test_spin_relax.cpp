// Relax-while-spinning (solver/scene/spin_relax.hpp): the relaxed target spins at the requested rate about +z
// with its centre of mass at rest at the origin; below the pile's spin limit it is closer to equilibrium than
// the rigidly spun-up pile (over the next t_dyn it changes shape and spin much less); beyond it the pile
// keeps spreading and the report says it did not settle.
#include "solver/contact/material.hpp"
#include "solver/core/physics.hpp"
#include "solver/outcome/outcome_shape.hpp"
#include "solver/scene/pile_builder.hpp"
#include "solver/scene/spin_relax.hpp"
#include "tests/solver/study_config.hpp"

#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

namespace rubble {
namespace {

constexpr double kR = 1000.0, kRho = 2000.0; // pile radius (m) and bulk density (kg/m^3)

const Pile& pile() {
  static const Pile p = [] {
    const int n = 200;
    const double M = kRho * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
    return pile_build({n, M / n, kR * std::cbrt(0.6 / n), kR, 7, 0});
  }();
  return p;
}

// The scenes' default material and step (METHOD 2, 4: eps_n 0.8, eps_t 1, mu_s 0.5; k_n from v_max = 10 m/s
// at 1% overlap, 30 steps per contact, gravity every 10 steps.
SimulationConfig config(const Particles& p) {
  // The Coulomb law: the relaxation mechanism against a pile that holds still (under the study's law a
  // built pile creeps by itself, test_pile.cpp UnderTheStudysLawStaticFrictionHoldsOnlyPartly).
  return study_step_config(p, {.eps_n = 0.8, .eps_t = 1.0, .mu_s = 0.5, .law = ContactLaw::coulomb()}, 10);
}

// P = 3 h: (omega / omega_crit)^2 = 0.6 at 2000 kg/m^3, the study's fastest spin.
const double kOmega = physics::omega_from_period_h(3.0);
const double kTdyn = physics::t_dyn(kRho);

RemnantRotation rotation_of(const Particles& p) {
  return remnant_rotation(p, std::vector<std::uint8_t>(p.size(), 1));
}

// Free evolution of a spinning target for t seconds; returns the state at the end.
Particles evolve(Particles p, double t) {
  Simulation sim(std::move(p), config(pile().particles));
  while (sim.time() < t) sim.block_advance();
  return sim.particles();
}

TEST(SpinRelax, RestoresTheRequestedSpinAndCentresTheBody) {
  Particles p = pile().particles;
  const SpinRelaxReport r =
      target_spin_relax(p, kOmega, pile().measure.bulk_radius, 0.5 * kTdyn, 0.25 * kTdyn, config(p));
  ASSERT_EQ(r.rounds.size(), 2u);
  EXPECT_NEAR(r.rounds.back().t_s, 0.5 * kTdyn, 20.0 * config(p).dt); // the last block may overrun by one
  EXPECT_EQ(r.shed, 0);
  // The restore is a rigid rotation of the body: I^-1 L becomes (0, 0, omega) to round-off (1e-9 leaves a
  // factor 1e6 above double precision for the sums over 200 particles).
  const RemnantRotation rot = rotation_of(p);
  EXPECT_NEAR(rot.omega.z() / kOmega, 1.0, 1e-9);
  EXPECT_LT(std::hypot(rot.omega.x(), rot.omega.y()) / kOmega, 1e-9);
  Vec3 X = Vec3::Zero(), V = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    X += p.mass[i] * p.pos.get(i);
    V += p.mass[i] * p.vel.get(i);
  }
  X /= p.total_mass();
  V /= p.total_mass();
  EXPECT_LT(X.norm() / kR, 1e-12);
  EXPECT_LT(V.norm() / (kOmega * kR), 1e-12);
  // The rigid start is recorded as such: the pile's own shape, at the requested period.
  EXPECT_NEAR(r.start.period_h, 3.0, 1e-9);
  EXPECT_GT(r.rounds.front().period_h, 3.0); // it spread and slowed down before the first restore
}

TEST(SpinRelax, BelowItsSpinLimitTheRelaxedTargetHoldsItsShapeAndSpin) {
  // P = 4 h ((omega / omega_crit)^2 = 0.34): the rigidly spun-up pile flattens and slows a little over the
  // next t_dyn (measured at N = 200: c/a 0.912 -> 0.898, P 4.000 -> 4.034 h). After 2 t_dyn of relaxation
  // with the spin restored every t_dyn / 2 the same t_dyn changes it far less (0.002 in c/a, 0.005 h): the
  // relaxed target is at its spinning equilibrium. Bounds: the rigid change at half its measured size, the
  // relaxed one below half the rigid one.
  const double omega = physics::omega_from_period_h(4.0);
  Particles rigid = pile().particles;
  for (std::size_t i = 0; i < rigid.size(); ++i) {
    rigid.vel.set(i, Vec3(0, 0, omega).cross(rigid.pos.get(i)));
    rigid.spin.set(i, Vec3(0, 0, omega));
  }
  const RemnantRotation rigid_0 = rotation_of(rigid), rigid_1 = rotation_of(evolve(rigid, kTdyn));

  Particles relaxed = pile().particles;
  const SpinRelaxReport r = target_spin_relax(relaxed, omega, pile().measure.bulk_radius, 2.0 * kTdyn,
                                              0.5 * kTdyn, config(relaxed));
  EXPECT_TRUE(r.settled);
  const RemnantRotation relaxed_0 = rotation_of(relaxed), relaxed_1 = rotation_of(evolve(relaxed, kTdyn));

  const double rigid_shape = std::abs(rigid_1.c_over_a - rigid_0.c_over_a);
  const double rigid_spin = std::abs(rigid_1.spin_period_h - rigid_0.spin_period_h);
  const double relaxed_shape = std::abs(relaxed_1.c_over_a - relaxed_0.c_over_a);
  const double relaxed_spin = std::abs(relaxed_1.spin_period_h - relaxed_0.spin_period_h);
  EXPECT_GT(rigid_shape, 0.007) << rigid_0.c_over_a << " -> " << rigid_1.c_over_a;
  EXPECT_GT(rigid_spin, 0.017) << rigid_0.spin_period_h << " -> " << rigid_1.spin_period_h;
  EXPECT_LT(relaxed_shape, 0.5 * rigid_shape) << relaxed_0.c_over_a << " -> " << relaxed_1.c_over_a;
  EXPECT_LT(relaxed_spin, 0.5 * rigid_spin) << relaxed_0.spin_period_h << " -> " << relaxed_1.spin_period_h;
  // It settled flatter than the pile it started from (a spinning pile's equilibrium is oblate).
  EXPECT_LT(relaxed_0.c_over_a, rigid_0.c_over_a);
}

TEST(SpinRelax, BeyondItsSpinLimitThePileKeepsSpreadingAndSaysSo) {
  // P = 3 h ((omega / omega_crit)^2 = 0.6, Omega^2 = omega^2 / (pi G rho) = 0.81) exceeds what this pile's
  // friction holds: each restore of the spin makes it spread further (measured at N = 200 over rounds of
  // t_dyn / 2: c/a 0.912 -> 0.868 -> 0.807, P 3.12-3.16 h before each restore). The report says not settled.
  Particles p = pile().particles;
  const SpinRelaxReport r =
      target_spin_relax(p, kOmega, pile().measure.bulk_radius, kTdyn, 0.5 * kTdyn, config(p));
  ASSERT_EQ(r.rounds.size(), 2u);
  EXPECT_FALSE(r.settled);
  // Still flattening in the second round by more than the settling threshold (0.01 per round).
  EXPECT_LT(r.rounds[1].c_over_a, r.rounds[0].c_over_a - kSettledShape);
  EXPECT_LT(r.rounds[0].c_over_a, r.start.c_over_a - kSettledShape);
}

} // namespace
} // namespace rubble
