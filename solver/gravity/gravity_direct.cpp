// Direct O(N^2) summation: the method for small N (mixed precision, gravity_simd.hpp) and, in double, the
// reference the fast kernels are tested against.
#include "solver/core/parallel.hpp"
#include "solver/gravity/gravity.hpp"
#include "solver/gravity/gravity_kernel.hpp"
#include "solver/gravity/gravity_simd.hpp"

#include <algorithm>
#include <cstddef>
#include <stdexcept>

namespace rubble::gravity {
namespace {

void inputs_check(const Vec3Array& pos, std::span<const double> mass, double softening) {
  if (mass.size() != pos.size()) throw std::invalid_argument("gravity: pos and mass sizes differ");
  if (softening < 0.0) throw std::invalid_argument("gravity: negative softening");
}

template <bool Softened>
double reference_sum(const Vec3Array& pos, std::span<const double> mass, double h, Vec3Array& acc) {
  const std::size_t n = pos.size();
  const Softening s(Softened ? h : 1.0);
  std::vector<double> phi(n);
  const double *x = pos.x.data(), *y = pos.y.data(), *z = pos.z.data(), *m = mass.data();
  // Full rows (each pair evaluated twice) keep each particle's sum on one thread: no write conflicts and a
  // result independent of the thread count. The self term is excluded by splitting the row at i.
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

double direct_compute_reference(const Vec3Array& pos, std::span<const double> mass, double softening,
                                Vec3Array& acc) {
  inputs_check(pos, mass, softening);
  acc.resize(pos.size());
  return softening > 0.0 ? reference_sum<true>(pos, mass, softening, acc)
                         : reference_sum<false>(pos, mass, 0.0, acc);
}

double direct_compute(const Vec3Array& pos, std::span<const double> mass, double softening, Vec3Array& acc) {
  inputs_check(pos, mass, softening);
  const std::size_t n = pos.size();
  acc.resize(n); // zero-filled: the kernel adds to it
  if (n == 0) return 0.0;
  // Float coordinates relative to the bounding box's centre (gravity_simd.hpp).
  double origin[3];
  const std::vector<double>* comp[3] = {&pos.x, &pos.y, &pos.z};
  for (int a = 0; a < 3; ++a) {
    const auto [lo, hi] = std::minmax_element(comp[a]->begin(), comp[a]->end());
    origin[a] = 0.5 * (*lo + *hi);
  }
  const std::size_t padded = (n + simd::kSinkPad - 1) / simd::kSinkPad * simd::kSinkPad;
  std::vector<float> xf(padded), yf(padded), zf(padded), mf(n);
  for (std::size_t i = 0; i < padded; ++i) {
    const std::size_t k = std::min(i, n - 1); // padding repeats the last sink; its results are not kept
    xf[i] = static_cast<float>(pos.x[k] - origin[0]);
    yf[i] = static_cast<float>(pos.y[k] - origin[1]);
    zf[i] = static_cast<float>(pos.z[k] - origin[2]);
  }
  for (std::size_t i = 0; i < n; ++i) mf[i] = static_cast<float>(mass[i]);
  std::vector<double> phi(n, 0.0);
  const simd::Sources sources{xf.data(), yf.data(), zf.data(), mf.data(), n};
  // Each sink's sum is computed by one thread over all sources in index order: the result does not depend
  // on the thread count. Blocks of kSinkPad sinks keep each block's arrays aligned to whole vectors.
  const auto blocks = static_cast<std::int64_t>(padded / simd::kSinkPad);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_for(n))
  for (std::int64_t b = 0; b < blocks; ++b) {
    const std::size_t i0 = static_cast<std::size_t>(b) * simd::kSinkPad;
    const simd::Sinks sinks{
        xf.data() + i0,    yf.data() + i0,    zf.data() + i0,    std::min(simd::kSinkPad, n - i0),
        acc.x.data() + i0, acc.y.data() + i0, acc.z.data() + i0, phi.data() + i0};
    simd::near_field(sinks, sources, static_cast<float>(softening));
  }
  double energy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    acc.x[i] *= G;
    acc.y[i] *= G;
    acc.z[i] *= G;
    energy += mass[i] * phi[i];
  }
  return 0.5 * G * energy;
}

double compute(const Vec3Array& pos, std::span<const double> mass, const Options& opt, Vec3Array& acc) {
  if (opt.method == Method::Direct) return direct_compute(pos, mass, opt.softening, acc);
  Tree tree;
  tree.build(pos, mass, opt);
  return tree.walk(acc);
}

} // namespace rubble::gravity
