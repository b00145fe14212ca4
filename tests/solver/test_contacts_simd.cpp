// The SIMD pair terms (solver/contact/contacts_simd.hpp) against the scalar rows (contacts_rows.inc) on a
// packed ball whose grains move, spin and slip: forces, torques, history, energy ledger and the largest
// overlap agree to rounding, step after step, on every compiled target.
#include "benchmarks/bench_pack.hpp"
#include "solver/contact/contacts.hpp"
#include "solver/core/simd_target.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <string>
#include <vector>

namespace rubble {
namespace {

class ContactsSimd : public ::testing::TestWithParam<std::string> {
protected:
  void SetUp() override { simd::target_force(GetParam()); }
  void TearDown() override { simd::target_force(""); }
};

double max_abs(const std::vector<double>& a) {
  double m = 0.0;
  for (double x : a) m = std::max(m, std::abs(x));
  return m;
}

// Largest |a - b| relative to the largest |a| of the array.
double rel_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  const double scale = max_abs(a);
  return scale > 0.0 ? d / scale : d;
}

// Steps of contact forces alone, the positions drifted by v dt each step (so the normals turn and the
// history is rotated). The scalar rows carry the history; before each step the SIMD kernel gets a copy of it,
// so both evaluate the same state. (Carried separately, the histories part for real after a few steps: a
// pair within rounding of the Coulomb cap slips in one and sticks in the other.)
// Touching pairs whose tangential spring force k_t |S| is at least 0.9 of the elastic Coulomb bound
// mu_s k_n s: pairs that slipped in the last step or are about to (the cap path of both kernels).
std::int64_t near_cap_pairs(const Particles& p, const NeighbourList& nl, const ContactMaterial& m) {
  std::int64_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (std::int32_t k = nl.row_start[i]; k < nl.row_start[i + 1]; ++k) {
      const auto j = static_cast<std::size_t>(nl.partner[k]);
      const double s = p.radius[i] + p.radius[j] - (p.pos.get(j) - p.pos.get(i)).norm();
      if (s > 0.0 && m.k_t * nl.history.tangential.get(k).norm() >= 0.9 * m.mu_s * m.k_n * s) ++n;
    }
  return n;
}

// Returns the largest count of near-cap pairs seen in one step.
std::int64_t compare(bool uniform_mass, double spin_scale) {
  bench::Pack pack = bench::pack_make(700, bench::PackOrder::Random, 3, 0.5);
  Particles& p = pack.particles;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  const double r = p.radius[0];
  for (std::size_t i = 0; i < p.size(); ++i) {
    // Spins that make the surfaces slide at ~spin_scale m/s, and (optionally) unequal masses.
    p.spin.set(i, Vec3(g(rng), g(rng), g(rng)) * (spin_scale / r));
    if (!uniform_mass) p.mass[i] *= 1.0 + 0.5 * std::abs(g(rng));
  }
  ContactEffects e = contact_effects_for(pack.material, p.mass);
  EXPECT_EQ(e.uniform_mass, uniform_mass);
  EXPECT_TRUE(e.tangential);
  ContactEffects scalar = e;
  scalar.scalar_rows = true;
  const ContactKernel k_simd = contacts_kernel_select(e), k_scalar = contacts_kernel_select(scalar);
  EXPECT_NE(k_simd, k_scalar);

  NeighbourList nl_simd, nl_scalar;
  nl_simd.skin = nl_scalar.skin = 0.2 * r;
  nl_simd.keep_tangential = nl_scalar.keep_tangential = true;
  neighbours_build(nl_simd, p);
  neighbours_build(nl_scalar, p);
  ContactWorkspace ws_simd, ws_scalar;
  Vec3Array f_simd, t_simd, f_scalar, t_scalar;
  std::int64_t near_cap = 0, separated_seen = 0;
  for (int step = 0; step < 40; ++step) {
    nl_simd.history = nl_scalar.history;
    const ContactTotals a =
        k_simd(p, p.vel, p.spin, nl_simd, pack.material, pack.dt, ws_simd, f_simd, t_simd);
    const ContactTotals b =
        k_scalar(p, p.vel, p.spin, nl_scalar, pack.material, pack.dt, ws_scalar, f_scalar, t_scalar);
    // The pair terms are the same formulas rounded in a different order (explicit FMAs, the history
    // rescale without the scalar rows' series). Net forces on a packed grain are small differences of
    // contact forces, and a stretch reset at the cap is a difference of the capped force and the dashpot's,
    // so relative to the largest value the differences are larger than one ulp. Measured on an AVX2 EPYC,
    // AVX2 lanes against the x86-64-v3 scalar rows: first step forces 5e-13, torques 4.5e-12, stretches
    // 2.2e-11 (the scalar rows' own versions differ as much, v3 against baseline: 5e-13, 4.5e-12, 4e-12),
    // over the 40 steps forces and torques up to 6.5e-12, stretches below 4e-11; SSE4 lanes against the
    // baseline rows: identical. The bounds leave a factor ~5 and are far below any physical effect.
    for (const auto& [x, y] : {std::pair{&f_simd.x, &f_scalar.x},
                               {&f_simd.y, &f_scalar.y},
                               {&f_simd.z, &f_scalar.z},
                               {&t_simd.x, &t_scalar.x},
                               {&t_simd.y, &t_scalar.y},
                               {&t_simd.z, &t_scalar.z}})
      EXPECT_LT(rel_diff(*y, *x), 3e-11) << "step " << step;
    const auto& ha = nl_simd.history.tangential;
    const auto& hb = nl_scalar.history.tangential;
    EXPECT_LT(rel_diff(hb.x, ha.x), 2e-10) << "step " << step;
    EXPECT_LT(rel_diff(hb.y, ha.y), 2e-10) << "step " << step;
    EXPECT_LT(rel_diff(hb.z, ha.z), 2e-10) << "step " << step;
    EXPECT_EQ(nl_simd.history.tangential_live, nl_scalar.history.tangential_live) << "step " << step;
    EXPECT_EQ(a.n_contacts, b.n_contacts);
    EXPECT_NEAR(a.spring_energy, b.spring_energy, 1e-12 * b.spring_energy);
    // The dissipation is a sum of terms of both signs (stored spring energy released or taken up), each
    // small against the spring energy: compared on that scale.
    EXPECT_NEAR(a.dissipated, b.dissipated, 1e-11 * b.spring_energy);
    // The overlap s = r_i + r_j - |d| is ~1e-3 of r: one ulp of |d| is ~1e-13 of s.
    EXPECT_NEAR(a.max_overlap, b.max_overlap, 1e-11 * b.max_overlap);
    EXPECT_EQ(a.max_i, b.max_i);
    EXPECT_EQ(a.max_j, b.max_j);
    // Count what the kernels had to handle: separated pairs of the list and pairs at the Coulomb cap.
    for (const std::uint8_t live : nl_scalar.history.tangential_live) separated_seen += live == 0 ? 1 : 0;
    near_cap = std::max(near_cap, near_cap_pairs(p, nl_scalar, pack.material));
    for (std::size_t i = 0; i < p.size(); ++i) p.pos.set(i, p.pos.get(i) + pack.dt * p.vel.get(i));
  }
  EXPECT_GT(separated_seen, 0) << "the list holds pairs within the skin that do not touch";
  return near_cap;
}

TEST_P(ContactsSimd, MatchesScalarRowsEqualMasses) {
  compare(true, 0.05);
}

TEST_P(ContactsSimd, MatchesScalarRowsUnequalMasses) {
  compare(false, 0.05);
}

// Surfaces sliding at 1 m/s against the forces of a packed ball: many contacts at the cap.
TEST_P(ContactsSimd, MatchesScalarRowsWhenSliding) {
  EXPECT_GT(compare(true, 1.0), 100);
}

INSTANTIATE_TEST_SUITE_P(Targets, ContactsSimd, ::testing::ValuesIn(simd::targets_available()),
                         [](const auto& info) { return info.param; });

} // namespace
} // namespace rubble
