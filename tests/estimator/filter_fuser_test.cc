// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/filter_fuser.h"

#include <gtest/gtest.h>

#include "testing/fuser_helpers.h"

namespace mbfuse {
namespace {

AbsolutePose Absolute(int64_t t_ns, const Pose3& pose, const Matrix6d& covariance) {
  AbsolutePose absolute;
  absolute.t_ns = t_ns;
  absolute.T_M_C = pose;
  absolute.covariance = covariance;
  return absolute;
}

RelativePose Step(int64_t from, int64_t to, const Pose3& motion, const Matrix6d& covariance) {
  RelativePose odometry;
  odometry.t_from_ns = from;
  odometry.t_to_ns = to;
  odometry.T_from_to = motion;
  odometry.covariance = covariance;
  return odometry;
}

// With H = I and a pure translation offset the EKF update is the scalar-free closed form
// x+ = x + P (P + R)^-1 (z - x), P+ = P - P (P + R)^-1 P.
TEST(FilterFuser, KalmanUpdateMatchesTheClosedForm) {
  FilterFuser ekf(FilterFuser::Update::kKalman, FuserOptions());
  Matrix6d P0 = Matrix6d::Identity() * 0.04;
  P0(0, 1) = P0(1, 0) = 0.01;
  ekf.AddAbsolute(Absolute(0, Pose3::Identity(), P0));
  Matrix6d R = Matrix6d::Identity() * 0.01;
  R(2, 2) = 0.09;
  const Pose3 z(Eigen::Vector3d(0.1, -0.05, 0.2), Eigen::Quaterniond::Identity());
  EXPECT_EQ(ekf.AddAbsolute(Absolute(0, z, R)), Verdict::kAccepted);
  const Matrix6d K = P0 * (P0 + R).inverse();
  const Vector6d expected = K * PoseMinus(z, Pose3::Identity());
  const PoseEstimate latest = *ekf.Latest();
  EXPECT_LT((PoseMinus(latest.T_M_C, Pose3::Identity()) - expected).norm(), 1e-12);
  EXPECT_LT((latest.covariance - (P0 - K * P0)).norm(), 1e-12);
}

TEST(FilterFuser, ResetSnapsToTheMeasurementAndOdometryModeIgnoresIt) {
  FilterFuser reset(FilterFuser::Update::kHardReset, FuserOptions());
  FilterFuser odometry(FilterFuser::Update::kNone, FuserOptions());
  const Matrix6d R = 1e-2 * Matrix6d::Identity();
  const Pose3 z(Eigen::Vector3d(0.1, 0.1, 0), Eigen::Quaterniond::Identity());
  for (FilterFuser* fuser : {&reset, &odometry}) {
    fuser->AddAbsolute(Absolute(0, Pose3::Identity(), R));
    fuser->AddOdometry(Step(0, 10, Pose3::Identity(), 1e-4 * Matrix6d::Identity()));
  }
  EXPECT_EQ(reset.AddAbsolute(Absolute(10, z, R)), Verdict::kAccepted);
  EXPECT_EQ(PoseMinus(reset.Latest()->T_M_C, z).norm(), 0.0);
  EXPECT_EQ(reset.Latest()->covariance, R);
  EXPECT_EQ(odometry.AddAbsolute(Absolute(10, z, R)), Verdict::kIgnored);
  EXPECT_EQ(PoseMinus(odometry.Latest()->T_M_C, Pose3::Identity()).norm(), 0.0);
}

// A late absolute pose is applied at its step and the odometry since is replayed.
TEST(FilterFuser, ReplaysOdometryAfterALateMeasurement) {
  FilterFuser reset(FilterFuser::Update::kHardReset, FuserOptions());
  const Matrix6d Q = 1e-6 * Matrix6d::Identity();
  const Pose3 forward(Eigen::Vector3d(0, 0, 0.1), Eigen::Quaterniond::Identity());
  reset.AddAbsolute(Absolute(0, Pose3::Identity(), 1e-4 * Matrix6d::Identity()));
  for (int k = 0; k < 5; ++k) {
    reset.AddOdometry(Step(k * 10, (k + 1) * 10, forward, Q));
  }
  const Pose3 corrected(Eigen::Vector3d(1.0, 0, 0.2), Eigen::Quaterniond::Identity());
  FuserOptions no_gate;
  EXPECT_EQ(reset.AddAbsolute(Absolute(20, corrected, 1e-4 * Matrix6d::Identity())),
            Verdict::kGated);
  FilterFuser ungated(FilterFuser::Update::kHardReset, [] {
    FuserOptions options;
    options.gate_quantile = 1.0;
    return options;
  }());
  ungated.AddAbsolute(Absolute(0, Pose3::Identity(), 1e-4 * Matrix6d::Identity()));
  for (int k = 0; k < 5; ++k) {
    ungated.AddOdometry(Step(k * 10, (k + 1) * 10, forward, Q));
  }
  EXPECT_EQ(ungated.AddAbsolute(Absolute(20, corrected, 1e-4 * Matrix6d::Identity())),
            Verdict::kAccepted);
  // Three steps of 0.1 after t = 20.
  EXPECT_LT((ungated.Latest()->T_M_C.translation() - Eigen::Vector3d(1.0, 0, 0.5)).norm(), 1e-12);
  const auto trajectory = ungated.Trajectory();
  ASSERT_EQ(trajectory.size(), 6u);
  EXPECT_LT((trajectory[2].T_M_C.translation() - corrected.translation()).norm(), 1e-12);
  EXPECT_LT(trajectory[1].T_M_C.translation().norm(), 0.11);  // Before the stamp: unchanged.
}

}  // namespace
}  // namespace mbfuse
