#include "solver/contact/contacts.hpp"

#include "solver/core/parallel.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <limits>
#include <omp.h>
#include <utility>

namespace rubble {

std::vector<std::string> ContactEffects::names() const {
  std::vector<std::string> out{"normal"};
  if (tangential) out.push_back("tangential");
  if (rolling) out.push_back("rolling");
  if (twisting) out.push_back("twisting");
  out.push_back(law.normal_clamp ? "normal_clamp:true" : "normal_clamp:false");
  if (tangential) {
    out.push_back(fmt::format("slip_reset_b:{}", law.slip_reset_b));
    if (law.spring_rotation) out.push_back("spring_rotation");
  }
  return out;
}

ContactEffects contact_effects_for(const ContactMaterial& m) {
  ContactEffects e;
  e.tangential = m.mu_s > 0.0;
  e.rolling = m.mu_r > 0.0;
  e.twisting = material_twisting(m.mu_s, m.mu_t);
  e.law = m.law;
  return e;
}

ContactEffects contact_effects_for(const ContactMaterial& m, const std::vector<double>& mass) {
  ContactEffects e = contact_effects_for(m);
  e.uniform_mass =
      !mass.empty() && std::all_of(mass.begin(), mass.end(), [&](double x) { return x == mass[0]; });
  return e;
}

namespace {

// Carries a history vector into the plane normal to n: projected, then its length restored (the rotation
// that takes the old normal into n, to second order in the turn per step; the old normal is not stored).
inline Vec3 history_into_plane(const Vec3& h, const Vec3& n) {
  const double len2 = h.squaredNorm();
  if (len2 == 0.0) return h;
  Vec3 t = h - h.dot(n) * n;
  const double t2 = t.squaredNorm();
  return t2 > 0.0 ? Vec3(t * std::sqrt(len2 / t2)) : Vec3::Zero();
}

// Damping scale sqrt(mu / mu_ref) for the reduced mass mu of a pair; equal particles (the study's case) give
// exactly 1.
inline double damping_scale(double mi, double mj, double mu_ref) {
  const double mu = mi * mj / (mi + mj);
  return mu == mu_ref ? 1.0 : std::sqrt(mu / mu_ref);
}

// Material constants copied once per call: locals cannot alias the history and force stores, so the compiler
// keeps them in registers instead of reloading them after every store.
struct KernelConstants {
  double k_n, k_t, inv_k_t, C_n, C_t, mu_ref, mu_s, mu_r, mu_t, beta, k_roll, inv_k_roll, C_roll, dt;
  double half_k_n, half_k_t, half_k_roll;
  // The law (ContactLaw): the normal force's floor (0 clamped, -inf as published), the slip reset, and
  // half the step for the spring's turn about n by the pair's mean spin.
  double fn_floor, slip_b, half_dt_rotation;
  bool slip_cundall_strack; // slip_reset_b = 1: the spring is set so that spring + dashpot give the cap
  explicit KernelConstants(const ContactMaterial& m, double step)
      : k_n(m.k_n), k_t(m.k_t), inv_k_t(1.0 / m.k_t), C_n(m.C_n), C_t(m.C_t), mu_ref(m.mu_ref), mu_s(m.mu_s),
        mu_r(m.mu_r), mu_t(m.mu_t), beta(m.beta), k_roll(m.k_roll), inv_k_roll(1.0 / m.k_roll),
        C_roll(m.C_roll), dt(step), half_k_n(0.5 * m.k_n), half_k_t(0.5 * m.k_t), half_k_roll(0.5 * m.k_roll),
        fn_floor(m.law.normal_clamp ? 0.0 : -std::numeric_limits<double>::infinity()),
        slip_b(m.law.slip_reset_b), half_dt_rotation(m.law.spring_rotation ? 0.5 * step : 0.0),
        slip_cundall_strack(m.law.slip_reset_b == 1.0) {}
};

// Turns (sx, sy, sz), perpendicular to n, by the angle phi about n: S cos(phi) + (n x S) sin(phi). The turn
// per step is tiny (spin x dt ~ 1e-5 rad in a pile), so the series (remainders phi^5/120 and phi^6/720, below
// rounding for |phi| < 1e-3) spares the sine and cosine.
inline void spring_turn(double& sx, double& sy, double& sz, double nx, double ny, double nz, double phi) {
  double cs, sn;
  const double p2 = phi * phi;
  if (p2 < 1e-6) {
    cs = 1.0 - 0.5 * p2 * (1.0 - p2 / 12.0);
    sn = phi * (1.0 - p2 / 6.0);
  } else {
    cs = std::cos(phi);
    sn = std::sin(phi);
  }
  const double cx = ny * sz - nz * sy, cy = nz * sx - nx * sz, cz = nx * sy - ny * sx;
  sx = sx * cs + cx * sn;
  sy = sy * cs + cy * sn;
  sz = sz * cs + cz * sn;
}

// Just below 1: the record test compares s with max_overlap x min(r) first (no division per contact) and
// divides only for candidates, so the record itself is computed exactly as s / min(r).
constexpr double kRecordSlack = 1.0 - 1e-12;

// Below this (h.n)^2 / |h|^2, history_into_plane's rescale is evaluated by its series (see the sliding
// contact).
constexpr double kTangentSmall = 1e-6;

} // namespace

// contacts_rows: rows [lo, hi) of the pair list, once per SIMD target (Highway's foreach_target, as the
// gravity kernels), chosen by effect bits through one table per target.
namespace contact_rows {
// The kernel table's index: entry `bits` is the kernel compiled for the effects whose bits are set. Twisting
// without the tangential spring does nothing (material_twisting), so those entries are the kernel without it.
constexpr unsigned kEffectTangential = 1, kEffectRolling = 2, kEffectTwisting = 4, kEffectUniformMass = 8;
constexpr unsigned kEffectCombinations = 16;
// The index of a set of effects, and back: one rule for the driver's table and each target's rows table.
constexpr unsigned effect_bits(bool tangential, bool rolling, bool twisting, bool uniform_mass) {
  return (tangential ? kEffectTangential : 0u) | (rolling ? kEffectRolling : 0u) |
         (twisting ? kEffectTwisting : 0u) | (uniform_mass ? kEffectUniformMass : 0u);
}
template <unsigned kBits>
struct EffectsOf {
  static constexpr bool tangential = (kBits & kEffectTangential) != 0;
  static constexpr bool rolling = (kBits & kEffectRolling) != 0;
  static constexpr bool twisting = tangential && (kBits & kEffectTwisting) != 0;
  static constexpr bool uniform_mass = (kBits & kEffectUniformMass) != 0;
};
using RowsFn = void (*)(std::size_t lo, std::size_t hi, const Particles& p, const Vec3Array& vel,
                        const Vec3Array& spin, NeighbourList& nl, const KernelConstants& c,
                        double uniform_dscale, Vec3Array& f, Vec3Array& tq, ContactTotals& out);
} // namespace contact_rows
} // namespace rubble

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "solver/contact/contacts_rows.inc"
#include <hwy/foreach_target.h> // IWYU pragma: keep
// clang-format off: the rows for the static target, after the others
#include "solver/contact/contacts_rows.inc"
// clang-format on

namespace rubble {
namespace contact_rows {
HWY_EXPORT(RowsPick);
HWY_EXPORT(RowsTarget);
// The rows function for the effect bits, for the target Highway dispatches to now.
RowsFn rows_dispatched(unsigned bits) {
  return HWY_DYNAMIC_DISPATCH(RowsPick)(bits);
}
} // namespace contact_rows

std::string contacts_rows_target() {
  using namespace contact_rows;
  return HWY_DYNAMIC_DISPATCH(RowsTarget)();
}

namespace {
using namespace contact_rows; // kEffect*

template <bool kTangential, bool kRolling, bool kTwisting, bool kUniformMass>
ContactTotals contacts_compute(const Particles& p, const Vec3Array& vel, const Vec3Array& spin,
                               NeighbourList& nl, const ContactMaterial& mat, double dt, ContactWorkspace& ws,
                               Vec3Array& force, Vec3Array& torque) {
  constexpr bool kTorque = kTangential || kRolling;
  const std::size_t n = p.size();
  const int threads = threads_for(n);
  const KernelConstants c(mat, dt);
  // This target's version of the kernel's rows.
  const RowsFn rows = rows_dispatched(effect_bits(kTangential, kRolling, kTwisting, kUniformMass));
  if constexpr (kTangential) {
    // The live flags, from the stretches, for a list not built by neighbours_build (or built without them).
    ContactHistory& h = nl.history;
    if (h.tangential_live.size() != h.tangential.size()) {
      h.tangential_live.resize(h.tangential.size());
      for (std::size_t k = 0; k < h.tangential.size(); ++k)
        h.tangential_live[k] =
            h.tangential.x[k] != 0.0 || h.tangential.y[k] != 0.0 || h.tangential.z[k] != 0.0;
    }
  }
  const double uniform_dscale = kUniformMass && n > 0 ? damping_scale(p.mass[0], p.mass[0], mat.mu_ref) : 1.0;
  // Rows [from, n) of a set to zero (sized to n first).
  const auto zero_from = [n](Vec3Array& a, std::size_t from) {
    if (a.size() != n) a.resize(n);
    std::fill(a.x.begin() + static_cast<std::ptrdiff_t>(from), a.x.end(), 0.0);
    std::fill(a.y.begin() + static_cast<std::ptrdiff_t>(from), a.y.end(), 0.0);
    std::fill(a.z.begin() + static_cast<std::ptrdiff_t>(from), a.z.end(), 0.0);
  };

  if (threads == 1) {
    // One thread: straight into the outputs, no buffers, no parallel region.
    zero_from(force, 0);
    zero_from(torque, 0);
    ContactTotals tot;
    rows(0, n, p, vel, spin, nl, c, uniform_dscale, force, torque, tot);
    return tot;
  }

  // Rows split into contiguous blocks, in thread order, of about equal numbers of listed pairs (not of rows:
  // a pile's surface rows and a projectile's hold fewer pairs). Thread 0 accumulates into the outputs, thread
  // t > 0 into its own buffer; the buffers are added to the outputs in thread order, so the result does not
  // depend on scheduling. Pairs are stored with j > i, so thread t writes only rows >= its first row: its
  // buffer is zeroed and added from there on, not over all N.
  ws.force.resize(threads);
  ws.torque.resize(threads);
  ws.partial.assign(threads, ContactTotals{});
  std::vector<std::size_t> first(threads + 1, n);
  first[0] = 0;
  const auto total_pairs = static_cast<std::size_t>(nl.row_start[n]);
  for (int t = 1; t < threads; ++t) {
    const auto target = static_cast<std::int32_t>(total_pairs * static_cast<std::size_t>(t) / threads);
    const auto it = std::lower_bound(nl.row_start.begin() + static_cast<std::ptrdiff_t>(first[t - 1]),
                                     nl.row_start.begin() + static_cast<std::ptrdiff_t>(n), target);
    first[t] = static_cast<std::size_t>(it - nl.row_start.begin());
  }
  const std::size_t shared_from = first[1]; // rows below this are written by thread 0 alone
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    Vec3Array& f = t == 0 ? force : ws.force[t];
    Vec3Array& tq = t == 0 ? torque : ws.torque[t];
    zero_from(f, first[t]);
    if (kTorque || t == 0) zero_from(tq, first[t]);
#pragma omp barrier
    rows(first[t], first[t + 1], p, vel, spin, nl, c, uniform_dscale, f, tq, ws.partial[t]);
#pragma omp barrier
    // Row i of out += the buffers of the threads that may have written it, added in thread order.
    const auto add_buffers = [](Vec3Array& out, const std::vector<Vec3Array>& buffers, std::size_t i,
                                int writers) {
      double sx = out.x[i], sy = out.y[i], sz = out.z[i];
      for (int u = 1; u < writers; ++u) {
        sx += buffers[u].x[i];
        sy += buffers[u].y[i];
        sz += buffers[u].z[i];
      }
      out.x[i] = sx;
      out.y[i] = sy;
      out.z[i] = sz;
    };
    const std::size_t span = n - shared_from;
    const std::size_t lo = shared_from + span * t / threads, hi = shared_from + span * (t + 1) / threads;
    int writers = 1;
    for (std::size_t i = lo; i < hi; ++i) {
      while (writers < threads && first[writers] <= i) ++writers;
      add_buffers(force, ws.force, i, writers);
      if constexpr (kTorque) add_buffers(torque, ws.torque, i, writers);
    }
  }

  ContactTotals total;
  for (const auto& pt : ws.partial) {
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

namespace {
// The kernel table: entry `bits` is the kernel compiled for the effects whose bits are set (kEffect*).
template <unsigned kBits>
constexpr ContactKernel kernel_for() {
  using E = EffectsOf<kBits>;
  return &contacts_compute<E::tangential, E::rolling, E::twisting, E::uniform_mass>;
}
template <unsigned... kBits>
constexpr std::array<ContactKernel, sizeof...(kBits)>
kernel_table(std::integer_sequence<unsigned, kBits...>) {
  return {kernel_for<kBits>()...};
}
} // namespace

ContactKernel contacts_kernel_select(const ContactEffects& e) {
  static constexpr auto table = kernel_table(std::make_integer_sequence<unsigned, kEffectCombinations>{});
  return table[effect_bits(e.tangential, e.rolling, e.twisting, e.uniform_mass)];
}

} // namespace rubble
