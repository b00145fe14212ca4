// The mixed-precision SIMD gravity kernels on every target compiled into this binary (AVX-512, AVX2, SSE4,
// the scalar fallback, as the CPU allows), each forced in turn, against the double reference sum.
#include "solver/core/simd_target.hpp"
#include "solver/gravity/gravity.hpp"

#include <algorithm>
#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <string>
#include <vector>

namespace {

using rubble::Vec3;
using rubble::Vec3Array;
namespace gravity = rubble::gravity;
namespace simd = rubble::simd;

// A settled-pile-like configuration: jittered cubic lattice of touching-size spacing 2r inside a ball of
// 1000 m, h = 2r, so every particle has ~6-12 neighbours inside the spline and the rest are Newtonian.
// Offset by 5 km from the origin so that float coordinates would lose digits if not re-centred.
struct Pack {
  Vec3Array pos;
  std::vector<double> mass;
  double softening;
};

Pack pack_make(std::size_t n, unsigned seed) {
  Pack p;
  const double radius = 1000.0;
  const double r = radius * std::cbrt(0.52 / static_cast<double>(n)); // simple-cubic filling of the ball
  p.softening = 2.0 * r;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.1 * r, 0.1 * r), mass_jitter(0.5, 1.5);
  const int k = static_cast<int>(std::ceil(radius / (2.0 * r))) + 1;
  for (int i = -k; i <= k && p.pos.size() < n; ++i)
    for (int j = -k; j <= k && p.pos.size() < n; ++j)
      for (int l = -k; l <= k && p.pos.size() < n; ++l) {
        const Vec3 x(2.0 * r * i + jitter(rng), 2.0 * r * j + jitter(rng), 2.0 * r * l + jitter(rng));
        if (x.norm() > radius) continue;
        p.pos.push_back(x + Vec3(5000.0, -3000.0, 2000.0));
        p.mass.push_back(1.0e9 * mass_jitter(rng));
      }
  return p;
}

struct Errors {
  double median, p99, max, energy;
};

Errors errors(const Vec3Array& acc, const Vec3Array& ref, double e, double e_ref) {
  std::vector<double> err(acc.size());
  for (std::size_t i = 0; i < err.size(); ++i) err[i] = (acc.get(i) - ref.get(i)).norm() / ref.get(i).norm();
  std::sort(err.begin(), err.end());
  return {err[err.size() / 2], err[err.size() * 99 / 100], err.back(), std::abs(e / e_ref - 1.0)};
}

class GravitySimd : public ::testing::TestWithParam<std::string> {
protected:
  void SetUp() override { simd::target_force(GetParam()); }
  void TearDown() override { simd::target_force(""); }
};

TEST_P(GravitySimd, TargetIsForced) {
  EXPECT_EQ(simd::target_name(), GetParam());
}

TEST_P(GravitySimd, DirectMatchesDoubleReference) {
  const Pack p = pack_make(1100, 1);
  Vec3Array acc, ref;
  const double e = gravity::direct_compute(p.pos, p.mass, p.softening, acc);
  const double e_ref = gravity::direct_compute_reference(p.pos, p.mass, p.softening, ref);
  const Errors err = errors(acc, ref, e, e_ref);
  std::printf("%s direct: median %.2e p99 %.2e max %.2e |dE/E| %.2e\n", GetParam().c_str(), err.median,
              err.p99, err.max, err.energy);
  // The bound for the mixed-precision sum: 1e-5 relative on every particle. Float pair terms carry
  // ~1e-7 each; the largest relative errors are where the net force nearly cancels (the pile's centre).
  EXPECT_LT(err.max, 1e-5);
  EXPECT_LT(err.median, 1e-6);
  EXPECT_LT(err.energy, 1e-6);
}

TEST_P(GravitySimd, DirectUnsoftenedMatchesDoubleReference) {
  const Pack p = pack_make(500, 2);
  Vec3Array acc, ref;
  gravity::direct_compute(p.pos, p.mass, 0.0, acc);
  gravity::direct_compute_reference(p.pos, p.mass, 0.0, ref);
  EXPECT_LT(errors(acc, ref, 1.0, 1.0).max, 1e-5); // as above
}

TEST_P(GravitySimd, TreeMatchesDoubleReference) {
  const Pack p = pack_make(3000, 3);
  Vec3Array acc, ref;
  gravity::Options opt;
  opt.softening = p.softening;
  opt.theta = 0.5;
  const double e = gravity::compute(p.pos, p.mass, opt, acc);
  const double e_ref = gravity::direct_compute_reference(p.pos, p.mass, p.softening, ref);
  const Errors err = errors(acc, ref, e, e_ref);
  std::printf("%s tree theta 0.5: median %.2e p99 %.2e max %.2e |dE/E| %.2e\n", GetParam().c_str(),
              err.median, err.p99, err.max, err.energy);
  // The multipole truncation dominates (measured median 4.0e-4, p99 3.0e-3 on every target: the float terms
  // add the direct sum's ~2e-7, invisible at this scale). 1e-3 median is METHOD 3's bound; the p99 bound
  // leaves 1.6x room over the measurement.
  EXPECT_LT(err.median, 1e-3);
  EXPECT_LT(err.p99, 5e-3);
  EXPECT_LT(err.energy, 1e-3);
  // A tiny opening angle opens every cell: the tree is then the direct sum, to float rounding.
  opt.theta = 1e-6;
  gravity::compute(p.pos, p.mass, opt, acc);
  EXPECT_LT(errors(acc, ref, 1.0, 1.0).max, 1e-5);
}

TEST_P(GravitySimd, SameResultEveryCall) {
  const Pack p = pack_make(800, 4);
  Vec3Array a1, a2;
  const double e1 = gravity::direct_compute(p.pos, p.mass, p.softening, a1);
  const double e2 = gravity::direct_compute(p.pos, p.mass, p.softening, a2);
  EXPECT_EQ(e1, e2);
  EXPECT_EQ(a1.x, a2.x);
  EXPECT_EQ(a1.z, a2.z);
}

INSTANTIATE_TEST_SUITE_P(Targets, GravitySimd, ::testing::ValuesIn(simd::targets_available()),
                         [](const auto& info) { return info.param; });

TEST(GravitySimdTargets, ScalarFallbackAndBestCompiledIn) {
  const auto targets = simd::targets_available();
  ASSERT_FALSE(targets.empty());
  // The portable fallback is always compiled in, so a CPU without SIMD still runs (and this test forces it).
  EXPECT_TRUE(std::find(targets.begin(), targets.end(), "EMU128") != targets.end() ||
              std::find(targets.begin(), targets.end(), "SCALAR") != targets.end());
  EXPECT_EQ(simd::target_name(), targets.front()); // dispatch picks the best
  EXPECT_THROW(simd::target_force("NOT_A_TARGET"), std::invalid_argument);
}

} // namespace
