#include "solver/scene/replica.hpp"

#include <cmath>
#include <numbers>

namespace rubble {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t replica_rotation_seed(std::uint64_t seed, int replica) {
  // Two rounds so that neighbouring (seed, k) pairs give unrelated streams.
  return splitmix64(splitmix64(seed) ^ (0x5bd1e995ULL * static_cast<std::uint64_t>(replica)));
}

Eigen::Matrix3d rotation_uniform(std::uint64_t rotation_seed) {
  std::uint64_t state = rotation_seed;
  const auto uniform = [&state] { // [0, 1) from the top 53 bits
    state = splitmix64(state);
    return static_cast<double>(state >> 11) * 0x1.0p-53;
  };
  const double u1 = uniform(), u2 = uniform(), u3 = uniform();
  const double a = std::sqrt(1.0 - u1), c = std::sqrt(u1);
  const double t2 = 2.0 * std::numbers::pi * u2, t3 = 2.0 * std::numbers::pi * u3;
  const Eigen::Quaterniond q(c * std::cos(t3), a * std::sin(t2), a * std::cos(t2), c * std::sin(t3));
  return q.normalized().toRotationMatrix();
}

Eigen::Matrix3d replica_rotation(std::uint64_t seed, int replica) {
  if (replica <= 0) return Eigen::Matrix3d::Identity();
  return rotation_uniform(replica_rotation_seed(seed, replica));
}

void pile_rotate(Pile& pile, const Eigen::Matrix3d& rotation) {
  auto& p = pile.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.pos.set(i, rotation * p.pos.get(i));
    p.vel.set(i, rotation * p.vel.get(i));
    p.spin.set(i, rotation * p.spin.get(i));
  }
}

} // namespace rubble
