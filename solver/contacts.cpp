#include "solver/contacts.hpp"

#include "solver/parallel.hpp"

#include <algorithm>
#include <cmath>
#include <omp.h>

namespace rubble {

std::vector<std::string> ContactEffects::names() const {
  std::vector<std::string> out{"normal"};
  if (tangential) out.push_back("tangential");
  if (rolling) out.push_back("rolling");
  if (twisting) out.push_back("twisting");
  return out;
}

ContactEffects contact_effects_for(const ContactMaterial& m) {
  ContactEffects e;
  e.tangential = m.mu_s > 0.0;
  e.rolling = m.mu_r > 0.0;
  e.twisting = m.mu_t > 0.0 && m.mu_s > 0.0;
  return e;
}

namespace {

// Rotates a history vector into the plane normal to n, keeping its length (the pair has rotated).
inline Vec3 history_project(const Vec3& h, const Vec3& n) {
  const double len2 = h.squaredNorm();
  if (len2 == 0.0) return h;
  Vec3 t = h - h.dot(n) * n;
  const double t2 = t.squaredNorm();
  return t2 > 0.0 ? Vec3(t * std::sqrt(len2 / t2)) : Vec3::Zero();
}

template <bool kTangential, bool kRolling, bool kTwisting>
ContactTotals contacts_compute(const Particles& p, const Vec3Array& vel, const Vec3Array& spin,
                               NeighbourList& nl, const ContactMaterial& mat, double dt, ContactWorkspace& ws,
                               Vec3Array& force, Vec3Array& torque) {
  const std::size_t n = p.size();
  const int threads = threads_for(n);
  ws.force.resize(threads);
  ws.torque.resize(threads);
  std::vector<ContactTotals> partial(threads);

#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    Vec3Array& f = ws.force[t];
    Vec3Array& tq = ws.torque[t];
    // The buffers are zeroed by the reduction below as it reads them; only a new size needs a fresh fill.
    if (f.size() != n) f.resize(n);
    if constexpr (kTangential || kRolling)
      if (tq.size() != n) tq.resize(n);
    ContactTotals tot;

#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 xi = p.pos.get(i), vi = vel.get(i);
      const double ri = p.radius[i], mi = p.mass[i];
      for (std::int32_t k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
        const std::int32_t j = nl.partner[k];
        const Vec3 d = p.pos.get(j) - xi;
        const double rj = p.radius[j];
        const double rsum = ri + rj;
        const double d2 = d.squaredNorm();
        if (d2 >= rsum * rsum) {
          // Separated: the springs release; whatever they still held is lost to the pair.
          if constexpr (kTangential) {
            const Vec3 s = nl.history.tangential.get(k);
            if (s.squaredNorm() > 0.0) {
              tot.dissipated += 0.5 * mat.k_t * s.squaredNorm();
              nl.history.tangential.set(k, Vec3::Zero());
            }
          }
          if constexpr (kRolling) {
            const Vec3 a = nl.history.rolling.get(k);
            tot.dissipated += 0.5 * mat.k_roll * a.squaredNorm();
            nl.history.rolling.set(k, Vec3::Zero());
          }
          if constexpr (kTwisting) {
            tot.dissipated += 0.5 * mat.k_roll * nl.history.twisting[k] * nl.history.twisting[k];
            nl.history.twisting[k] = 0.0;
          }
          continue;
        }
        const double dist = std::sqrt(d2);
        const Vec3 nrm = d / dist;
        const double s = rsum - dist;
        const double mj = p.mass[j];
        // Damping scales with sqrt(reduced mass); equal particles (the study's case) give exactly 1.
        const double mu = mi * mj / (mi + mj);
        const double dscale = mu == mat.mu_ref ? 1.0 : std::sqrt(mu / mat.mu_ref);

        const Vec3 vj = vel.get(j);
        const double uc = (vi - vj).dot(nrm);
        const double fn = std::max(0.0, mat.k_n * s + mat.C_n * dscale * uc);
        tot.spring_energy += 0.5 * mat.k_n * s * s;
        tot.dissipated += (fn - mat.k_n * s) * uc * dt;
        Vec3 fj = fn * nrm;
        ++tot.n_contacts;
        const double overlap = s / std::min(ri, rj);
        if (overlap > tot.max_overlap) {
          tot.max_overlap = overlap;
          tot.max_i = static_cast<std::int32_t>(i);
          tot.max_j = j;
        }

        Vec3 ti = Vec3::Zero(), tj = Vec3::Zero();
        if constexpr (kTangential || kRolling || kTwisting) {
          const Vec3 wi = spin.get(i), wj = spin.get(j);
          if constexpr (kTangential) {
            const double li = ri - 0.5 * s, lj = rj - 0.5 * s;
            const Vec3 u = (vj - vi) - lj * wj.cross(nrm) - li * wi.cross(nrm);
            const Vec3 ut = u - u.dot(nrm) * nrm;
            const Vec3 s_old = history_project(nl.history.tangential.get(k), nrm);
            Vec3 stretch = s_old + ut * dt;
            const double ct = mat.C_t * dscale;
            Vec3 ft = -mat.k_t * stretch - ct * ut;
            const double cap = mat.mu_s * fn;
            const double ft2 = ft.squaredNorm();
            if (ft2 > cap * cap) {
              // Slip: force at the Coulomb cap, spring reset to the stretch that gives exactly the cap.
              ft *= cap / std::sqrt(ft2);
              stretch = -(ft + ct * ut) / mat.k_t;
            }
            nl.history.tangential.set(k, stretch);
            const double e_new = 0.5 * mat.k_t * stretch.squaredNorm();
            tot.spring_energy += e_new;
            tot.dissipated += -ft.dot(ut) * dt - (e_new - 0.5 * mat.k_t * s_old.squaredNorm());
            fj += ft;
            const Vec3 nxf = nrm.cross(ft);
            ti -= li * nxf;
            tj -= lj * nxf;
          }
          if constexpr (kRolling || kTwisting) {
            const Vec3 wrel = wi - wj;
            const double rbar = ri * rj / rsum;
            const double wn = wrel.dot(nrm);
            if constexpr (kRolling) {
              const Vec3 wr = wrel - wn * nrm;
              const Vec3 a_old = history_project(nl.history.rolling.get(k), nrm);
              Vec3 angle = a_old + wr * dt;
              Vec3 m = -mat.k_roll * angle - mat.C_roll * wr;
              const double cap = mat.mu_r * mat.beta * rbar * fn;
              const double m2 = m.squaredNorm();
              if (m2 > cap * cap) {
                m *= cap / std::sqrt(m2);
                angle = -(m + mat.C_roll * wr) / mat.k_roll;
              }
              nl.history.rolling.set(k, angle);
              const double e_new = 0.5 * mat.k_roll * angle.squaredNorm();
              tot.spring_energy += e_new;
              tot.dissipated += -m.dot(wr) * dt - (e_new - 0.5 * mat.k_roll * a_old.squaredNorm());
              ti += m;
              tj -= m;
            }
            if constexpr (kTwisting) {
              const double a_old = nl.history.twisting[k];
              double angle = a_old + wn * dt;
              double m = -mat.k_roll * angle - mat.C_roll * wn;
              const double cap = mat.mu_t * mat.beta * rbar * mat.mu_s * fn;
              if (std::abs(m) > cap) {
                m = std::copysign(cap, m);
                angle = -(m + mat.C_roll * wn) / mat.k_roll;
              }
              nl.history.twisting[k] = angle;
              const double e_new = 0.5 * mat.k_roll * angle * angle;
              tot.spring_energy += e_new;
              tot.dissipated += -m * wn * dt - (e_new - 0.5 * mat.k_roll * a_old * a_old);
              ti += m * nrm;
              tj -= m * nrm;
            }
          }
          tq.add(i, ti);
          tq.add(j, tj);
        }
        f.add(j, fj);
        f.add(i, -fj);
      }
    }
    partial[t] = tot;
  }

  // Reduce the thread buffers in a fixed order: the result does not depend on scheduling, and the buffers are
  // cleared for the next step in the same pass.
  if (force.size() != n) force.resize(n); // every entry is overwritten below
  if (torque.size() != n) torque.resize(n);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t i = 0; i < n; ++i) {
    double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
    for (int t = 0; t < threads; ++t) {
      Vec3Array& f = ws.force[t];
      fx += f.x[i];
      fy += f.y[i];
      fz += f.z[i];
      f.x[i] = f.y[i] = f.z[i] = 0.0;
      if constexpr (kTangential || kRolling) {
        Vec3Array& tq = ws.torque[t];
        tx += tq.x[i];
        ty += tq.y[i];
        tz += tq.z[i];
        tq.x[i] = tq.y[i] = tq.z[i] = 0.0;
      }
    }
    force.x[i] = fx;
    force.y[i] = fy;
    force.z[i] = fz;
    torque.x[i] = tx;
    torque.y[i] = ty;
    torque.z[i] = tz;
  }

  ContactTotals total;
  for (const auto& pt : partial) {
    total.spring_energy += pt.spring_energy;
    total.dissipated += pt.dissipated;
    total.n_contacts += pt.n_contacts;
    if (pt.max_overlap > total.max_overlap) {
      total.max_overlap = pt.max_overlap;
      total.max_i = pt.max_i;
      total.max_j = pt.max_j;
    }
  }
  return total;
}

} // namespace

ContactKernel contacts_kernel_select(const ContactEffects& e) {
  const bool tw = e.twisting && e.tangential;
  if (!e.tangential && !e.rolling) return &contacts_compute<false, false, false>;
  if (e.tangential && !e.rolling && !tw) return &contacts_compute<true, false, false>;
  if (e.tangential && e.rolling && !tw) return &contacts_compute<true, true, false>;
  if (e.tangential && e.rolling && tw) return &contacts_compute<true, true, true>;
  if (e.tangential && !e.rolling && tw) return &contacts_compute<true, false, true>;
  return &contacts_compute<false, true, false>; // rolling without sliding friction
}

} // namespace rubble
