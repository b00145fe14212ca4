// Highway version of the contact pair terms (contacts_simd.hpp), compiled once per target (foreach_target)
// and dispatched at run time. Each branch of the scalar rows (contacts_rows.inc) is a lane select here; the
// comments name the scalar step each block mirrors.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "solver/contact/contacts_simd.cpp"
#include "solver/contact/contacts_simd.hpp"

#include <algorithm>
#include <cstdint>
#include <hwy/foreach_target.h> // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace rubble::contact_simd {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;

// Lane accumulators of one call: summed once at the end, so the result does not depend on where the list
// is split into vectors except through that fixed order.
struct Accumulators {
  V spring, dissipated;
  std::int64_t n_contacts = 0;
};

// One vector of pairs; every pointer is at the vector's first pair. valid marks the lanes that are real
// pairs (all of them except in the padded tail): the others compute garbage that nobody reads.
template <bool kTangential, bool kUniformMass>
HWY_INLINE void pair_vector(D d, const ParticleView& p, const PairConstants& c, const std::int32_t* row,
                            const std::int32_t* partner, double* hx, double* hy, double* hz,
                            std::uint8_t* live, const PairForces& out, std::size_t k, M valid,
                            Accumulators& acc) {
  const hn::RebindToSigned<D> di;
  const hn::Rebind<std::int32_t, D> d32;
  const auto ii = hn::PromoteTo(di, hn::LoadU(d32, row + k));
  const auto jj = hn::PromoteTo(di, hn::LoadU(d32, partner + k));
  const auto gi = [&](const double* a) { return hn::GatherIndex(d, a, ii); };
  const auto gj = [&](const double* a) { return hn::GatherIndex(d, a, jj); };
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), half = hn::Set(d, 0.5);

  const V dx = hn::Sub(gj(p.x), gi(p.x)), dy = hn::Sub(gj(p.y), gi(p.y)), dz = hn::Sub(gj(p.z), gi(p.z));
  const V ri = gi(p.radius), rj = gj(p.radius);
  const V rsum = hn::Add(ri, rj);
  const V d2 = hn::MulAdd(dz, dz, hn::MulAdd(dy, dy, hn::Mul(dx, dx)));
  const M touch = hn::And(valid, hn::Lt(d2, hn::Mul(rsum, rsum)));
  const V dist = hn::Sqrt(d2);
  const V inv_dist = hn::Div(one, dist);
  const V nx = hn::Mul(dx, inv_dist), ny = hn::Mul(dy, inv_dist), nz = hn::Mul(dz, inv_dist);
  const V s = hn::Sub(rsum, dist);
  V dscale;
  if constexpr (kUniformMass) {
    dscale = hn::Set(d, c.uniform_dscale);
  } else {
    const V mi = gi(p.mass), mj = gj(p.mass);
    const V mu = hn::Div(hn::Mul(mi, mj), hn::Add(mi, mj));
    const V mu_ref = hn::Set(d, c.mu_ref);
    dscale = hn::IfThenElse(hn::Eq(mu, mu_ref), one, hn::Sqrt(hn::Div(mu, mu_ref)));
  }

  // Normal: F_n = max(0, k_n s + C_n u_c) along n.
  const V vxi = gi(p.vx), vyi = gi(p.vy), vzi = gi(p.vz);
  const V vxj = gj(p.vx), vyj = gj(p.vy), vzj = gj(p.vz);
  const V uc =
      hn::MulAdd(hn::Sub(vzi, vzj), nz, hn::MulAdd(hn::Sub(vyi, vyj), ny, hn::Mul(hn::Sub(vxi, vxj), nx)));
  const V ks = hn::Mul(hn::Set(d, c.k_n), s);
  const V fn = hn::Max(zero, hn::MulAdd(hn::Mul(hn::Set(d, c.C_n), dscale), uc, ks));
  V spring = hn::Mul(hn::Mul(half, ks), s);
  V dissipated = hn::Mul(hn::Mul(hn::Sub(fn, ks), uc), hn::Set(d, c.dt));
  V fx = hn::Mul(fn, nx), fy = hn::Mul(fn, ny), fz = hn::Mul(fn, nz);
  const V rmin = hn::Min(ri, rj);
  hn::StoreU(hn::IfThenElseZero(touch, hn::Div(s, rmin)), d, out.overlap + k);

  if constexpr (kTangential) {
    const V li = hn::NegMulAdd(half, s, ri), lj = hn::NegMulAdd(half, s, rj);
    const V wxi = gi(p.wx), wyi = gi(p.wy), wzi = gi(p.wz);
    const V wxj = gj(p.wx), wyj = gj(p.wy), wzj = gj(p.wz);
    // u = (v_j - v_i) - (l_j w_j + l_i w_i) x n, then its tangential part.
    const V ax = hn::MulAdd(li, wxi, hn::Mul(lj, wxj));
    const V ay = hn::MulAdd(li, wyi, hn::Mul(lj, wyj));
    const V az = hn::MulAdd(li, wzi, hn::Mul(lj, wzj));
    const V ux = hn::Sub(hn::Sub(vxj, vxi), hn::MulSub(ay, nz, hn::Mul(az, ny)));
    const V uy = hn::Sub(hn::Sub(vyj, vyi), hn::MulSub(az, nx, hn::Mul(ax, nz)));
    const V uz = hn::Sub(hn::Sub(vzj, vzi), hn::MulSub(ax, ny, hn::Mul(ay, nx)));
    const V un = hn::MulAdd(uz, nz, hn::MulAdd(uy, ny, hn::Mul(ux, nx)));
    const V utx = hn::NegMulAdd(un, nx, ux), uty = hn::NegMulAdd(un, ny, uy), utz = hn::NegMulAdd(un, nz, uz);

    // History rotated into the tangent plane, its length kept: q = h - (h.n) n rescaled by sqrt(|h|^2 /
    // |q|^2) (a zero history stays zero). The scalar rows take a series in (h.n)^2 / |h|^2 when the pair has
    // barely turned, to keep a square root off their critical path; both agree to rounding, and here the
    // lanes overlap the latency anyway.
    const V sx0 = hn::LoadU(d, hx + k), sy0 = hn::LoadU(d, hy + k), sz0 = hn::LoadU(d, hz + k);
    const V len2 = hn::MulAdd(sz0, sz0, hn::MulAdd(sy0, sy0, hn::Mul(sx0, sx0)));
    const V hn_ = hn::Mul(hn::MulAdd(sz0, dz, hn::MulAdd(sy0, dy, hn::Mul(sx0, dx))), inv_dist);
    const V qx = hn::NegMulAdd(hn_, nx, sx0), qy = hn::NegMulAdd(hn_, ny, sy0),
            qz = hn::NegMulAdd(hn_, nz, sz0);
    const V q2 = hn::MulAdd(qz, qz, hn::MulAdd(qy, qy, hn::Mul(qx, qx)));
    const M q2_pos = hn::Gt(q2, zero);
    const V scale = hn::IfThenElseZero(q2_pos, hn::Sqrt(hn::Div(len2, hn::IfThenElse(q2_pos, q2, one))));
    const V sx = hn::Mul(qx, scale), sy = hn::Mul(qy, scale), sz = hn::Mul(qz, scale);

    const V half_k_t = hn::Set(d, c.half_k_t);
    const V e_old = hn::Mul(half_k_t, hn::MulAdd(sz, sz, hn::MulAdd(sy, sy, hn::Mul(sx, sx))));
    const V dt = hn::Set(d, c.dt);
    V stx = hn::MulAdd(utx, dt, sx), sty = hn::MulAdd(uty, dt, sy), stz = hn::MulAdd(utz, dt, sz);
    const V ct = hn::Mul(hn::Set(d, c.C_t), dscale);
    const V neg_k_t = hn::Set(d, -c.k_t);
    V ftx = hn::NegMulAdd(ct, utx, hn::Mul(neg_k_t, stx));
    V fty = hn::NegMulAdd(ct, uty, hn::Mul(neg_k_t, sty));
    V ftz = hn::NegMulAdd(ct, utz, hn::Mul(neg_k_t, stz));
    // Slip: force at the Coulomb cap, spring reset to the stretch that gives exactly the cap.
    const V cap = hn::Mul(hn::Set(d, c.mu_s), fn);
    const V ft2 = hn::MulAdd(ftz, ftz, hn::MulAdd(fty, fty, hn::Mul(ftx, ftx)));
    const M slip = hn::Gt(ft2, hn::Mul(cap, cap));
    const V q = hn::Div(cap, hn::Sqrt(hn::IfThenElse(slip, ft2, one)));
    ftx = hn::IfThenElse(slip, hn::Mul(ftx, q), ftx);
    fty = hn::IfThenElse(slip, hn::Mul(fty, q), fty);
    ftz = hn::IfThenElse(slip, hn::Mul(ftz, q), ftz);
    const V neg_inv_k_t = hn::Set(d, -c.inv_k_t);
    stx = hn::IfThenElse(slip, hn::Mul(hn::MulAdd(ct, utx, ftx), neg_inv_k_t), stx);
    sty = hn::IfThenElse(slip, hn::Mul(hn::MulAdd(ct, uty, fty), neg_inv_k_t), sty);
    stz = hn::IfThenElse(slip, hn::Mul(hn::MulAdd(ct, utz, ftz), neg_inv_k_t), stz);
    // Separated pairs: the spring releases, and what it held is lost to the pair.
    hn::StoreU(hn::IfThenElseZero(touch, stx), d, hx + k);
    hn::StoreU(hn::IfThenElseZero(touch, sty), d, hy + k);
    hn::StoreU(hn::IfThenElseZero(touch, stz), d, hz + k);
    const V e_new = hn::Mul(half_k_t, hn::MulAdd(stz, stz, hn::MulAdd(sty, sty, hn::Mul(stx, stx))));
    spring = hn::Add(spring, e_new);
    const V work = hn::MulAdd(ftz, utz, hn::MulAdd(fty, uty, hn::Mul(ftx, utx)));
    dissipated = hn::Sub(hn::NegMulAdd(work, dt, dissipated), hn::Sub(e_new, e_old));
    const V released = hn::AndNot(hn::VecFromMask(d, touch), hn::VecFromMask(d, valid));
    acc.dissipated =
        hn::Add(acc.dissipated, hn::IfThenElseZero(hn::MaskFromVec(released), hn::Mul(half_k_t, len2)));
    fx = hn::Add(fx, ftx);
    fy = hn::Add(fy, fty);
    fz = hn::Add(fz, ftz);
    // n x F_t on the lever arms.
    const V cx = hn::MulSub(ny, ftz, hn::Mul(nz, fty));
    const V cy = hn::MulSub(nz, ftx, hn::Mul(nx, ftz));
    const V cz = hn::MulSub(nx, fty, hn::Mul(ny, ftx));
    hn::StoreU(hn::IfThenElseZero(touch, hn::Neg(hn::Mul(li, cx))), d, out.tix + k);
    hn::StoreU(hn::IfThenElseZero(touch, hn::Neg(hn::Mul(li, cy))), d, out.tiy + k);
    hn::StoreU(hn::IfThenElseZero(touch, hn::Neg(hn::Mul(li, cz))), d, out.tiz + k);
    hn::StoreU(hn::IfThenElseZero(touch, hn::Neg(hn::Mul(lj, cx))), d, out.tjx + k);
    hn::StoreU(hn::IfThenElseZero(touch, hn::Neg(hn::Mul(lj, cy))), d, out.tjy + k);
    hn::StoreU(hn::IfThenElseZero(touch, hn::Neg(hn::Mul(lj, cz))), d, out.tjz + k);
    std::uint8_t bits[8] = {};
    hn::StoreMaskBits(d, touch, bits);
    for (std::size_t l = 0; l < hn::Lanes(d); ++l) live[k + l] = (bits[l / 8] >> (l % 8)) & 1U;
  }
  hn::StoreU(hn::IfThenElseZero(touch, fx), d, out.fx + k);
  hn::StoreU(hn::IfThenElseZero(touch, fy), d, out.fy + k);
  hn::StoreU(hn::IfThenElseZero(touch, fz), d, out.fz + k);
  acc.spring = hn::Add(acc.spring, hn::IfThenElseZero(touch, spring));
  acc.dissipated = hn::Add(acc.dissipated, hn::IfThenElseZero(touch, dissipated));
  acc.n_contacts += static_cast<std::int64_t>(hn::CountTrue(d, touch));
}

template <bool kTangential, bool kUniformMass>
void pairs_run(const ParticleView& p, const PairConstants& c, const std::int32_t* row,
               const std::int32_t* partner, double* hx, double* hy, double* hz, std::uint8_t* live,
               std::size_t n, const PairForces& out, PairSums& sums) {
  const D d;
  const std::size_t lanes = hn::Lanes(d);
  Accumulators acc{hn::Zero(d), hn::Zero(d)};
  const M all = hn::FirstN(d, lanes);
  std::size_t k = 0;
  for (; k + lanes <= n; k += lanes)
    pair_vector<kTangential, kUniformMass>(d, p, c, row, partner, hx, hy, hz, live, out, k, all, acc);
  if (k < n) {
    // The tail in padded copies: lanes past the end repeat the last pair and are masked out.
    constexpr std::size_t kMax = hn::MaxLanes(D());
    const std::size_t count = n - k;
    HWY_ALIGN std::int32_t trow[kMax], tpartner[kMax];
    HWY_ALIGN double th[3][kMax], tout[10][kMax];
    std::uint8_t tlive[kMax];
    for (std::size_t l = 0; l < lanes; ++l) {
      const std::size_t src = k + std::min(l, count - 1);
      trow[l] = row[src];
      tpartner[l] = partner[src];
      if constexpr (kTangential) {
        th[0][l] = hx[src];
        th[1][l] = hy[src];
        th[2][l] = hz[src];
      }
    }
    const PairForces tail{tout[0], tout[1], tout[2], tout[3], tout[4],
                          tout[5], tout[6], tout[7], tout[8], tout[9]};
    pair_vector<kTangential, kUniformMass>(d, p, c, trow, tpartner, th[0], th[1], th[2], tlive, tail, 0,
                                           hn::FirstN(d, count), acc);
    double* const dest[10] = {out.fx,  out.fy,  out.fz,  out.tix, out.tiy,
                              out.tiz, out.tjx, out.tjy, out.tjz, out.overlap};
    for (std::size_t l = 0; l < count; ++l) {
      for (int a = 0; a < 10; ++a)
        if (kTangential || a < 3 || a == 9) dest[a][k + l] = tout[a][l];
      if constexpr (kTangential) {
        hx[k + l] = th[0][l];
        hy[k + l] = th[1][l];
        hz[k + l] = th[2][l];
        live[k + l] = tlive[l];
      }
    }
  }
  sums.spring_energy += hn::GetLane(hn::SumOfLanes(d, acc.spring));
  sums.dissipated += hn::GetLane(hn::SumOfLanes(d, acc.dissipated));
  sums.n_contacts += acc.n_contacts;
}

void PairsCompute(bool tangential, bool uniform_mass, const ParticleView& p, const PairConstants& c,
                  const std::int32_t* row, const std::int32_t* partner, double* hx, double* hy, double* hz,
                  std::uint8_t* live, std::size_t n, const PairForces& out, PairSums& sums) {
  if (tangential) {
    if (uniform_mass)
      pairs_run<true, true>(p, c, row, partner, hx, hy, hz, live, n, out, sums);
    else
      pairs_run<true, false>(p, c, row, partner, hx, hy, hz, live, n, out, sums);
  } else {
    if (uniform_mass)
      pairs_run<false, true>(p, c, row, partner, hx, hy, hz, live, n, out, sums);
    else
      pairs_run<false, false>(p, c, row, partner, hx, hy, hz, live, n, out, sums);
  }
}

} // namespace HWY_NAMESPACE
} // namespace rubble::contact_simd
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace rubble::contact_simd {

HWY_EXPORT(PairsCompute);

void pairs_compute(bool tangential, bool uniform_mass, const ParticleView& p, const PairConstants& c,
                   const std::int32_t* row, const std::int32_t* partner, double* hx, double* hy, double* hz,
                   std::uint8_t* live, std::size_t n, const PairForces& out, PairSums& sums) {
  HWY_DYNAMIC_DISPATCH(PairsCompute)
  (tangential, uniform_mass, p, c, row, partner, hx, hy, hz, live, n, out, sums);
}

} // namespace rubble::contact_simd
#endif
