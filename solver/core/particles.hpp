// Particle state as structure-of-arrays, double precision, SI units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry> // cross products
#include <cstddef>
#include <cstdint>
#include <vector>

namespace rubble {

using Vec3 = Eigen::Vector3d;

// Three parallel component arrays: x[i], y[i], z[i]. Kernels stream each component separately.
struct Vec3Array {
  std::vector<double> x, y, z;

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n, double value = 0.0) {
    x.assign(n, value);
    y.assign(n, value);
    z.assign(n, value);
  }
  void fill(double value) { resize(size(), value); }
  Vec3 get(std::size_t i) const { return {x[i], y[i], z[i]}; }
  void set(std::size_t i, const Vec3& v) {
    x[i] = v.x();
    y[i] = v.y();
    z[i] = v.z();
  }
  void add(std::size_t i, const Vec3& v) {
    x[i] += v.x();
    y[i] += v.y();
    z[i] += v.z();
  }
  void push_back(const Vec3& v) {
    x.push_back(v.x());
    y.push_back(v.y());
    z.push_back(v.z());
  }
};

enum class Body : std::int32_t { Target = 0, Projectile = 1 };

struct Particles {
  Vec3Array pos;                    // m
  Vec3Array vel;                    // m/s
  Vec3Array spin;                   // angular velocity, rad/s
  std::vector<double> mass;         // kg
  std::vector<double> radius;       // m
  std::vector<std::int32_t> body;   // Body as integer (0 target, 1 projectile)
  std::vector<std::int32_t> origin; // index of the particle in its own body's pile

  std::size_t size() const { return mass.size(); }
  void resize(std::size_t n) {
    pos.resize(n);
    vel.resize(n);
    spin.resize(n);
    mass.assign(n, 0.0);
    radius.assign(n, 0.0);
    body.assign(n, 0);
    origin.assign(n, 0);
  }
  double total_mass() const {
    double m = 0.0;
    for (double mi : mass) m += mi;
    return m;
  }
};

} // namespace rubble
