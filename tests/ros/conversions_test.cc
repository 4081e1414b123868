// SPDX-License-Identifier: BSD-3-Clause
// The ROS conventions, checked against perturbations rather than against the formulas: a
// covariance converted to ROS's axes must describe the same spread of poses.
#include <random>

#include <gtest/gtest.h>

#include "measurement_input.h"
#include "ros_conversions.h"
#include "testing/random_poses.h"

namespace mbfuse::ros_bridge {
namespace {

using testing::EdgePoses;
using testing::RandomPose;
using testing::RandomVector;

// ROS's perturbation of a pose: position and rotation about the parent's axes.
Pose3 RosPerturbed(const Pose3& pose, const Vector6d& d) {
  return Pose3(pose.translation() + d.head<3>(),
               ExpSO3<double>(Eigen::Vector3d(d.tail<3>())) * pose.rotation());
}

Matrix6d RandomSpd(std::mt19937& rng) {
  Matrix6d A;
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 36; ++i) A.data()[i] = n(rng);
  return A * A.transpose() + 0.1 * Matrix6d::Identity();
}

std::vector<Pose3> TestPoses() {
  std::mt19937 rng(3);
  std::vector<Pose3> poses = EdgePoses();
  for (int i = 0; i < 20; ++i) poses.push_back(RandomPose(rng));
  return poses;
}

TEST(RosConversions, StampsRoundTripToTheNanosecond) {
  for (const int64_t t : {int64_t{1},
                          int64_t{999'999'999},
                          int64_t{1'305'031'098'665'900'000},
                          int64_t{1'000'000'000} * 1'000'000'000 + 33'333'333}) {
    EXPECT_EQ(ToNanoseconds(ToRosTime(t)), t);
  }
  EXPECT_EQ(ToRosTime(1'500'000'001).sec, 1u);
  EXPECT_EQ(ToRosTime(1'500'000'001).nsec, 500'000'001u);
}

TEST(RosConversions, PosesRoundTripThroughMessages) {
  for (const Pose3& pose : TestPoses()) {
    const Pose3 back = FromPoseMsg(ToPoseMsg(pose));
    EXPECT_LT((back.translation() - pose.translation()).norm(), 1e-12);
    EXPECT_LT(PoseMinus(back, pose).tail<3>().norm(), 1e-12);
    const Pose3 via_transform = FromTransformMsg(ToTransformMsg(pose));
    EXPECT_LT(PoseMinus(via_transform, pose).norm(), 1e-9);
  }
}

// A small ROS perturbation, mapped to mbfuse's tangent by the Jacobian the covariance conversion
// uses, must be the perturbation PoseMinus measures.
TEST(RosConversions, CovarianceAxesMatchTheirPerturbations) {
  std::mt19937 rng(7);
  for (const Pose3& pose : TestPoses()) {
    const Matrix6d S = RandomSpd(rng);
    RosCovariance ros = ToRosCovariance(S, pose);
    // Row-major and symmetric: element (0, 5) is the x / rotation-about-Z term.
    const Matrix6d back = FromRosCovariance(ros, pose);
    EXPECT_LT((back - S).norm(), 1e-9 * S.norm());
    // Unit variance on rotation about the parent's Z only: mbfuse's rotation block must be the
    // spread of R^T e_z.
    RosCovariance yaw_only{};
    yaw_only[35] = 1.0;
    const Matrix6d ours = FromRosCovariance(yaw_only, pose);
    const double h = 1e-6;
    const Vector6d measured =
        PoseMinus(RosPerturbed(pose, (Vector6d() << 0, 0, 0, 0, 0, h).finished()), pose) / h;
    const Matrix6d expected = measured * measured.transpose();
    EXPECT_LT((ours - expected).norm(), 1e-5) << "pose t=" << pose.translation().transpose();
  }
}

TEST(RosConversions, InverseJacobianMatchesFiniteDifferences) {
  for (const Pose3& X : TestPoses()) {
    const Matrix6d J = InverseJacobian(X);
    const double h = 1e-7;
    for (int k = 0; k < 6; ++k) {
      const Vector6d d = h * Vector6d::Unit(k);
      const Vector6d measured = PoseMinus(PosePlus(X, d).Inverse(), X.Inverse()) / h;
      const double scale = 1.0 + X.translation().norm();
      EXPECT_LT((measured - J.col(k)).norm(), 1e-5 * scale) << "column " << k;
    }
  }
}

TEST(RosConversions, ConjugationMatchesFiniteDifferences) {
  std::mt19937 rng(11);
  for (const Pose3& X : TestPoses()) {
    const Pose3 A = RandomPose(rng, 0.3), B = RandomPose(rng, 0.3);
    const Matrix6d S = RandomSpd(rng);
    // Sigma_Y = J S J^T: recover J column by column from unit covariances' rank-1 images.
    const double h = 1e-7;
    Matrix6d J;
    for (int k = 0; k < 6; ++k)
      J.col(k) = PoseMinus(A * PosePlus(X, Vector6d(h * Vector6d::Unit(k))) * B, A * X * B) / h;
    const Matrix6d expected = J * S * J.transpose();
    EXPECT_LT((ConjugatedCovariance(A, X, B, S) - expected).norm(),
              1e-5 * S.norm() * (1.0 + X.translation().norm()));
  }
}

}  // namespace
}  // namespace mbfuse::ros_bridge
