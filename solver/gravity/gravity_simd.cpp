// Highway kernels for gravity_simd.hpp, compiled once per target (foreach_target) and dispatched at run time.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "solver/gravity/gravity_simd.cpp"
#include "solver/gravity/gravity_simd.hpp"

#include <algorithm>
#include <cstdint>
#include <hwy/foreach_target.h> // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace rubble::gravity::simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Sources summed in float before the partial sum goes to the double accumulator: short enough that the
// float sum's rounding (~kChunk * 6e-8 at worst) stays below the 1/r approximation's error.
constexpr std::size_t kChunk = 64;

using DF = hn::ScalableTag<float>;
using VF = hn::Vec<DF>;

// 1/sqrt(r2) to ~1e-7 relative for r2 > 0 (anything for r2 == 0: the callers select it away).
HWY_INLINE VF rsqrt(DF d, VF r2) {
#if HWY_TARGET == HWY_SCALAR || HWY_TARGET == HWY_EMU128
  return hn::Div(hn::Set(d, 1.0f), hn::Sqrt(r2));
#else
  // Hardware estimate (12 bits on SSE4/AVX2, 14 on AVX-512) and one Newton step: y (1.5 - (r2/2) y^2).
  const VF y = hn::ApproximateReciprocalSqrt(r2);
  const VF e = hn::NegMulAdd(hn::Mul(hn::Set(d, 0.5f), r2), hn::Mul(y, y), hn::Set(d, 1.5f));
  return hn::Mul(y, e);
#endif
}

// Adds one lane vector of float partial sums to the double accumulators of sinks [i, i + count).
HWY_INLINE void flush(DF d, VF v, double* out, std::size_t i, std::size_t count) {
  HWY_ALIGN float lanes[hn::MaxLanes(DF())];
  hn::Store(v, d, lanes);
  for (std::size_t k = 0; k < count; ++k) out[i + k] += static_cast<double>(lanes[k]);
}

// The spline piece (gravity_kernel.hpp has the formulas) for the lanes with 0 < r2 < h^2, added to the sums.
HWY_INLINE void spline_add(DF d, VF dx, VF dy, VF dz, VF m, float h, VF& ax, VF& ay, VF& az, VF& phi) {
  const float hinv = 1.0f / h;
  const VF zero = hn::Zero(d);
  const VF r2 = hn::MulAdd(dz, dz, hn::MulAdd(dy, dy, hn::Mul(dx, dx)));
  // r = 0 is the sink itself (or a coincident particle, which a contact code never holds): no term.
  const auto soft = hn::And(hn::Lt(r2, hn::Set(d, h * h)), hn::Gt(r2, zero));
  const VF ri = hn::IfThenElseZero(soft, rsqrt(d, r2)); // finite everywhere
  const VF u = hn::Mul(hn::Mul(r2, ri), hn::Set(d, hinv));
  const VF u2 = hn::Mul(u, u);
  const VF u3 = hn::Mul(u2, u);
  const VF uinv = hn::Mul(ri, hn::Set(d, h));
  const VF uinv3 = hn::Mul(hn::Mul(uinv, uinv), uinv);
  const auto inner = hn::Lt(u, hn::Set(d, 0.5f));
  // g_in = 32/3 + u^2 (-192/5 + 32 u)
  const VF g_in =
      hn::MulAdd(u2, hn::MulAdd(hn::Set(d, 32.0f), u, hn::Set(d, -192.0f / 5.0f)), hn::Set(d, 32.0f / 3.0f));
  // g_out = 64/3 - 48 u + 192/5 u^2 - 32/3 u^3 - uinv^3 / 15
  VF g_out = hn::MulAdd(hn::Set(d, -32.0f / 3.0f), u3, hn::Mul(hn::Set(d, 192.0f / 5.0f), u2));
  g_out = hn::Add(g_out, hn::MulAdd(hn::Set(d, -48.0f), u, hn::Set(d, 64.0f / 3.0f)));
  g_out = hn::NegMulAdd(hn::Set(d, 1.0f / 15.0f), uinv3, g_out);
  // w_in = -14/5 + u^2 (16/3 + u^2 (-48/5 + 32/5 u))
  const VF w_in_inner = hn::MulAdd(hn::Set(d, 32.0f / 5.0f), u, hn::Set(d, -48.0f / 5.0f));
  const VF w_in =
      hn::MulAdd(u2, hn::MulAdd(u2, w_in_inner, hn::Set(d, 16.0f / 3.0f)), hn::Set(d, -14.0f / 5.0f));
  // w_out = uinv/15 - 16/5 + u^2 (32/3 + u (-16 + u (48/5 - 32/15 u)))
  VF w_out = hn::MulAdd(hn::Set(d, -32.0f / 15.0f), u, hn::Set(d, 48.0f / 5.0f));
  w_out = hn::MulAdd(u, w_out, hn::Set(d, -16.0f));
  w_out = hn::MulAdd(u, w_out, hn::Set(d, 32.0f / 3.0f));
  w_out = hn::MulAdd(u2, w_out, hn::MulAdd(hn::Set(d, 1.0f / 15.0f), uinv, hn::Set(d, -16.0f / 5.0f)));
  const VF fac = hn::IfThenElseZero(
      soft, hn::Mul(m, hn::Mul(hn::Set(d, hinv * hinv * hinv), hn::IfThenElse(inner, g_in, g_out))));
  const VF pot =
      hn::IfThenElseZero(soft, hn::Mul(m, hn::Mul(hn::Set(d, hinv), hn::IfThenElse(inner, w_in, w_out))));
  ax = hn::MulAdd(fac, dx, ax);
  ay = hn::MulAdd(fac, dy, ay);
  az = hn::MulAdd(fac, dz, az);
  phi = hn::Add(phi, pot);
}

// One chunk of at most kChunk sources [j0, j1) for the sink lanes (xi, yi, zi): the Newtonian pass over all
// of them (lanes closer than h contribute zero there) records, without branching, the sources that some lane
// has within h; a second pass adds the spline for those few.
template <bool Softened>
HWY_INLINE void near_chunk(DF d, VF xi, VF yi, VF zi, const Sources& src, std::size_t j0, std::size_t j1,
                           float h, VF& ax, VF& ay, VF& az, VF& phi) {
  const VF zero = hn::Zero(d);
  const VF h2 = hn::Set(d, h * h);
  std::uint32_t close[kChunk];
  std::size_t nclose = 0;
  for (std::size_t j = j0; j < j1; ++j) {
    const VF dx = hn::Sub(hn::Set(d, src.x[j]), xi);
    const VF dy = hn::Sub(hn::Set(d, src.y[j]), yi);
    const VF dz = hn::Sub(hn::Set(d, src.z[j]), zi);
    const VF r2 = hn::MulAdd(dz, dz, hn::MulAdd(dy, dy, hn::Mul(dx, dx)));
    // Newtonian lanes: r >= h (r > 0 unsoftened, which also drops the sink itself).
    const auto newton = Softened ? hn::Ge(r2, h2) : hn::Gt(r2, zero);
    const VF rinv = hn::IfThenElseZero(newton, rsqrt(d, r2));
    const VF mr = hn::Mul(hn::Set(d, src.m[j]), rinv);
    const VF mr3 = hn::Mul(mr, hn::Mul(rinv, rinv));
    ax = hn::MulAdd(mr3, dx, ax);
    ay = hn::MulAdd(mr3, dy, ay);
    az = hn::MulAdd(mr3, dz, az);
    phi = hn::Sub(phi, mr);
    if constexpr (Softened) {
      close[nclose] = static_cast<std::uint32_t>(j);
      nclose += hn::AllTrue(d, newton) ? 0 : 1;
    }
  }
  if constexpr (Softened) {
    for (std::size_t c = 0; c < nclose; ++c) {
      const std::size_t j = close[c];
      spline_add(d, hn::Sub(hn::Set(d, src.x[j]), xi), hn::Sub(hn::Set(d, src.y[j]), yi),
                 hn::Sub(hn::Set(d, src.z[j]), zi), hn::Set(d, src.m[j]), h, ax, ay, az, phi);
    }
  }
}

// Each vector of sink lanes against the sources in chunks of kChunk: chunk(xi, yi, zi, j0, j1, ax, ay, az,
// phi) adds one chunk's float sums, which then go to the sinks' double accumulators.
template <class Chunk>
HWY_INLINE void sinks_sum(const Sinks& sinks, std::size_t nsrc, const Chunk& chunk) {
  const DF d;
  const std::size_t lanes = hn::Lanes(d);
  const VF zero = hn::Zero(d);
  for (std::size_t i = 0; i < sinks.n; i += lanes) {
    const VF xi = hn::LoadU(d, sinks.x + i), yi = hn::LoadU(d, sinks.y + i), zi = hn::LoadU(d, sinks.z + i);
    const std::size_t count = std::min(lanes, sinks.n - i);
    for (std::size_t j0 = 0; j0 < nsrc; j0 += kChunk) {
      VF ax = zero, ay = zero, az = zero, phi = zero;
      chunk(xi, yi, zi, j0, std::min(nsrc, j0 + kChunk), ax, ay, az, phi);
      flush(d, ax, sinks.ax, i, count);
      flush(d, ay, sinks.ay, i, count);
      flush(d, az, sinks.az, i, count);
      flush(d, phi, sinks.phi, i, count);
    }
  }
}

void NearField(const Sinks& sinks, const Sources& src, float h) {
  const DF d;
  if (h > 0.0f) {
    sinks_sum(sinks, src.n,
              [&](VF xi, VF yi, VF zi, std::size_t j0, std::size_t j1, VF& ax, VF& ay, VF& az, VF& phi) {
                near_chunk<true>(d, xi, yi, zi, src, j0, j1, h, ax, ay, az, phi);
              });
  } else {
    sinks_sum(sinks, src.n,
              [&](VF xi, VF yi, VF zi, std::size_t j0, std::size_t j1, VF& ax, VF& ay, VF& az, VF& phi) {
                near_chunk<false>(d, xi, yi, zi, src, j0, j1, h, ax, ay, az, phi);
              });
  }
}

// Far field: with d from the sink to the cell's centre of mass, phi = -(M/r + dQd/(2 r^5)) and
// a = M d/r^3 - Q d/r^5 + 5/2 (dQd) d/r^7.
template <bool Quadrupole>
HWY_INLINE void far_chunk(DF d, VF xi, VF yi, VF zi, const Cells& c, std::size_t j0, std::size_t j1, VF& ax,
                          VF& ay, VF& az, VF& phi) {
  for (std::size_t j = j0; j < j1; ++j) {
    const VF dx = hn::Sub(hn::Set(d, c.x[j]), xi);
    const VF dy = hn::Sub(hn::Set(d, c.y[j]), yi);
    const VF dz = hn::Sub(hn::Set(d, c.z[j]), zi);
    const VF r2 = hn::MulAdd(dz, dz, hn::MulAdd(dy, dy, hn::Mul(dx, dx)));
    const VF m = hn::Set(d, c.m[j]);
    const VF rinv = rsqrt(d, r2);
    const VF rinv2 = hn::Mul(rinv, rinv);
    const VF mr = hn::Mul(m, rinv);
    if constexpr (Quadrupole) {
      const VF q0 = hn::Set(d, c.q0[j]), q1 = hn::Set(d, c.q1[j]), q2 = hn::Set(d, c.q2[j]);
      const VF q3 = hn::Set(d, c.q3[j]), q4 = hn::Set(d, c.q4[j]), q5 = hn::Set(d, c.q5[j]);
      const VF qx = hn::MulAdd(q2, dz, hn::MulAdd(q1, dy, hn::Mul(q0, dx)));
      const VF qy = hn::MulAdd(q4, dz, hn::MulAdd(q3, dy, hn::Mul(q1, dx)));
      const VF qz = hn::MulAdd(q5, dz, hn::MulAdd(q4, dy, hn::Mul(q2, dx)));
      const VF dqd = hn::MulAdd(dz, qz, hn::MulAdd(dy, qy, hn::Mul(dx, qx)));
      const VF rinv5 = hn::Mul(hn::Mul(rinv2, rinv2), rinv);
      const VF half_dqd_r5 = hn::Mul(hn::Set(d, 0.5f), hn::Mul(dqd, rinv5));
      // fac = M/r^3 + 5/2 dQd/r^7
      const VF fac = hn::Mul(hn::MulAdd(hn::Set(d, 5.0f), half_dqd_r5, mr), rinv2);
      ax = hn::NegMulAdd(rinv5, qx, hn::MulAdd(fac, dx, ax));
      ay = hn::NegMulAdd(rinv5, qy, hn::MulAdd(fac, dy, ay));
      az = hn::NegMulAdd(rinv5, qz, hn::MulAdd(fac, dz, az));
      phi = hn::Sub(phi, hn::Add(mr, half_dqd_r5));
    } else {
      const VF fac = hn::Mul(mr, rinv2);
      ax = hn::MulAdd(fac, dx, ax);
      ay = hn::MulAdd(fac, dy, ay);
      az = hn::MulAdd(fac, dz, az);
      phi = hn::Sub(phi, mr);
    }
  }
}

void FarField(const Sinks& sinks, const Cells& c, bool quadrupole) {
  const DF d;
  if (quadrupole) {
    sinks_sum(sinks, c.n,
              [&](VF xi, VF yi, VF zi, std::size_t j0, std::size_t j1, VF& ax, VF& ay, VF& az, VF& phi) {
                far_chunk<true>(d, xi, yi, zi, c, j0, j1, ax, ay, az, phi);
              });
  } else {
    sinks_sum(sinks, c.n,
              [&](VF xi, VF yi, VF zi, std::size_t j0, std::size_t j1, VF& ax, VF& ay, VF& az, VF& phi) {
                far_chunk<false>(d, xi, yi, zi, c, j0, j1, ax, ay, az, phi);
              });
  }
}

// Lane indices of the set bits of each 8-bit mask, in ascending order: out[k] = in[kCompress[mask][k]] for k
// < popcount(mask) packs the selected lanes to the front without branches.
struct CompressTable {
  std::uint8_t lane[256][kFanout];
  constexpr CompressTable() : lane{} {
    for (int m = 0; m < 256; ++m) {
      int k = 0;
      for (int b = 0; b < kFanout; ++b)
        if ((m >> b) & 1) lane[m][k++] = static_cast<std::uint8_t>(b);
    }
  }
};
constexpr CompressTable kCompress{};

HWY_INLINE std::int32_t append(std::int32_t* out, std::int32_t n, const std::int32_t* in, unsigned mask) {
  const std::uint8_t* lane = kCompress.lane[mask];
  for (int k = 0; k < kFanout; ++k) out[n + k] = in[lane[k]]; // writes kFanout, keeps popcount(mask)
  return n + static_cast<std::int32_t>(__builtin_popcount(mask));
}

// Same test as a scalar walk: the distance from the box to each child's centre of mass, in double.
WalkResult GroupWalk(const ChildBlock* blocks, std::int32_t root, const double lo[3], const double hi[3],
                     std::int32_t* cells, std::int32_t* leaves, std::int32_t* stack) {
  const hn::CappedTag<double, kFanout> d;
  using VD = hn::Vec<decltype(d)>;
  const std::size_t lanes = hn::Lanes(d);
  const VD zero = hn::Zero(d);
  const VD lox = hn::Set(d, lo[0]), loy = hn::Set(d, lo[1]), loz = hn::Set(d, lo[2]);
  const VD hix = hn::Set(d, hi[0]), hiy = hn::Set(d, hi[1]), hiz = hn::Set(d, hi[2]);
  VD candidates = zero;
  WalkResult r;
  std::int32_t top = 0;
  stack[top++] = root;
  while (top > 0) {
    const ChildBlock& b = blocks[stack[--top]];
    unsigned far = 0;
    for (std::size_t v = 0; v < kFanout; v += lanes) {
      const VD x = hn::Load(d, b.x + v), y = hn::Load(d, b.y + v), z = hn::Load(d, b.z + v);
      const VD dx = hn::Max(hn::Max(hn::Sub(lox, x), hn::Sub(x, hix)), zero);
      const VD dy = hn::Max(hn::Max(hn::Sub(loy, y), hn::Sub(y, hiy)), zero);
      const VD dz = hn::Max(hn::Max(hn::Sub(loz, z), hn::Sub(z, hiz)), zero);
      const VD d2 = hn::Add(hn::Add(hn::Mul(dx, dx), hn::Mul(dy, dy)), hn::Mul(dz, dz));
      std::uint8_t bits[8] = {};
      hn::StoreMaskBits(d, hn::Gt(d2, hn::Load(d, b.open2 + v)), bits);
      far |= static_cast<unsigned>(bits[0]) << v;
      candidates = hn::Add(candidates, hn::IfThenElseZero(hn::Le(d2, hn::Load(d, b.reach2 + v)),
                                                          hn::Load(d, b.leaf_count + v)));
    }
    const unsigned cell = far & b.multipole_bits;
    const unsigned leaf = ~cell & b.leaf_bits & 0xffU;
    const unsigned open = ~far & b.internal_bits & 0xffU;
    r.ncell = append(cells, r.ncell, b.node, cell);
    r.nleaf = append(leaves, r.nleaf, b.node, leaf);
    top = append(stack, top, b.block, open);
  }
  r.spline_candidates = hn::GetLane(hn::SumOfLanes(d, candidates));
  return r;
}

} // namespace HWY_NAMESPACE
} // namespace rubble::gravity::simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rubble::gravity::simd {

HWY_EXPORT(NearField);
HWY_EXPORT(FarField);
HWY_EXPORT(GroupWalk);

void near_field(const Sinks& sinks, const Sources& sources, float h) {
  HWY_DYNAMIC_DISPATCH(NearField)(sinks, sources, h);
}

void far_field(const Sinks& sinks, const Cells& cells, bool quadrupole) {
  HWY_DYNAMIC_DISPATCH(FarField)(sinks, cells, quadrupole);
}

WalkResult group_walk(const ChildBlock* blocks, std::int32_t root, const double lo[3], const double hi[3],
                      std::int32_t* cells, std::int32_t* leaves, std::int32_t* stack) {
  return HWY_DYNAMIC_DISPATCH(GroupWalk)(blocks, root, lo, hi, cells, leaves, stack);
}

} // namespace rubble::gravity::simd
#endif
