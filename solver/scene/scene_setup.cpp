#include "solver/scene/scene_setup.hpp"

#include "solver/core/morton.hpp"
#include "solver/core/physics.hpp"

#include <cmath>
#include <fmt/format.h>
#include <numbers>
#include <stdexcept>

namespace rubble {
namespace {

using Vec2 = Eigen::Vector2d;

// Relative two-body acceleration.
Vec2 kepler_acc(const Vec2& r, double gm) {
  return -gm * r / std::pow(r.norm(), 3);
}

} // namespace

Approach approach_compute(double gm, double r_contact, double v_imp, double b, double delta_deg,
                          double d_start) {
  // Orbit plane coordinates: contact at (r_contact, 0), velocity pointing inward at angle theta to the line
  // of centres. Integrate backwards in time (RK4, step a small fraction of the local crossing time).
  const double theta = std::asin(std::clamp(b, -1.0, 1.0));
  Vec2 r(r_contact, 0.0);
  Vec2 v(-v_imp * std::cos(theta), v_imp * std::sin(theta));
  const double energy = 0.5 * v_imp * v_imp - gm / r_contact;
  if (energy < 0.0) {
    const double h = r_contact * v_imp * std::sin(theta);
    const double a = -gm / (2.0 * energy);
    const double e = std::sqrt(std::max(0.0, 1.0 - h * h / (gm * a)));
    if (a * (1.0 + e) < d_start)
      throw std::invalid_argument(fmt::format(
          "v_imp_mps = {:.4g} is below the mutual escape speed ({:.4g} m/s): the bound orbit's apoapsis "
          "({:.4g} m) never reaches the start distance ({:.4g} m); raise v_imp_mps or lower "
          "start_distance_Rt",
          v_imp, std::sqrt(2.0 * gm / r_contact), a * (1.0 + e), d_start));
  }
  double t = 0.0;
  while (r.norm() < d_start) {
    const double h = -1e-3 * r.norm() / std::max(v.norm(), 1e-12);
    const Vec2 k1r = v, k1v = kepler_acc(r, gm);
    const Vec2 k2r = v + 0.5 * h * k1v, k2v = kepler_acc(r + 0.5 * h * k1r, gm);
    const Vec2 k3r = v + 0.5 * h * k2v, k3v = kepler_acc(r + 0.5 * h * k2r, gm);
    const Vec2 k4r = v + h * k3v, k4v = kepler_acc(r + h * k3r, gm);
    Vec2 r_next = r + h / 6.0 * (k1r + 2 * k2r + 2 * k3r + k4r);
    Vec2 v_next = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (r_next.norm() >= d_start) {
      // Land exactly on d_start: linear interpolation of the last step is ample (steps are 1e-3 of r).
      const double f = (d_start - r.norm()) / (r_next.norm() - r.norm());
      r = r + f * (r_next - r);
      v = v + f * (v_next - v);
      t += f * h;
      break;
    }
    r = r_next;
    v = v_next;
    t += h;
  }
  // Rotate the plane so the initial velocity is along -u (plane x axis = u, y axis = +y of the scene), then
  // mirror so that the offset is on +y for b > 0.
  const double phi = std::atan2(v.y(), v.x());
  const double rot = std::numbers::pi - phi;
  const Eigen::Rotation2Dd R(rot);
  Vec2 r0 = R * r, v0 = R * v;
  if ((b > 0.0 && r0.y() < 0.0) || (b < 0.0 && r0.y() > 0.0)) {
    r0.y() = -r0.y();
    v0.y() = -v0.y();
  }
  const double delta = delta_deg * std::numbers::pi / 180.0;
  const Vec3 u(std::sin(delta), 0.0, std::cos(delta)), y(0.0, 1.0, 0.0);
  Approach out;
  out.r = r0.x() * u + r0.y() * y;
  out.v = v0.x() * u + v0.y() * y;
  out.time_to_contact = -t;
  return out;
}

SceneState scene_assemble(const Pile& target, const Pile& projectile, double b, double delta_deg,
                          double P_spin_h, double v_imp, double start_distance, bool target_carries_spin) {
  const Particles& pt = target.particles;
  const Particles& pp = projectile.particles;
  const double M_t = pt.total_mass(), M_p = pp.total_mass(), M = M_t + M_p;
  const double r_contact = target.measure.bulk_radius + projectile.measure.bulk_radius;

  SceneState s;
  s.approach = approach_compute(physics::G * M, r_contact, v_imp, b, delta_deg, start_distance);
  s.omega = physics::omega_from_period_h(P_spin_h);
  const Vec3 x_t = -(M_p / M) * s.approach.r, v_t = -(M_p / M) * s.approach.v;
  const Vec3 x_p = (M_t / M) * s.approach.r, v_p = (M_t / M) * s.approach.v;
  const Vec3 w(0.0, 0.0, s.omega);

  Particles& p = s.particles;
  const std::size_t nt = pt.size(), np = pp.size();
  p.resize(nt + np);
  // Each body's particles enter the run in Morton order of their place in the pile, not in the builder's
  // random order: neighbours in space are neighbours in memory, which the contact kernel's partner loads
  // and the direct sum's groups of sinks profit from. `origin` keeps the pile index.
  const std::vector<std::int32_t> target_order = morton_order(pt.pos),
                                  projectile_order = morton_order(pp.pos);
  for (std::size_t k = 0; k < nt; ++k) {
    const auto i = static_cast<std::size_t>(target_order[k]);
    const Vec3 x = pt.pos.get(i);
    p.pos.set(k, x + x_t);
    if (target_carries_spin) {
      p.vel.set(k, v_t + pt.vel.get(i));
      p.spin.set(k, pt.spin.get(i));
    } else { // rigid rotation: every particle moves with w x r and turns with w (no shear at start)
      p.vel.set(k, v_t + w.cross(x));
      p.spin.set(k, w);
    }
    p.mass[k] = pt.mass[i];
    p.radius[k] = pt.radius[i];
    p.body[k] = static_cast<std::int32_t>(Body::Target);
    p.origin[k] = static_cast<std::int32_t>(i);
  }
  for (std::size_t q = 0; q < np; ++q) {
    const std::size_t k = nt + q, i = static_cast<std::size_t>(projectile_order[q]);
    p.pos.set(k, pp.pos.get(i) + x_p);
    p.vel.set(k, v_p);
    p.mass[k] = pp.mass[i];
    p.radius[k] = pp.radius[i];
    p.body[k] = static_cast<std::int32_t>(Body::Projectile);
    p.origin[k] = static_cast<std::int32_t>(i);
  }
  s.origins = target_origins_compute(pt.pos);
  return s;
}

} // namespace rubble
