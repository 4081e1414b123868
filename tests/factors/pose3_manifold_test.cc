// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/factors/pose3_manifold.h"

#include <random>

#include <ceres/manifold_test_utils.h>
#include <gtest/gtest.h>

#include "testing/random_poses.h"

namespace mbfuse {
namespace {

using Vector = Eigen::VectorXd;
// The invariant macro names Ceres's matchers unqualified.
using ceres::HasCorrectMinusJacobianAt;
using ceres::HasCorrectPlusJacobianAt;
using ceres::HasCorrectRightMultiplyByPlusJacobianAt;
using ceres::MinusPlusIsIdentityAt;
using ceres::MinusPlusJacobianIsIdentityAt;
using ceres::PlusMinusIsIdentityAt;
using ceres::XMinusXIsZeroAt;
using ceres::XPlusZeroIsXAt;

// y with the quaternion sign for which Minus(y, x) is the short rotation, so that
// Plus(x, Minus(y, x)) == y holds in the ambient space too.
Vector SameHemisphere(const Pose3& x, const Pose3& y) {
  Eigen::Quaterniond q = y.rotation();
  if ((x.rotation().conjugate() * q).w() < 0.0) {
    q.coeffs() *= -1.0;
  }
  return Pose3(y.translation(), q).ToVector();
}

TEST(Pose3Manifold, SatisfiesCeresManifoldInvariants) {
  std::mt19937 rng(42);
  const Pose3Manifold manifold;
  std::uniform_real_distribution<double> angle(0.0, M_PI - 1e-3);
  for (int trial = 0; trial < 1000; ++trial) {
    const Pose3 x_pose = testing::RandomPose(rng);
    const Vector x = x_pose.ToVector();
    Vector delta(6);
    delta.head<3>() = testing::RandomVector(rng, 1.0);
    delta.tail<3>() = testing::RandomRotation(rng).vec().normalized() * angle(rng);
    const Vector y = SameHemisphere(x_pose, testing::RandomPose(rng));
    constexpr double kTolerance = 1e-9;
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kTolerance);
  }
}

TEST(Pose3Manifold, SatisfiesInvariantsAtEdgeStates) {
  std::mt19937 rng(1);
  const Pose3Manifold manifold;
  for (const Pose3& edge : testing::EdgePoses()) {
    const Vector x = edge.ToVector();
    Vector delta(6);
    delta << 1e-3, 0.0, 2e-3, 1e-3, -1e-3, 0.0;
    const Vector y = SameHemisphere(edge, testing::RandomPose(rng));
    // 1e-8: at |t| = 2e4 m the ambient translation alone carries ~4e-12 m of rounding.
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, 1e-8);
  }
}

TEST(Pose3Manifold, PlusIsRightPerturbationWithTranslationInParentFrame) {
  const Pose3 x(Eigen::Vector3d(1, 2, 3), ExpSO3<double>(Eigen::Vector3d(0, 0, M_PI / 2)));
  Vector6d delta;
  delta << 0.1, 0, 0, 0, 0, 0.2;
  const Pose3 y = PosePlus(x, delta);
  EXPECT_NEAR(y.translation().x(), 1.1, 1e-15);  // dp is in the parent frame, not rotated.
  const Eigen::Quaterniond expected =
      x.rotation() * ExpSO3<double>(Eigen::Vector3d(0, 0, 0.2));  // R * Exp(dtheta).
  EXPECT_LT(expected.angularDistance(y.rotation()), 1e-14);
}

}  // namespace
}  // namespace mbfuse
