// The contact kernel's rows, compiled once per SIMD target by Highway (contacts.cpp includes this file through
// hwy/foreach_target.h, then once more for the static target) and chosen at run time by HWY_DYNAMIC_DISPATCH,
// the mechanism the gravity kernels use: RUBBLE_SIMD and simd::target_force steer both. The loops are plain
// C++ that g++ vectorises for each target's instruction set (HWY_BEFORE_NAMESPACE sets it). No include guard:
// included once per target. KernelConstants and the helpers it calls come from contacts.cpp.
//
// The normal force is every contact's; each further effect is one function of the touching pair (its terms:
// force, torques, stored energy, dissipation, history) and one of the separated pair (its spring released),
// called by contacts_rows when the kernel is compiled with it. A new effect: its two functions here, a flag
// in ContactEffects and a bit of the kernel table (contacts.cpp).
//
// The sliding contact is written out in components: Eigen's 3-vectors (a 2-wide packet plus a scalar) cost
// shuffles and stack round trips here (stores of halves reloaded as a packet defeat store forwarding).
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace rubble::contact_rows {
namespace HWY_NAMESPACE {

// One touching pair as the effects see it (i the row, j its partner, k the pair's history slot).
struct TouchingPair {
  std::int32_t k;
  double nx, ny, nz;                   // unit normal, i to j
  double dx, dy, dz, d2, inv_dist;     // x_j - x_i, its square, 1 / distance
  double s, ri, rj;                    // overlap and radii
  double fn_abs;                       // |F_n|: every friction limit scales with it
  double dscale;                       // damping scale sqrt(mu / mu_ref) of the pair
  double vxi, vyi, vzi, vxj, vyj, vzj; // velocities
  double wxi, wyi, wzi, wxj, wyj, wzj; // spins
};

// What the effects add to the pair: force on j (minus on i), torques on i and on j.
struct PairLoad {
  double fx = 0.0, fy = 0.0, fz = 0.0;
  double tix = 0.0, tiy = 0.0, tiz = 0.0, tjx = 0.0, tjy = 0.0, tjz = 0.0;
};

// The tangential springs' stretches and live flags (raw pointers: the stores cannot alias the constants).
struct TangentialSprings {
  double* x;
  double* y;
  double* z;
  std::uint8_t* live;
};

// Static friction (method.md section 2, Schwartz et al. 2012 eq. 17-19): the spring S carried along with the
// pair, the dashpot, the limit mu_s |F_n| and the slip reset of the law.
[[gnu::always_inline]] inline void tangential_terms(const TouchingPair& pair, TangentialSprings& h,
                                                    const KernelConstants& c, ContactTotals& tot,
                                                    PairLoad& load) {
  const double li = pair.ri - 0.5 * pair.s, lj = pair.rj - 0.5 * pair.s;
  // u = (v_j - v_i) - (l_j w_j + l_i w_i) x n, then its tangential part
  const double ax = lj * pair.wxj + li * pair.wxi, ay = lj * pair.wyj + li * pair.wyi,
               az = lj * pair.wzj + li * pair.wzi;
  const double ux = (pair.vxj - pair.vxi) - (ay * pair.nz - az * pair.ny);
  const double uy = (pair.vyj - pair.vyi) - (az * pair.nx - ax * pair.nz);
  const double uz = (pair.vzj - pair.vzi) - (ax * pair.ny - ay * pair.nx);
  const double un = ux * pair.nx + uy * pair.ny + uz * pair.nz;
  const double utx = ux - un * pair.nx, uty = uy - un * pair.ny, utz = uz - un * pair.nz;
  // History rotated into the tangent plane, its length kept (the pair has rotated).
  double sx = h.x[pair.k], sy = h.y[pair.k], sz = h.z[pair.k];
  const double len2 = sx * sx + sy * sy + sz * sz;
  if (len2 != 0.0) {
    // h.n from the unnormalised d (h.d / dist): the series' x = (h.d)^2 / (|h|^2 d^2) then does not
    // wait for the square root and division of the distance.
    const double hd = sx * pair.dx + sy * pair.dy + sz * pair.dz;
    const double hd2 = hd * hd, ld2 = len2 * pair.d2;
    const double hn = hd * pair.inv_dist;
    const double qx = sx - hn * pair.nx, qy = sy - hn * pair.ny, qz = sz - hn * pair.nz;
    double scale;
    if (hd2 <= kTangentSmall * ld2) {
      // Nearly tangent already (the usual case: the normal turns little in one step): the rescale
      // sqrt(|h|^2 / |q|^2) = (1 - x)^(-1/2) with x = (h.n)^2 / |h|^2, to second order in x (the
      // remainder, 5/16 x^3 < 4e-19, is below rounding): no square root on the critical path.
      const double x = hd2 / ld2;
      scale = 1.0 + x * (0.5 + 0.375 * x);
    } else {
      const double q2 = qx * qx + qy * qy + qz * qz;
      scale = q2 > 0.0 ? std::sqrt(len2 / q2) : 0.0;
    }
    sx = qx * scale;
    sy = qy * scale;
    sz = qz * scale;
    // Section 2.2's second rotation: the spring turns with the pair about n (off: half_dt = 0).
    const double phi =
        c.half_dt_rotation *
        ((pair.wxi + pair.wxj) * pair.nx + (pair.wyi + pair.wyj) * pair.ny + (pair.wzi + pair.wzj) * pair.nz);
    if (phi != 0.0) spring_turn(sx, sy, sz, pair.nx, pair.ny, pair.nz, phi);
  }
  const double e_old = c.half_k_t * (sx * sx + sy * sy + sz * sz);
  double stx = sx + utx * c.dt, sty = sy + uty * c.dt, stz = sz + utz * c.dt;
  const double ct = c.C_t * pair.dscale;
  double ftx = -c.k_t * stx - ct * utx, fty = -c.k_t * sty - ct * uty, ftz = -c.k_t * stz - ct * utz;
  const double cap = c.mu_s * pair.fn_abs;
  const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
  if (ft2 > cap * cap) {
    if (c.slip_cundall_strack) {
      // Slip, b = 1: force at the cap, spring reset to the stretch that gives exactly the cap.
      const double q = cap / std::sqrt(ft2);
      ftx *= q;
      fty *= q;
      ftz *= q;
      stx = -(ftx + ct * utx) * c.inv_k_t;
      sty = -(fty + ct * uty) * c.inv_k_t;
      stz = -(ftz + ct * utz) * c.inv_k_t;
    } else {
      // Slip (equations 18-19): S reset to b cap / k_t along S, to zero if the dashpot alone
      // exceeds the cap; the force is the reset spring plus the dashpot, at most the cap.
      const double dash2 = ct * ct * (utx * utx + uty * uty + utz * utz);
      const double st2 = stx * stx + sty * sty + stz * stz;
      const double q = dash2 > cap * cap || st2 == 0.0 ? 0.0 : c.slip_b * cap * c.inv_k_t / std::sqrt(st2);
      stx *= q;
      sty *= q;
      stz *= q;
      ftx = -c.k_t * stx - ct * utx;
      fty = -c.k_t * sty - ct * uty;
      ftz = -c.k_t * stz - ct * utz;
      const double f2 = ftx * ftx + fty * fty + ftz * ftz;
      if (f2 > cap * cap) {
        const double r = cap / std::sqrt(f2);
        ftx *= r;
        fty *= r;
        ftz *= r;
      }
    }
  }
  h.x[pair.k] = stx;
  h.y[pair.k] = sty;
  h.z[pair.k] = stz;
  h.live[pair.k] = 1;
  const double e_new = c.half_k_t * (stx * stx + sty * sty + stz * stz);
  tot.spring_energy += e_new;
  tot.dissipated += -(ftx * utx + fty * uty + ftz * utz) * c.dt - (e_new - e_old);
  load.fx += ftx;
  load.fy += fty;
  load.fz += ftz;
  // n x F_t on the lever arms
  const double cx = pair.ny * ftz - pair.nz * fty, cy = pair.nz * ftx - pair.nx * ftz,
               cz = pair.nx * fty - pair.ny * ftx;
  load.tix -= li * cx;
  load.tiy -= li * cy;
  load.tiz -= li * cz;
  load.tjx -= lj * cx;
  load.tjy -= lj * cy;
  load.tjz -= lj * cz;
}
// Separated: the spring releases; whatever it still held is lost to the pair.
[[gnu::always_inline]] inline void tangential_release(std::int32_t k, TangentialSprings& h,
                                                      const KernelConstants& c, ContactTotals& tot) {
  if (h.live[k]) {
    tot.dissipated += c.half_k_t * (h.x[k] * h.x[k] + h.y[k] * h.y[k] + h.z[k] * h.z[k]);
    h.x[k] = h.y[k] = h.z[k] = 0.0;
    h.live[k] = 0;
  }
}

// The relative spin of the pair, shared by rolling and twisting resistance.
struct PairSpin {
  Vec3 nrm, wrel;
  double rbar, wn; // reduced radius, relative spin about n
};

// Rolling resistance: a spring-dashpot-slider on the relative rolling angle, limit mu_r beta Rbar |F_n|.
[[gnu::always_inline]] inline void rolling_terms(const TouchingPair& pair, const PairSpin& ps,
                                                 ContactHistory& hist, const KernelConstants& c,
                                                 ContactTotals& tot, Vec3& ti, Vec3& tj) {
  const Vec3 wr = ps.wrel - ps.wn * ps.nrm;
  const Vec3 a_old = history_into_plane(hist.rolling.get(pair.k), ps.nrm);
  Vec3 angle = a_old + wr * c.dt;
  Vec3 m = -c.k_roll * angle - c.C_roll * wr;
  const double cap = c.mu_r * c.beta * ps.rbar * pair.fn_abs;
  const double m2 = m.squaredNorm();
  if (m2 > cap * cap) {
    m *= cap / std::sqrt(m2);
    angle = -(m + c.C_roll * wr) * c.inv_k_roll;
  }
  hist.rolling.set(pair.k, angle);
  const double e_new = c.half_k_roll * angle.squaredNorm();
  tot.spring_energy += e_new;
  tot.dissipated += -m.dot(wr) * c.dt - (e_new - c.half_k_roll * a_old.squaredNorm());
  ti += m;
  tj -= m;
}
[[gnu::always_inline]] inline void rolling_release(std::int32_t k, ContactHistory& hist,
                                                   const KernelConstants& c, ContactTotals& tot) {
  const Vec3 a = hist.rolling.get(k);
  tot.dissipated += c.half_k_roll * a.squaredNorm();
  hist.rolling.set(k, Vec3::Zero());
}

// Twisting resistance: the same about n, limit mu_t beta Rbar mu_s |F_n|.
[[gnu::always_inline]] inline void twisting_terms(const TouchingPair& pair, const PairSpin& ps,
                                                  ContactHistory& hist, const KernelConstants& c,
                                                  ContactTotals& tot, Vec3& ti, Vec3& tj) {
  const double a_old = hist.twisting[pair.k];
  double angle = a_old + ps.wn * c.dt;
  double m = -c.k_roll * angle - c.C_roll * ps.wn;
  const double cap = c.mu_t * c.beta * ps.rbar * c.mu_s * pair.fn_abs;
  if (std::abs(m) > cap) {
    m = std::copysign(cap, m);
    angle = -(m + c.C_roll * ps.wn) * c.inv_k_roll;
  }
  hist.twisting[pair.k] = angle;
  const double e_new = c.half_k_roll * angle * angle;
  tot.spring_energy += e_new;
  tot.dissipated += -m * ps.wn * c.dt - (e_new - c.half_k_roll * a_old * a_old);
  ti += m * ps.nrm;
  tj -= m * ps.nrm;
}
[[gnu::always_inline]] inline void twisting_release(std::int32_t k, ContactHistory& hist,
                                                    const KernelConstants& c, ContactTotals& tot) {
  tot.dissipated += c.half_k_roll * hist.twisting[k] * hist.twisting[k];
  hist.twisting[k] = 0.0;
}

// Rows [lo, hi) of the pair list: accumulates forces (and torques) into f / tq, which start zeroed.
template <bool kTangential, bool kRolling, bool kTwisting, bool kUniformMass>
void contacts_rows(std::size_t lo, std::size_t hi, const Particles& p, const Vec3Array& vel,
                   const Vec3Array& spin, NeighbourList& nl, const KernelConstants& c, double uniform_dscale,
                   Vec3Array& f, Vec3Array& tq, ContactTotals& out) {
  constexpr bool kTorque = kTangential || kRolling;
  // Totals in a local (the force stores cannot alias it), stored back at the end.
  ContactTotals tot = out;
  const double* const px = p.pos.x.data();
  const double* const py = p.pos.y.data();
  const double* const pz = p.pos.z.data();
  const double* const rad = p.radius.data();
  const double* const mass = p.mass.data();
  const double* const vx = vel.x.data();
  const double* const vy = vel.y.data();
  const double* const vz = vel.z.data();
  const double* const wx = spin.x.data();
  const double* const wy = spin.y.data();
  const double* const wz = spin.z.data();
  const std::int32_t* const row_start = nl.row_start.data();
  const std::int32_t* const partner = nl.partner.data();
  double* const fx = f.x.data();
  double* const fy = f.y.data();
  double* const fz = f.z.data();
  double* const tx = tq.x.data();
  double* const ty = tq.y.data();
  double* const tz = tq.z.data();
  TangentialSprings springs{nl.history.tangential.x.data(), nl.history.tangential.y.data(),
                            nl.history.tangential.z.data(), nl.history.tangential_live.data()};
  // Largest overlap so far, times kRecordSlack: a contact is a record candidate if s > this x min(r).
  double record = tot.max_overlap * kRecordSlack;

  for (std::size_t i = lo; i < hi; ++i) {
    const double xi = px[i], yi = py[i], zi = pz[i];
    const double vxi = vx[i], vyi = vy[i], vzi = vz[i];
    const double ri = rad[i];
    [[maybe_unused]] const double mi = mass[i];
    double fsx = 0.0, fsy = 0.0, fsz = 0.0; // this row's force on i
    double tsx = 0.0, tsy = 0.0, tsz = 0.0; // and torque
    const std::int32_t k_end = row_start[i + 1];
    for (std::int32_t k = row_start[i]; k < k_end; ++k) {
      const std::int32_t j = partner[k];
      const double dx = px[j] - xi, dy = py[j] - yi, dz = pz[j] - zi;
      const double rj = rad[j];
      const double rsum = ri + rj;
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (d2 >= rsum * rsum) {
        if constexpr (kTangential) tangential_release(k, springs, c, tot);
        if constexpr (kRolling) rolling_release(k, nl.history, c, tot);
        if constexpr (kTwisting) twisting_release(k, nl.history, c, tot);
        continue;
      }
      const double dist = std::sqrt(d2);
      const double inv_dist = 1.0 / dist;
      const double nx = dx * inv_dist, ny = dy * inv_dist, nz = dz * inv_dist;
      const double s = rsum - dist;
      double dscale;
      if constexpr (kUniformMass)
        dscale = uniform_dscale;
      else
        dscale = damping_scale(mi, mass[j], c.mu_ref);

      const double vxj = vx[j], vyj = vy[j], vzj = vz[j];
      const double uc = (vxi - vxj) * nx + (vyi - vyj) * ny + (vzi - vzj) * nz;
      const double ks = c.k_n * s;
      // Equation 16; clamped at zero, or not (fn_floor = -inf): then the dashpot may pull while separating.
      const double fn = std::max(c.fn_floor, ks + c.C_n * dscale * uc);
      const double fn_abs = std::abs(fn);
      tot.spring_energy += 0.5 * ks * s;
      tot.dissipated += (fn - ks) * uc * c.dt;
      ++tot.n_contacts;
      const double rmin = std::min(ri, rj);
      if (s > record * rmin) {
        const double overlap = s / rmin;
        if (overlap > tot.max_overlap) {
          tot.max_overlap = overlap;
          tot.max_i = static_cast<std::int32_t>(i);
          tot.max_j = j;
          record = overlap * kRecordSlack;
        }
      }

      double fjx = fn * nx, fjy = fn * ny, fjz = fn * nz;
      if constexpr (kTangential || kRolling || kTwisting) {
        PairLoad load;
        const TouchingPair pair{k,   nx,  ny,    nz,     dx,     dy,    dz,    d2,   inv_dist,
                                s,   ri,  rj,    fn_abs, dscale, vxi,   vyi,   vzi,  vxj,
                                vyj, vzj, wx[i], wy[i],  wz[i],  wx[j], wy[j], wz[j]};
        if constexpr (kTangential) tangential_terms(pair, springs, c, tot, load);
        if constexpr (kRolling || kTwisting) {
          const Vec3 nrm(nx, ny, nz);
          const Vec3 wrel = Vec3(pair.wxi, pair.wyi, pair.wzi) - Vec3(pair.wxj, pair.wyj, pair.wzj);
          const PairSpin ps{nrm, wrel, ri * rj / rsum, wrel.dot(nrm)};
          Vec3 ti = Vec3::Zero(), tj = Vec3::Zero();
          if constexpr (kRolling) rolling_terms(pair, ps, nl.history, c, tot, ti, tj);
          if constexpr (kTwisting) twisting_terms(pair, ps, nl.history, c, tot, ti, tj);
          load.tix += ti.x();
          load.tiy += ti.y();
          load.tiz += ti.z();
          load.tjx += tj.x();
          load.tjy += tj.y();
          load.tjz += tj.z();
        }
        tsx += load.tix;
        tsy += load.tiy;
        tsz += load.tiz;
        tx[j] += load.tjx;
        ty[j] += load.tjy;
        tz[j] += load.tjz;
        fjx += load.fx;
        fjy += load.fy;
        fjz += load.fz;
      }
      fx[j] += fjx;
      fy[j] += fjy;
      fz[j] += fjz;
      fsx -= fjx;
      fsy -= fjy;
      fsz -= fjz;
    }
    fx[i] += fsx;
    fy[i] += fsy;
    fz[i] += fsz;
    if constexpr (kTorque) {
      tx[i] += tsx;
      ty[i] += tsy;
      tz[i] += tsz;
    }
  }
  out = tot;
}

// The rows function for the effect bits (kEffect* and EffectsOf of contacts.cpp), for this target.
template <unsigned kBits>
constexpr RowsFn rows_for() {
  using E = EffectsOf<kBits>;
  return &contacts_rows<E::tangential, E::rolling, E::twisting, E::uniform_mass>;
}
template <unsigned... kBits>
constexpr std::array<RowsFn, sizeof...(kBits)> rows_table(std::integer_sequence<unsigned, kBits...>) {
  return {rows_for<kBits>()...};
}
// This version's target, for tests that check the dispatch follows a forced target.
const char* RowsTarget() {
  return hwy::TargetName(HWY_TARGET);
}
RowsFn RowsPick(unsigned bits) {
  static constexpr auto table = rows_table(std::make_integer_sequence<unsigned, kEffectCombinations>{});
  return table[bits];
}

} // namespace HWY_NAMESPACE
} // namespace rubble::contact_rows
HWY_AFTER_NAMESPACE();
