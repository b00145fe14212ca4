#include "solver/outcome/outcome_shape.hpp"

#include "solver/core/physics.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rubble {

RemnantRotation remnant_rotation(const Particles& p, const std::vector<std::uint8_t>& member) {
  std::vector<std::size_t> members;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (member[i]) members.push_back(i);
  return remnant_rotation(p, members);
}

RemnantRotation remnant_rotation(const Particles& p, const std::vector<std::size_t>& members) {
  double M = 0.0;
  Vec3 MX = Vec3::Zero(), MV = Vec3::Zero();
  for (const std::size_t i : members) {
    M += p.mass[i];
    MX += p.mass[i] * p.pos.get(i);
    MV += p.mass[i] * p.vel.get(i);
  }
  if (!(M > 0.0)) throw std::invalid_argument("remnant_rotation: remnant has no mass");
  const Vec3 X = MX / M, V = MV / M;

  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  Vec3 L = Vec3::Zero();
  for (const std::size_t i : members) {
    const double m = p.mass[i];
    const double own = 0.4 * m * p.radius[i] * p.radius[i];
    const Vec3 d = p.pos.get(i) - X;
    I += (own + m * d.squaredNorm()) * Eigen::Matrix3d::Identity() - m * d * d.transpose();
    L += m * d.cross(p.vel.get(i) - V) + own * p.spin.get(i);
  }

  RemnantRotation rot;
  // I is symmetric positive definite (every sphere adds to the diagonal), so LDLT is safe and accurate.
  rot.omega = I.ldlt().solve(L);
  const double w = rot.omega.norm();
  rot.spin_period_h =
      w < kSpinRateZero ? std::numeric_limits<double>::infinity() : physics::period_h_from_omega(w);

  // Uniform ellipsoid: I_a = M (b^2 + c^2) / 5 etc., so a^2 = 5 (I_b + I_c - I_a) / (2 M). The smallest
  // moment belongs to the longest axis. Eigenvalues come back in increasing order.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I, Eigen::EigenvaluesOnly);
  const Vec3 lam = eig.eigenvalues();
  const double k = 2.5 / M;
  const double a2 = std::max(0.0, k * (lam[1] + lam[2] - lam[0]));
  const double b2 = std::max(0.0, k * (lam[0] + lam[2] - lam[1]));
  const double c2 = std::max(0.0, k * (lam[0] + lam[1] - lam[2]));
  if (a2 > 0.0) {
    rot.b_over_a = std::sqrt(b2 / a2);
    rot.c_over_a = std::sqrt(c2 / a2);
  }
  return rot;
}

} // namespace rubble
