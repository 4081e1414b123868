// SPDX-License-Identifier: BSD-3-Clause
// The one rigid alignment: recovers a known motion exactly, and moves covariances as the tangent
// says (checked against finite perturbations, which are exact here: the map is linear in them).
#include "mbfuse/evaluation/alignment.h"

#include <random>

#include <gtest/gtest.h>

#include "testing/random_poses.h"

namespace mbfuse {
namespace {

TEST(AlignRigid, RecoversTheMotionBetweenTwoCopiesOfATrajectory) {
  std::mt19937 rng(7);
  const Pose3 T = testing::RandomPose(rng, 5.0);
  std::vector<StampedPose> truth, estimate;
  for (int k = 0; k < 30; ++k) {
    const Pose3 pose = testing::RandomPose(rng, 3.0);
    truth.push_back({k, pose, Matrix6d::Zero()});
    estimate.push_back({k, T.Inverse() * pose, Matrix6d::Zero()});
  }
  const Pose3 found = AlignRigid(estimate, truth);
  EXPECT_LT((found.translation() - T.translation()).norm(), 1e-9);
  EXPECT_LT(found.rotation().angularDistance(T.rotation()), 1e-9);
  const std::vector<StampedPose> aligned = Transformed(found, estimate);
  for (size_t i = 0; i < truth.size(); ++i)
    EXPECT_LT((aligned[i].T_M_C.translation() - truth[i].T_M_C.translation()).norm(), 1e-9);
}

TEST(AlignRigid, RefusesMismatchedOrTooShortLists) {
  const StampedPose p{0, Pose3(), Matrix6d::Zero()};
  EXPECT_THROW(AlignRigid({p, p, p}, {p, p}), std::invalid_argument);
  EXPECT_THROW(AlignRigid({p, p}, {p, p}), std::invalid_argument);
}

TEST(Transformed, MovesTheCovarianceWithTheTangent) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose3 T = testing::RandomPose(rng, 4.0);
    const Pose3 x = testing::RandomPose(rng, 4.0);
    const Matrix6d P = testing::RandomCovariance<6>(rng);
    const StampedPose moved = Transformed(T, {{0, x, P}})[0];
    // The Jacobian column by column: perturb x along each tangent direction, map, take the
    // difference at the mapped pose.
    Matrix6d J;
    for (int i = 0; i < 6; ++i) {
      const Vector6d d = 1e-3 * Vector6d::Unit(i);
      J.col(i) = PoseMinus(T * PosePlus(x, d), moved.T_M_C) / 1e-3;
    }
    EXPECT_TRUE(moved.covariance.isApprox(J * P * J.transpose(), 1e-8)) << trial;
  }
}

}  // namespace
}  // namespace mbfuse
