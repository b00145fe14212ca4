// Newtonian self-gravity, softened over the particle radius (METHOD 3).
//
// Softening: the Monaghan/Hernquist-Katz cubic-spline kernel with length h. Beyond r >= h the force is
// exactly Newtonian, so with h = 2 r_particle two touching (or separated) spheres attract exactly as point
// masses; only overlapping spheres feel a softened, finite force.
#pragma once

#include <span>

#include "solver/particles.hpp"

namespace rubble::gravity {

enum class Method { Direct, Tree };

struct Options {
  Method method = Method::Tree;
  double theta = 0.5;       // Barnes-Hut opening angle
  double softening = 0.0;   // spline softening length h, m (force Newtonian beyond h)
  int leaf_size = 8;        // max particles per tree leaf
  bool quadrupole = true;   // monopole + quadrupole (false: monopole only)
};

constexpr double G = 6.674e-11; // m^3 kg^-1 s^-2

// Accelerations (overwritten into acc, resized to N) and the total potential energy (J, each pair once).
double compute(const Vec3Array& pos, std::span<const double> mass, const Options& opt, Vec3Array& acc);

} // namespace rubble::gravity
