// The cubic-spline softened pair interaction (Monaghan & Lattanzio 1985; Hernquist & Katz 1989), support h.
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

namespace rubble::gravity {

struct Softening {
  double h2, hinv, hinv3; // h^2, 1/h, 1/h^3 (h > 0)
  explicit Softening(double h) : h2(h * h), hinv(1.0 / h), hinv3(1.0 / (h * h * h)) {}
};

// For squared separation r2 >= 0: fac with a = m fac (x_j - x_i), pot with phi = m pot. Exactly the Newtonian
// expressions for r2 >= h^2.
inline void pair_softened(double r2, const Softening& s, double& fac, double& pot) {
  // r2 == 0 (coincident particles) is the inner piece: u = 0, and the infinite rinv is only selected away.
  const double r = std::sqrt(r2);
  const double rinv = 1.0 / r;
  const double rinv3 = rinv * rinv * rinv;
  const double u = r * s.hinv;
  const double u2 = u * u;
  const double u3 = u2 * u;
  // 1/u and 1/u^3 through rinv: one square root and one division per pair.
  const double uinv = rinv / s.hinv;
  const double uinv3 = rinv3 / s.hinv3;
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

inline void pair_newton(double r2, double& fac, double& pot) {
  const double rinv = 1.0 / std::sqrt(r2);
  fac = rinv * rinv * rinv;
  pot = -rinv;
}

} // namespace rubble::gravity
