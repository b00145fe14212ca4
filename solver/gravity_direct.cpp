// Direct O(N^2) summation: the reference for the tree and the method for small N.
#include "solver/gravity.hpp"
#include "solver/gravity_kernel.hpp"
#include "solver/parallel.hpp"

#include <cstddef>
#include <stdexcept>

namespace rubble::gravity {
namespace {

template <bool Softened>
double direct_sum(const Vec3Array& pos, std::span<const double> mass, double h, Vec3Array& acc) {
  const std::size_t n = pos.size();
  const Softening s(Softened ? h : 1.0);
  std::vector<double> phi(n);
  const double *x = pos.x.data(), *y = pos.y.data(), *z = pos.z.data(), *m = mass.data();
  // Full rows (each pair evaluated twice) keep each particle's sum on one thread: no write conflicts and a
  // result independent of the thread count. The self term is excluded by splitting the row at i.
// Small N (e.g. two bodies) stays serial: a parallel region would cost more than the sum.
#pragma omp parallel for schedule(static) num_threads(threads_for(n))
  for (std::size_t i = 0; i < n; ++i) {
    double ax = 0.0, ay = 0.0, az = 0.0, p = 0.0;
    near_field_accumulate<Softened>(x, y, z, m, 0, i, x[i], y[i], z[i], s, ax, ay, az, p);
    near_field_accumulate<Softened>(x, y, z, m, i + 1, n, x[i], y[i], z[i], s, ax, ay, az, p);
    acc.x[i] = G * ax;
    acc.y[i] = G * ay;
    acc.z[i] = G * az;
    phi[i] = p;
  }
  // Serial sum in index order: deterministic. Each pair appears twice in sum m_i phi_i.
  double energy = 0.0;
  for (std::size_t i = 0; i < n; ++i) energy += m[i] * phi[i];
  return 0.5 * G * energy;
}

} // namespace

double direct_compute(const Vec3Array& pos, std::span<const double> mass, double softening, Vec3Array& acc) {
  if (mass.size() != pos.size()) throw std::invalid_argument("gravity: pos and mass sizes differ");
  if (softening < 0.0) throw std::invalid_argument("gravity: negative softening");
  acc.resize(pos.size());
  return softening > 0.0 ? direct_sum<true>(pos, mass, softening, acc)
                         : direct_sum<false>(pos, mass, 0.0, acc);
}

double compute(const Vec3Array& pos, std::span<const double> mass, const Options& opt, Vec3Array& acc) {
  if (opt.method == Method::Direct) return direct_compute(pos, mass, opt.softening, acc);
  Tree tree;
  tree.build(pos, mass, opt);
  return tree.walk(acc);
}

} // namespace rubble::gravity
