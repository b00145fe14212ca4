#include "solver/contact/material.hpp"

namespace rubble {
namespace {

// Rebound speed of the clamped oscillator s'' = -max(0, s + 2 zeta s'), s(0) = 0, s'(0) = 1 (RK4; the
// contact lasts ~pi, so 2e4 steps resolve it to ~1e-12).
double clamped_rebound(double zeta) {
  const double h = 2e-4;
  double s = 0.0, v = 1.0;
  auto acc = [zeta](double x, double u) { return -std::max(0.0, x + 2.0 * zeta * u); };
  for (int i = 0; i < 200000; ++i) {
    const double k1s = v, k1v = acc(s, v);
    const double k2s = v + 0.5 * h * k1v, k2v = acc(s + 0.5 * h * k1s, v + 0.5 * h * k1v);
    const double k3s = v + 0.5 * h * k2v, k3v = acc(s + 0.5 * h * k2s, v + 0.5 * h * k2v);
    const double k4s = v + h * k3v, k4v = acc(s + h * k3s, v + h * k3v);
    s += h / 6.0 * (k1s + 2 * k2s + 2 * k3s + k4s);
    v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    // Once the force has vanished on the way out it stays zero: the speed is final.
    if (v < 0.0 && (s <= 0.0 || s + 2.0 * zeta * v <= 0.0)) return -v;
  }
  return -v;
}

} // namespace

double damping_ratio_clamped(double eps) {
  if (eps >= 1.0) return 0.0;
  double lo = 0.0, hi = 1.0; // zeta = 1 (critical) already returns slowly; grow if needed
  while (clamped_rebound(hi) > eps) hi *= 2.0;
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    (clamped_rebound(mid) > eps ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

} // namespace rubble
