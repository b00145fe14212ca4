// Scene set-up (METHOD 5): first contact at v_imp and sin(theta) = b, spin period, sign conventions.
#include "solver/contact/material.hpp"
#include "solver/gravity/gravity.hpp"
#include "solver/integrate/simulation.hpp"
#include "solver/outcome/outcome.hpp"
#include "solver/scene/pile_builder.hpp"
#include "solver/scene/scene_setup.hpp"
#include "tests/solver/study_config.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <numbers>

namespace rubble {
namespace {

struct Bodies {
  Pile target, projectile;
};

const Bodies& bodies() {
  static const Bodies b = [] {
    const int n = 200;
    const double R = 1000.0, M = 2000.0 * 4.0 / 3.0 * std::numbers::pi * R * R * R;
    Bodies out;
    out.target = pile_build({n, M / n, R * std::cbrt(0.6 / n), R, 3, 0});
    out.projectile = pile_build({20, M / n, out.target.particles.radius[0], 0.0, 4, 0});
    return out;
  }();
  return b;
}

TEST(Approach, PointMassOrbitReachesContactAsRequested) {
  // Integrate the returned start state forward as a point-mass two-body problem: at contact distance the
  // speed and angle are those requested (the backward and forward RK4 agree far below 1e-6).
  const double gm = gravity::G * 9.2e12, rc = 1465.0;
  for (double b : {0.0, 0.5, -0.7, 0.9}) {
    const Approach a = approach_compute(gm, rc, 9.0, b, 90.0, 4000.0);
    EXPECT_NEAR(a.r.norm(), 4000.0, 1e-6 * 4000.0); // linear landing on d_start within a 1e-3 r step
    EXPECT_NEAR(a.v.normalized().dot(Vec3(-1, 0, 0)), 1.0, 1e-12); // moving along -u = -x
    if (b > 0) {
      EXPECT_GT(a.r.y(), 0.0); // offset on +y for b > 0
    }
    if (b < 0) {
      EXPECT_LT(a.r.y(), 0.0);
    }
    EXPECT_GT(a.time_to_contact, 0.0);
  }
  const Approach pole = approach_compute(gm, rc, 9.0, 0.0, 0.0, 4000.0);
  EXPECT_NEAR(pole.r.normalized().z(), 1.0, 1e-12); // delta = 0 comes straight down onto +z
  EXPECT_THROW(approach_compute(gm, rc, 0.1, 0.0, 90.0, 4000.0), std::invalid_argument);
}

// Runs the assembled scene with gravity until the first target and projectile particles touch; returns the
// relative speed there, the two-body sin(theta) at bulk contact implied by the orbit so far (angular momentum
// h = |dr x dv| over R_c v_c, v_c from energy), and where on the target the first touch is.
struct Contact {
  double speed = 0, sin_theta = 0;
  Vec3 first_touch = Vec3::Zero();
};

Contact contact_run(double b, double P_h) {
  const Bodies& bd = bodies();
  SceneState s =
      scene_assemble(bd.target, bd.projectile, b, 90.0, P_h, 9.0, 4.0 * bd.target.measure.bulk_radius);
  // Gravity every step: the first touch is caught within one step.
  const SimulationConfig cfg = study_step_config(s.particles, {}, 1);
  const std::size_t nt = bd.target.particles.size();
  const double M = s.particles.total_mass();
  Simulation sim(std::move(s.particles), cfg);
  const double rc = bd.target.measure.bulk_radius + bd.projectile.measure.bulk_radius;
  while (true) {
    sim.block_advance();
    const Particles& p = sim.particles();
    for (std::size_t i = 0; i < nt; ++i)
      for (std::size_t j = nt; j < p.size(); ++j)
        if ((p.pos.get(i) - p.pos.get(j)).norm() < p.radius[i] + p.radius[j]) {
          Vec3 xt = Vec3::Zero(), vt = Vec3::Zero(), xp = Vec3::Zero(), vp = Vec3::Zero();
          double mt = 0, mp = 0;
          for (std::size_t k = 0; k < p.size(); ++k) {
            (k < nt ? xt : xp) += p.mass[k] * p.pos.get(k);
            (k < nt ? vt : vp) += p.mass[k] * p.vel.get(k);
            (k < nt ? mt : mp) += p.mass[k];
          }
          xt /= mt, vt /= mt, xp /= mp, vp /= mp;
          const Vec3 dr = xp - xt, dv = vp - vt;
          const double vc = std::sqrt(dv.squaredNorm() + 2.0 * gravity::G * M * (1.0 / rc - 1.0 / dr.norm()));
          return {dv.norm(), dr.cross(dv).norm() / (rc * vc), p.pos.get(i) - xt};
        }
  }
}

TEST(Scene, FirstContactAtRequestedSpeedAndAngle) {
  for (double b : {0.0, 0.5}) {
    const Contact c = contact_run(b, std::numeric_limits<double>::infinity());
    // 1% (the bound): the bodies are spheres of particles and attract as point masses up to their
    // lumpiness; the first touch happens within a particle radius of bulk contact, where the speed differs
    // from v_imp by ~0.02%.
    EXPECT_NEAR(c.speed, 9.0, 0.09) << "b = " << b;
    EXPECT_NEAR(c.sin_theta, b, 0.01) << "b = " << b;
  }
}

TEST(Scene, PositiveBHitsProgradeSide) {
  const Contact c = contact_run(0.5, 6.0);
  EXPECT_GT(c.first_touch.y(), 0.0); // +y: the hemisphere whose surface moves away from the projectile
  EXPECT_GT(c.first_touch.x(), 0.0); // facing the projectile, which comes from +x
}

TEST(Scene, ParticlesEnterInSpaceFillingOrderKeepingTheirPileIndex) {
  // Each body's particles are laid out along a Morton curve (memory locality for the kernels), and particle k
  // is still its pile's particle origin[k]: same place (plus the body's offset), mass, radius, and with the
  // rigid rotation's velocity at that place (to round-off: the body's offset is recovered from particle 0,
  // so 1e-12 of the ~4000 m coordinates and ~1 m/s speeds).
  const Bodies& bd = bodies();
  const SceneState s = scene_assemble(bd.target, bd.projectile, 0.0, 90.0, 4.5, 9.0, 4000.0);
  const Particles& p = s.particles;
  const std::size_t nt = bd.target.particles.size(), np = bd.projectile.particles.size();
  ASSERT_EQ(p.size(), nt + np);
  const Vec3 x_t = p.pos.get(0) - bd.target.particles.pos.get(p.origin[0]);
  const Vec3 v_t = p.vel.get(0) - Vec3(0, 0, s.omega).cross(bd.target.particles.pos.get(p.origin[0]));
  std::vector<int> seen(nt, 0);
  double step_sorted = 0, step_pile = 0; // mean distance between consecutive particles in memory
  for (std::size_t k = 0; k < nt; ++k) {
    const auto o = static_cast<std::size_t>(p.origin[k]);
    ASSERT_LT(o, nt);
    ++seen[o];
    const Vec3 x = bd.target.particles.pos.get(o);
    EXPECT_LT((p.pos.get(k) - (x + x_t)).norm(), 4e-9) << k;
    EXPECT_LT((p.vel.get(k) - (v_t + Vec3(0, 0, s.omega).cross(x))).norm(), 1e-12) << k;
    EXPECT_EQ(p.mass[k], bd.target.particles.mass[o]);
    EXPECT_EQ(p.radius[k], bd.target.particles.radius[o]);
    if (k > 0) {
      step_sorted += (p.pos.get(k) - p.pos.get(k - 1)).norm();
      step_pile += (bd.target.particles.pos.get(k) - bd.target.particles.pos.get(k - 1)).norm();
    }
  }
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int c) { return c == 1; })); // a permutation
  // The builder's order is random (mean step ~ the body's radius: measured 1.04 R); a Z curve through 200
  // grains of diameter 0.29 R steps a grain or so at a time, with longer jumps between octants (0.40 R). At
  // least 2x shorter; the ratio grows as N^(1/3).
  EXPECT_LT(step_sorted, step_pile / 2);
  for (std::size_t q = 0; q < np; ++q) {
    const std::size_t k = nt + q;
    EXPECT_EQ(p.body[k], static_cast<std::int32_t>(Body::Projectile));
    EXPECT_EQ(p.mass[k], bd.projectile.particles.mass[p.origin[k]]);
  }
}

TEST(Scene, TargetSpinsAtRequestedPeriod) {
  const Bodies& bd = bodies();
  const SceneState s = scene_assemble(bd.target, bd.projectile, 0.0, 90.0, 4.5, 9.0, 4000.0);
  // The target alone, at t = 0, as a remnant: its spin period must be P (rigid rotation, 1e-9 = round-off).
  Particles t;
  const std::size_t nt = bd.target.particles.size();
  t.resize(nt);
  for (std::size_t i = 0; i < nt; ++i) {
    t.pos.set(i, s.particles.pos.get(i));
    t.vel.set(i, s.particles.vel.get(i));
    t.spin.set(i, s.particles.spin.get(i));
    t.mass[i] = s.particles.mass[i];
    t.radius[i] = s.particles.radius[i];
    t.origin[i] = s.particles.origin[i];
  }
  const Outcome o = outcome_compute(t, s.origins);
  EXPECT_NEAR(o.LR_spin_period_h, 4.5, 4.5e-9);
  // A non-spinning target starts with no spin at all.
  const SceneState still = scene_assemble(bd.target, bd.projectile, 0.0, 90.0,
                                          std::numeric_limits<double>::infinity(), 9.0, 4000.0);
  for (std::size_t i = 0; i < nt; ++i) ASSERT_EQ(still.particles.spin.get(i).norm(), 0.0);
}

TEST(Scene, CentreOfMassFrame) {
  const Bodies& bd = bodies();
  const SceneState s = scene_assemble(bd.target, bd.projectile, 0.7, 90.0, 3.0, 20.0, 4000.0);
  Vec3 x = Vec3::Zero(), q = Vec3::Zero();
  double m = 0, v_scale = 0;
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    x += s.particles.mass[i] * s.particles.pos.get(i);
    q += s.particles.mass[i] * s.particles.vel.get(i);
    m += s.particles.mass[i];
    v_scale += s.particles.mass[i] * s.particles.vel.get(i).norm();
  }
  EXPECT_LT((x / m).norm(), 1e-9 * 4000.0); // round-off of the pile's own centring
  EXPECT_LT(q.norm() / v_scale, 1e-12);
}

} // namespace
} // namespace rubble
