// Replica rotations (solver/scene/replica.hpp): proper rotations, deterministic, uniform over orientations.
#include "solver/scene/replica.hpp"

#include <gtest/gtest.h>

using namespace rubble;

TEST(Replica, ZeroIsThePileAsBuiltOthersAreProperRotations) {
  EXPECT_TRUE(replica_rotation(7, 0).isIdentity(0.0));
  for (int k = 1; k <= 20; ++k) {
    const Eigen::Matrix3d R = replica_rotation(7, k);
    // Orthonormal with determinant +1 to rounding (a mirror would change the pile's handedness).
    EXPECT_TRUE((R.transpose() * R).isIdentity(1e-12)) << k;
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12) << k;
    EXPECT_FALSE(R.isIdentity(1e-3)) << k;
  }
}

TEST(Replica, SameSeedAndIndexSameRotationOtherwiseDifferent) {
  EXPECT_EQ(replica_rotation(3, 2), replica_rotation(3, 2));
  EXPECT_FALSE(replica_rotation(3, 2).isApprox(replica_rotation(3, 3), 1e-6));
  EXPECT_FALSE(replica_rotation(3, 2).isApprox(replica_rotation(4, 2), 1e-6));
}

TEST(Replica, RotationsAreUniform) {
  // A uniform rotation sends a fixed axis to a uniform point on the sphere: every component has mean 0 and
  // mean square 1/3. Over n = 4000 draws the standard error of the mean is sqrt(1/3/n) = 0.009 and of the
  // mean square sqrt(4/45/n) = 0.0047; the bounds are ~5 standard errors.
  const int n = 4000;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), mean_sq = Eigen::Vector3d::Zero();
  for (int k = 1; k <= n; ++k) {
    const Eigen::Vector3d a = replica_rotation(11, k) * Eigen::Vector3d::UnitZ();
    mean += a / n;
    mean_sq += a.cwiseProduct(a) / n;
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(std::abs(mean[c]), 0.045) << c;
    EXPECT_NEAR(mean_sq[c], 1.0 / 3.0, 0.024) << c;
  }
}

TEST(Replica, RotatingAPileKeepsItsShapeAndItsRest) {
  Pile pile;
  pile.particles.resize(3);
  pile.particles.pos.set(0, {1, 0, 0});
  pile.particles.pos.set(1, {0, 2, 0});
  pile.particles.pos.set(2, {-1, -2, 0.5});
  const Eigen::Matrix3d R = replica_rotation(5, 1);
  Pile turned = pile;
  pile_rotate(turned, R);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(turned.particles.pos.get(i).norm(), pile.particles.pos.get(i).norm(), 1e-12);
    EXPECT_EQ(turned.particles.vel.get(i).norm(), 0.0);
  }
  EXPECT_NEAR((turned.particles.pos.get(0) - turned.particles.pos.get(1)).norm(),
              (pile.particles.pos.get(0) - pile.particles.pos.get(1)).norm(), 1e-12);
}
