// The contact kernel's rows, compiled once per CPU level (solver/core/cpu_levels.hpp, included by
// contacts.cpp inside its anonymous namespace, after KernelConstants and the helpers it calls). No includes
// and no include guard: this file is included three times.

// Rows [lo, hi) of the pair list: accumulates forces (and torques) into f / tq, which start zeroed.
// The sliding contact is written out in components: Eigen's 3-vectors (a 2-wide packet plus a scalar) cost
// shuffles and stack round trips here (stores of halves reloaded as a packet defeat store forwarding).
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
  double* const hx = nl.history.tangential.x.data();
  double* const hy = nl.history.tangential.y.data();
  double* const hz = nl.history.tangential.z.data();
  std::uint8_t* const live = nl.history.tangential_live.data();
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
        // Separated: the springs release; whatever they still held is lost to the pair.
        if constexpr (kTangential) {
          if (live[k]) {
            tot.dissipated += c.half_k_t * (hx[k] * hx[k] + hy[k] * hy[k] + hz[k] * hz[k]);
            hx[k] = hy[k] = hz[k] = 0.0;
            live[k] = 0;
          }
        }
        if constexpr (kRolling) {
          const Vec3 a = nl.history.rolling.get(k);
          tot.dissipated += c.half_k_roll * a.squaredNorm();
          nl.history.rolling.set(k, Vec3::Zero());
        }
        if constexpr (kTwisting) {
          tot.dissipated += c.half_k_roll * nl.history.twisting[k] * nl.history.twisting[k];
          nl.history.twisting[k] = 0.0;
        }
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
      double fjx = fn * nx, fjy = fn * ny, fjz = fn * nz;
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

      if constexpr (kTangential || kRolling || kTwisting) {
        double tix = 0.0, tiy = 0.0, tiz = 0.0, tjx = 0.0, tjy = 0.0, tjz = 0.0;
        const double wxi = wx[i], wyi = wy[i], wzi = wz[i], wxj = wx[j], wyj = wy[j], wzj = wz[j];
        if constexpr (kTangential) {
          const double li = ri - 0.5 * s, lj = rj - 0.5 * s;
          // u = (v_j - v_i) - (l_j w_j + l_i w_i) x n, then its tangential part
          const double ax = lj * wxj + li * wxi, ay = lj * wyj + li * wyi, az = lj * wzj + li * wzi;
          const double ux = (vxj - vxi) - (ay * nz - az * ny);
          const double uy = (vyj - vyi) - (az * nx - ax * nz);
          const double uz = (vzj - vzi) - (ax * ny - ay * nx);
          const double un = ux * nx + uy * ny + uz * nz;
          const double utx = ux - un * nx, uty = uy - un * ny, utz = uz - un * nz;
          // History rotated into the tangent plane, its length kept (the pair has rotated).
          double sx = hx[k], sy = hy[k], sz = hz[k];
          const double len2 = sx * sx + sy * sy + sz * sz;
          if (len2 != 0.0) {
            // h.n from the unnormalised d (h.d / dist): the series' x = (h.d)^2 / (|h|^2 d^2) then does not
            // wait for the square root and division of the distance.
            const double hd = sx * dx + sy * dy + sz * dz;
            const double hd2 = hd * hd, ld2 = len2 * d2;
            const double hn = hd * inv_dist;
            const double qx = sx - hn * nx, qy = sy - hn * ny, qz = sz - hn * nz;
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
            const double phi = c.half_dt_rotation * ((wxi + wxj) * nx + (wyi + wyj) * ny + (wzi + wzj) * nz);
            if (phi != 0.0) spring_turn(sx, sy, sz, nx, ny, nz, phi);
          }
          const double e_old = c.half_k_t * (sx * sx + sy * sy + sz * sz);
          double stx = sx + utx * c.dt, sty = sy + uty * c.dt, stz = sz + utz * c.dt;
          const double ct = c.C_t * dscale;
          double ftx = -c.k_t * stx - ct * utx, fty = -c.k_t * sty - ct * uty, ftz = -c.k_t * stz - ct * utz;
          const double cap = c.mu_s * fn_abs;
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
              const double q =
                  dash2 > cap * cap || st2 == 0.0 ? 0.0 : c.slip_b * cap * c.inv_k_t / std::sqrt(st2);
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
          hx[k] = stx;
          hy[k] = sty;
          hz[k] = stz;
          live[k] = 1;
          const double e_new = c.half_k_t * (stx * stx + sty * sty + stz * stz);
          tot.spring_energy += e_new;
          tot.dissipated += -(ftx * utx + fty * uty + ftz * utz) * c.dt - (e_new - e_old);
          fjx += ftx;
          fjy += fty;
          fjz += ftz;
          // n x F_t on the lever arms
          const double cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz, cz = nx * fty - ny * ftx;
          tix -= li * cx;
          tiy -= li * cy;
          tiz -= li * cz;
          tjx -= lj * cx;
          tjy -= lj * cy;
          tjz -= lj * cz;
        }
        if constexpr (kRolling || kTwisting) {
          const Vec3 nrm(nx, ny, nz);
          const Vec3 wrel = Vec3(wxi, wyi, wzi) - Vec3(wxj, wyj, wzj);
          const double rbar = ri * rj / rsum;
          const double wn = wrel.dot(nrm);
          Vec3 ti = Vec3::Zero(), tj = Vec3::Zero();
          if constexpr (kRolling) {
            const Vec3 wr = wrel - wn * nrm;
            const Vec3 a_old = history_project(nl.history.rolling.get(k), nrm);
            Vec3 angle = a_old + wr * c.dt;
            Vec3 m = -c.k_roll * angle - c.C_roll * wr;
            const double cap = c.mu_r * c.beta * rbar * fn_abs;
            const double m2 = m.squaredNorm();
            if (m2 > cap * cap) {
              m *= cap / std::sqrt(m2);
              angle = -(m + c.C_roll * wr) * c.inv_k_roll;
            }
            nl.history.rolling.set(k, angle);
            const double e_new = c.half_k_roll * angle.squaredNorm();
            tot.spring_energy += e_new;
            tot.dissipated += -m.dot(wr) * c.dt - (e_new - c.half_k_roll * a_old.squaredNorm());
            ti += m;
            tj -= m;
          }
          if constexpr (kTwisting) {
            const double a_old = nl.history.twisting[k];
            double angle = a_old + wn * c.dt;
            double m = -c.k_roll * angle - c.C_roll * wn;
            const double cap = c.mu_t * c.beta * rbar * c.mu_s * fn_abs;
            if (std::abs(m) > cap) {
              m = std::copysign(cap, m);
              angle = -(m + c.C_roll * wn) * c.inv_k_roll;
            }
            nl.history.twisting[k] = angle;
            const double e_new = c.half_k_roll * angle * angle;
            tot.spring_energy += e_new;
            tot.dissipated += -m * wn * c.dt - (e_new - c.half_k_roll * a_old * a_old);
            ti += m * nrm;
            tj -= m * nrm;
          }
          tix += ti.x();
          tiy += ti.y();
          tiz += ti.z();
          tjx += tj.x();
          tjy += tj.y();
          tjz += tj.z();
        }
        tsx += tix;
        tsy += tiy;
        tsz += tiz;
        tx[j] += tjx;
        ty[j] += tjy;
        tz[j] += tjz;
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
