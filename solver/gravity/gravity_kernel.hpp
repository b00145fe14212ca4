// The cubic-spline softened pair interaction (Monaghan & Lattanzio 1985; Hernquist & Katz 1989), support h,
// and the vectorised near-field sum shared by the direct and the tree code.
//
// With u = r/h, the potential of a unit mass is phi(r) = W(u)/h with
//   W = 16/3 u^2 - 48/5 u^4 + 32/5 u^5 - 14/5                                  (0 <= u < 1/2)
//   W = 1/(15u) + 32/3 u^2 - 16 u^3 + 48/5 u^4 - 32/15 u^5 - 16/5              (1/2 <= u < 1)
//   W = -1/u                                                                      (u >= 1, Newtonian)
// and the acceleration toward the source is r g(u)/h^3, g = W'(u)/u:
//   g = 32/3 - 192/5 u^2 + 32 u^3                                               (0 <= u < 1/2)
//   g = 64/3 - 48 u + 192/5 u^2 - 32/3 u^3 - 1/(15 u^3)                          (1/2 <= u < 1)
//   g = 1/u^3                                                                     (u >= 1)
// Written branch-free (selects) so that the pair loops vectorise; G is applied by the caller.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace rubble::gravity {

struct Softening {
  double h, h2, h3, hinv, hinv3; // h^k and 1/h^k (h > 0)
  explicit Softening(double h_) : h(h_), h2(h_ * h_), h3(h_ * h_ * h_), hinv(1.0 / h_), hinv3(1.0 / h3) {}
};

// For squared separation r2 >= 0 and rinv ~ 1/sqrt(r2): fac with a = m fac (x_j - x_i), pot with phi = m pot.
// Exactly the Newtonian expressions for r2 >= h^2. r2 == 0 (coincident particles) is the inner piece with
// u = 0; whatever rinv is there is only selected away.
inline void pair_softened(double r2, double rinv, const Softening& s, double& fac, double& pot) {
  const double rinv3 = rinv * rinv * rinv;
  const double u = r2 > 0.0 ? r2 * rinv * s.hinv : 0.0;
  const double u2 = u * u;
  const double u3 = u2 * u;
  const double uinv = rinv * s.h;
  const double uinv3 = rinv3 * s.h3;
  const double g_in = 32.0 / 3.0 + u2 * (-192.0 / 5.0 + 32.0 * u);
  const double g_out = 64.0 / 3.0 - 48.0 * u + 192.0 / 5.0 * u2 - 32.0 / 3.0 * u3 - uinv3 / 15.0;
  const double w_in = -14.0 / 5.0 + u2 * (16.0 / 3.0 + u2 * (-48.0 / 5.0 + 32.0 / 5.0 * u));
  const double w_out =
      uinv / 15.0 - 16.0 / 5.0 + u2 * (32.0 / 3.0 + u * (-16.0 + u * (48.0 / 5.0 - 32.0 / 15.0 * u)));
  const bool inner = u < 0.5;
  const bool newton = r2 >= s.h2;
  fac = newton ? rinv3 : s.hinv3 * (inner ? g_in : g_out);
  pot = newton ? -rinv : s.hinv * (inner ? w_in : w_out);
}

inline void pair_newton(double rinv, double& fac, double& pot) {
  fac = rinv * rinv * rinv;
  pot = -rinv;
}

// Pair loops run over blocks this long, so that the spline pass below covers a short index range.
constexpr std::size_t kPairBlock = 256;

// Field of sources j in [j0, j1) at (xi, yi, zi), added to (ax, ay, az) and phi (G applied by the caller).
// Per block: a Newtonian pass over the pairs with r >= h that also finds the index range of pairs with r < h,
// then the (3x costlier) spline over that range only; in tree order those few neighbours sit close together.
// sqrt + divide (vectorised thanks to -fno-math-errno) measured faster here than rsqrt14 + Newton steps.
// `omp simd reduction` permits the vector (reordered) sums without -ffast-math; the order is fixed at
// compile time, so results are reproducible.
template <bool Softened>
void near_field_accumulate(const double* x, const double* y, const double* z, const double* m, std::size_t j0,
                           std::size_t j1, double xi, double yi, double zi, const Softening& s, double& ax,
                           double& ay, double& az, double& phi) {
  const double h2 = Softened ? s.h2 : 0.0;
  double sx = 0.0, sy = 0.0, sz = 0.0, sp = 0.0;
  for (std::size_t b0 = j0; b0 < j1; b0 += kPairBlock) {
    const auto nb = static_cast<std::int64_t>(j1 - b0 < kPairBlock ? j1 - b0 : kPairBlock);
    const double *xb = x + b0, *yb = y + b0, *zb = z + b0, *mb = m + b0;
    std::int64_t lo = nb, hi = -1; // index range of the softened pairs
#pragma omp simd reduction(+ : sx, sy, sz, sp) reduction(min : lo) reduction(max : hi)
    for (std::int64_t j = 0; j < nb; ++j) {
      const double dx = xb[j] - xi, dy = yb[j] - yi, dz = zb[j] - zi;
      const double r2 = dx * dx + dy * dy + dz * dz;
      const bool newton = r2 >= h2;
      const double rinv = newton ? 1.0 / std::sqrt(r2) : 0.0;
      const double fac = mb[j] * rinv * rinv * rinv;
      sx += fac * dx;
      sy += fac * dy;
      sz += fac * dz;
      sp -= mb[j] * rinv;
      lo = !newton && j < lo ? j : lo;
      hi = !newton && j > hi ? j : hi;
    }
    if constexpr (Softened) {
#pragma omp simd reduction(+ : sx, sy, sz, sp)
      for (std::int64_t j = lo; j <= hi; ++j) {
        const double dx = xb[j] - xi, dy = yb[j] - yi, dz = zb[j] - zi;
        const double r2 = dx * dx + dy * dy + dz * dz;
        double fac, pot;
        pair_softened(r2, 1.0 / std::sqrt(r2), s, fac, pot);
        const bool soft = r2 < h2;
        fac = soft ? fac * mb[j] : 0.0;
        sx += fac * dx;
        sy += fac * dy;
        sz += fac * dz;
        sp += soft ? pot * mb[j] : 0.0;
      }
    }
  }
  ax += sx;
  ay += sy;
  az += sz;
  phi += sp;
}

} // namespace rubble::gravity
