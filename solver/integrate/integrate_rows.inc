// The integrator's passes, compiled once per SIMD target by Highway (simulation.cpp includes this file through
// hwy/foreach_target.h, then once more for the static target; HWY_DYNAMIC_DISPATCH chooses, as for the
// gravity and contact kernels). No include guard: included once per target.
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace rubble::integrate_rows {
namespace HWY_NAMESPACE {

// Rows [lo, hi) of kick_drift_predict (see there). Returns a non-finite flag and a moved-too-far flag:
// integer OR reductions, which vectorise (floating-point sums and maxima would not, without reassociation).
template <bool kGravity, int kKicks, bool kSpins, bool kStale>
std::pair<bool, bool> pass_rows(const PassArrays& a, std::size_t lo, std::size_t hi, double dt,
                                double gravity_h) {
  const double h = 0.5 * dt;
  std::uint64_t bad = 0, moved = 0;
  constexpr std::uint64_t kExp = 0x7ff0000000000000ULL;
  auto nonfinite = [](double v) {
    return static_cast<std::uint64_t>((std::bit_cast<std::uint64_t>(v) & kExp) == kExp);
  };
#pragma GCC ivdep
  for (std::size_t i = lo; i < hi; ++i) {
    double vx = a.vx[i], vy = a.vy[i], vz = a.vz[i];
    if constexpr (kGravity) {
      vx += gravity_h * a.gx[i];
      vy += gravity_h * a.gy[i];
      vz += gravity_h * a.gz[i];
    }
    const double c = h * a.inv_m[i];
    const double fx = a.fx[i], fy = a.fy[i], fz = a.fz[i];
    for (int k = 0; k < kKicks; ++k) {
      vx += c * fx;
      vy += c * fy;
      vz += c * fz;
    }
    const double x = a.x[i] + dt * vx, y = a.y[i] + dt * vy, z = a.z[i] + dt * vz;
    a.x[i] = x;
    a.y[i] = y;
    a.z[i] = z;
    a.vx[i] = vx;
    a.vy[i] = vy;
    a.vz[i] = vz;
    a.px[i] = vx + c * fx;
    a.py[i] = vy + c * fy;
    a.pz[i] = vz + c * fz;
    double wx = a.wx[i], wy = a.wy[i], wz = a.wz[i];
    if constexpr (kSpins) {
      const double b = h * a.inv_i[i];
      const double tx = a.tx[i], ty = a.ty[i], tz = a.tz[i];
      for (int k = 0; k < kKicks; ++k) {
        wx += b * tx;
        wy += b * ty;
        wz += b * tz;
      }
      a.wx[i] = wx;
      a.wy[i] = wy;
      a.wz[i] = wz;
      a.qx[i] = wx + b * tx;
      a.qy[i] = wy + b * ty;
      a.qz[i] = wz + b * tz;
    }
    bad |= nonfinite(x) | nonfinite(y) | nonfinite(z) | nonfinite(vx) | nonfinite(vy) | nonfinite(vz) |
           nonfinite(wx) | nonfinite(wy) | nonfinite(wz);
    if constexpr (kStale) {
      const double dx = x - a.bx[i], dy = y - a.by[i], dz = z - a.bz[i];
      // NaN counts as moved.
      moved |= static_cast<std::uint64_t>(!(dx * dx + dy * dy + dz * dz <= a.limit2[i]));
    }
  }
  return {bad != 0, moved != 0};
}

// Rows [lo, hi) of kick_close (see there).
template <bool kGravity, bool kSpins>
void close_rows(const PassArrays& a, std::size_t lo, std::size_t hi, double dt, double gravity_h) {
  const double h = 0.5 * dt;
#pragma GCC ivdep
  for (std::size_t i = lo; i < hi; ++i) {
    const double c = h * a.inv_m[i];
    double vx = a.vx[i] + c * a.fx[i], vy = a.vy[i] + c * a.fy[i], vz = a.vz[i] + c * a.fz[i];
    if constexpr (kGravity) {
      vx += gravity_h * a.gx[i];
      vy += gravity_h * a.gy[i];
      vz += gravity_h * a.gz[i];
    }
    a.vx[i] = vx;
    a.vy[i] = vy;
    a.vz[i] = vz;
    if constexpr (kSpins) {
      const double b = h * a.inv_i[i];
      a.wx[i] += b * a.tx[i];
      a.wy[i] += b * a.ty[i];
      a.wz[i] += b * a.tz[i];
    }
  }
}

// The passes for the flag bits (kPass* and kClose* of simulation.cpp), for this target.
template <unsigned kBits>
constexpr PassFn pass_for() {
  return &pass_rows<(kBits & kPassGravity) != 0, (kBits & kPassTwoKicks) != 0 ? 2 : 1,
                    (kBits & kPassSpins) != 0, (kBits & kPassStale) != 0>;
}
template <unsigned kBits>
constexpr CloseFn close_for() {
  return &close_rows<(kBits & kCloseGravity) != 0, (kBits & kCloseSpins) != 0>;
}
template <unsigned... kBits>
constexpr std::array<PassFn, sizeof...(kBits)> pass_table(std::integer_sequence<unsigned, kBits...>) {
  return {pass_for<kBits>()...};
}
template <unsigned... kBits>
constexpr std::array<CloseFn, sizeof...(kBits)> close_table(std::integer_sequence<unsigned, kBits...>) {
  return {close_for<kBits>()...};
}
// This version's target, for tests that check the dispatch follows a forced target.
const char* RowsTarget() {
  return hwy::TargetName(HWY_TARGET);
}
PassFn PassPick(unsigned bits) {
  static constexpr auto table = pass_table(std::make_integer_sequence<unsigned, kPassCombinations>{});
  return table[bits];
}
CloseFn ClosePick(unsigned bits) {
  static constexpr auto table = close_table(std::make_integer_sequence<unsigned, kCloseCombinations>{});
  return table[bits];
}

} // namespace HWY_NAMESPACE
} // namespace rubble::integrate_rows
HWY_AFTER_NAMESPACE();
