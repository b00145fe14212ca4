// Oblique impacts: alpha_geom by hand, (alpha, A) fitted back from data rescaled with known values, and the
// shape of the chi^2 surface (one minimum, not a valley).
#include "analysis/summary.hpp"
#include "tests/analysis/synthetic.hpp"

#include <cmath>
#include <gtest/gtest.h>

namespace rubble::analysis {
namespace {

const BodiesDerived bodies = bodies_derive(bodies_default());
const double qstar0 = bodies_Q_R(bodies, 8.5);
const double K = 0.3814;

TEST(Oblique, AlphaGeomAgainstHandValues) {
  // R_t = 1000 m, R_p = 1000 * 0.1^(1/3) = 464.1589 m, R_t + R_p = 1464.1589 m, R_p^3 = 1e8 m^3.
  // b = 0.5: l = 0.5 * 1464.1589 = 732.0794; l^2 = 535940.3; 3 R_p - l = 1392.4767 - 732.0794 = 660.3973;
  //          alpha = 535940.3 * 660.3973 / 4e8 = 0.884834.
  // b = 0.7: l = 0.3 * 1464.1589 = 439.2477; l^2 = 192938.5; 3 R_p - l = 953.2290;
  //          alpha = 192938.5 * 953.2290 / 4e8 = 0.459787.
  // Hand arithmetic to 6 digits: tolerance 1e-5.
  EXPECT_NEAR(alpha_geom(0.5, bodies.bodies.R_t_m, bodies.bodies.R_p_m), 0.884834, 1e-5);
  EXPECT_NEAR(alpha_geom(0.7, bodies.bodies.R_t_m, bodies.bodies.R_p_m), 0.459787, 1e-5);
  // With the study's R_p ~ 500 m, b = 0.7: l = 450, alpha = 202500 * 1050 / 5e8 = 0.42525 (the paper says
  // 0.44).
  EXPECT_NEAR(alpha_geom(0.7, 1000, 500), 0.42525, 1e-12);
  // Grazing enough that the whole projectile overlaps: l >= 2 R_p.
  EXPECT_EQ(alpha_geom(0.1, 1000, 464), 1.0);
}

TEST(Oblique, KnownAlphaAndAFittedBack) {
  struct Case {
    double abs_b, alpha, A;
  };
  // The study's constrained values. For |b| = 0.5 the truth (0.85) lies below alpha_geom = 0.885: the free
  // fit must find it and the constrained one must sit on the bound.
  for (const auto& c : {Case{0.5, 0.85, 0.94}, Case{0.7, 0.745, 0.845}}) {
    const auto s = summary_compute(test::oblique_campaign(bodies, qstar0, K, c.abs_b, c.alpha, c.A));
    ASSERT_EQ(s.oblique.size(), 1u);
    const auto& o = s.oblique[0];
    EXPECT_EQ(o.n_points, 24u);
    EXPECT_TRUE(o.warnings.empty());
    // Asked: within 0.02. Noise-free data, so the refinement (resolution ~1e-7) lands on the truth.
    EXPECT_NEAR(o.free.alpha, c.alpha, 0.02);
    EXPECT_NEAR(o.free.A, c.A, 0.02);
    EXPECT_NEAR(o.free.alpha, c.alpha, 1e-4);
    EXPECT_NEAR(o.free.A, c.A, 1e-4);
    EXPECT_LT(o.free.chi2, 1e-12);
    if (c.alpha < o.alpha_geom) {
      EXPECT_NEAR(o.constrained.alpha, o.alpha_geom, 1e-12);
      EXPECT_GT(o.constrained.chi2, o.free.chi2);
    } else {
      EXPECT_NEAR(o.constrained.alpha, c.alpha, 1e-4);
    }
  }
}

TEST(Oblique, Chi2SurfaceHasOneMinimumAtTheTruth) {
  const double alpha = 0.745, A = 0.845;
  const auto s = summary_compute(test::oblique_campaign(bodies, qstar0, K, 0.7, alpha, A));
  const auto& map = s.oblique.at(0).map;
  const int n = static_cast<int>(map.axis.size());
  ASSERT_EQ(n, 100);
  const auto at = [&](int i, int j) { return map.chi2[static_cast<std::size_t>(i) * n + j]; };
  // Local minima on the grid: strictly below all (up to 8) neighbours.
  int minima = 0, i_min = -1, j_min = -1;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      bool lowest = true;
      for (int di = -1; di <= 1 && lowest; ++di)
        for (int dj = -1; dj <= 1; ++dj) {
          const int ii = i + di, jj = j + dj;
          if ((di || dj) && ii >= 0 && jj >= 0 && ii < n && jj < n && at(ii, jj) <= at(i, j)) lowest = false;
        }
      if (lowest) ++minima, i_min = i, j_min = j;
    }
  EXPECT_EQ(minima, 1);
  // Within one grid step (0.01) of the truth.
  EXPECT_NEAR(map.axis[i_min], alpha, 0.01);
  EXPECT_NEAR(map.axis[j_min], A, 0.01);
  // Not a valley: 0.05 away in each of 8 directions chi^2 rises above the minimum by a margin. A 0.05 shift
  // in A changes M^A_tot, hence every y, by ~5%, i.e. residuals ~0.02 over 24 points: chi^2 ~ 1e-2; a 0.05
  // shift in alpha changes Q^A_R by ~5%, x up to 1.6: again ~1e-2. The margin asked, 1e-3, is 10x below that.
  const double c_min = at(i_min, j_min);
  for (int di = -5; di <= 5; di += 5)
    for (int dj = -5; dj <= 5; dj += 5) {
      if (!di && !dj) continue;
      EXPECT_GT(at(i_min + di, j_min + dj), c_min + 1e-3) << "direction " << di << "," << dj;
    }
}

TEST(Oblique, MissingReferenceIsReportedNotSilent) {
  // Oblique groups only: nothing to compare against, every point left out with a warning, no numbers.
  auto rows = test::oblique_campaign(bodies, qstar0, K, 0.7, 0.745, 0.845);
  std::erase_if(rows, [](const auto& r) { return r.b == 0.0; });
  const auto s = summary_compute(rows);
  ASSERT_EQ(s.oblique.size(), 1u);
  EXPECT_EQ(s.oblique[0].n_points, 0u);
  EXPECT_FALSE(std::isfinite(s.oblique[0].free.alpha));
  EXPECT_FALSE(s.oblique[0].warnings.empty());
}

} // namespace
} // namespace rubble::analysis
