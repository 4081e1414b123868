// SPDX-License-Identifier: BSD-3-Clause
#include "measurement_input.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "ros_conversions.h"
#include "testing/random_poses.h"

namespace mbfuse::ros_bridge {
namespace {

using testing::RandomPose;

constexpr int64_t kStart = 1'000'000'000LL * 1'000'000'000LL;
constexpr int64_t kStep = 33'333'333;

Frames TestFrames() { return Frames(); }

nav_msgs::Odometry OdometryMsg(int64_t t_ns,
                               const Pose3& T_O_B,
                               const Matrix6d& twist_covariance,
                               const std::string& child = "base_link") {
  nav_msgs::Odometry msg;
  msg.header.stamp = ToRosTime(t_ns);
  msg.header.frame_id = "odom";
  msg.child_frame_id = child;
  msg.pose.pose = ToPoseMsg(T_O_B);
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(msg.twist.covariance.data()) =
      twist_covariance;
  return msg;
}

Matrix6d StepCovariance() {
  Vector6d sigma;
  sigma << 0.003, 0.002, 0.004, 0.001, 0.002, 0.0015;
  Matrix6d S = sigma.cwiseAbs2().asDiagonal();
  S(0, 4) = S(4, 0) = 0.3 * sigma(0) * sigma(4);
  return S;
}

TEST(DifferentialOdometry, GivesTheMotionBetweenMessagesInTheCameraFrame) {
  std::mt19937 rng(2);
  const Pose3 T_B_C = RandomPose(rng, 0.2);
  DifferentialOdometry differential(TestFrames(), T_B_C);
  const double dt = kStep * 1e-9;
  const Matrix6d S = StepCovariance();
  Pose3 T_O_B = RandomPose(rng);
  EXPECT_FALSE(differential.Add(OdometryMsg(kStart, T_O_B, S / (dt * dt))).relative);
  for (int k = 1; k <= 20; ++k) {
    const Pose3 step = RandomPose(rng, 0.05);
    T_O_B = T_O_B * step;
    const auto result = differential.Add(OdometryMsg(kStart + k * kStep, T_O_B, S / (dt * dt)));
    ASSERT_TRUE(result.relative) << result.rejected;
    EXPECT_EQ(result.relative->t_from_ns, kStart + (k - 1) * kStep);
    EXPECT_EQ(result.relative->t_to_ns, kStart + k * kStep);
    const Pose3 expected = T_B_C.Inverse() * step * T_B_C;
    EXPECT_LT(PoseMinus(result.relative->T_from_to, expected).norm(), 1e-9);
    const Matrix6d expected_cov = ConjugatedCovariance(T_B_C.Inverse(), step, T_B_C, S);
    EXPECT_LT((result.relative->covariance - expected_cov).norm(), 1e-9 * S.norm());
  }
}

TEST(DifferentialOdometry, CameraOdometryNeedsNoExtrinsic) {
  std::mt19937 rng(4);
  DifferentialOdometry differential(TestFrames(), RandomPose(rng, 0.2));
  const Pose3 a = RandomPose(rng), step = RandomPose(rng, 0.05);
  const Matrix6d S = StepCovariance();
  const std::string camera = TestFrames().camera;
  (void)differential.Add(OdometryMsg(kStart, a, S, camera));
  const auto result = differential.Add(OdometryMsg(kStart + kStep, a * step, S, camera));
  ASSERT_TRUE(result.relative);
  EXPECT_LT(PoseMinus(result.relative->T_from_to, step).norm(), 1e-9);
}

// Without a twist covariance: the two pose covariances, propagated as if independent. Checked
// against the relative pose's response to each pose's ROS perturbations.
TEST(DifferentialOdometry, WithoutTwistCovarianceUsesBothPoseCovariances) {
  std::mt19937 rng(9);
  DifferentialOdometry differential(TestFrames(), Pose3());
  const Pose3 a = RandomPose(rng), b = a * RandomPose(rng, 0.1);
  const Matrix6d Sa = StepCovariance(), Sb = 2.0 * StepCovariance();
  auto with_pose_covariance = [](nav_msgs::Odometry msg, const Matrix6d& S) {
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(msg.pose.covariance.data()) = S;
    return msg;
  };
  (void)differential.Add(with_pose_covariance(OdometryMsg(kStart, a, Matrix6d::Zero()), Sa));
  const auto result =
      differential.Add(with_pose_covariance(OdometryMsg(kStart + kStep, b, Matrix6d::Zero()), Sb));
  ASSERT_TRUE(result.relative) << result.rejected;
  // Numeric Jacobians of a^-1 b with respect to ROS perturbations of a and of b.
  auto ros_perturbed = [](const Pose3& p, const Vector6d& d) {
    return Pose3(p.translation() + d.head<3>(),
                 ExpSO3<double>(Eigen::Vector3d(d.tail<3>())) * p.rotation());
  };
  const Pose3 rel = a.Inverse() * b;
  Matrix6d Ja, Jb;
  const double h = 1e-7;
  for (int k = 0; k < 6; ++k) {
    const Vector6d d = h * Vector6d::Unit(k);
    Ja.col(k) = PoseMinus(ros_perturbed(a, d).Inverse() * b, rel) / h;
    Jb.col(k) = PoseMinus(a.Inverse() * ros_perturbed(b, d), rel) / h;
  }
  const Matrix6d expected = Ja * Sa * Ja.transpose() + Jb * Sb * Jb.transpose();
  EXPECT_LT((result.relative->covariance - expected).norm(), 1e-5 * expected.norm());
}

TEST(DifferentialOdometry, RefusesBadMessagesAndKeepsTheChain) {
  std::mt19937 rng(5);
  DifferentialOdometry differential(TestFrames(), Pose3());
  const Matrix6d S = StepCovariance() * 1e3;
  const Pose3 a = RandomPose(rng), b = a * RandomPose(rng, 0.05);
  (void)differential.Add(OdometryMsg(kStart, a, S));
  EXPECT_EQ(differential.Add(OdometryMsg(kStart + kStep, b, S, "wheel")).rejected,
            reject::kUnknownFrame);
  nav_msgs::Odometry nan_pose = OdometryMsg(kStart + kStep, b, S);
  nan_pose.pose.pose.position.y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(differential.Add(nan_pose).rejected, reject::kNotFinite);
  nav_msgs::Odometry nan_covariance = OdometryMsg(kStart + kStep, b, S);
  nan_covariance.twist.covariance[14] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(differential.Add(nan_covariance).rejected, reject::kNotFinite);
  nav_msgs::Odometry zero_quaternion = OdometryMsg(kStart + kStep, b, S);
  zero_quaternion.pose.pose.orientation = geometry_msgs::Quaternion();
  zero_quaternion.pose.pose.orientation.w = 0.0;
  EXPECT_EQ(differential.Add(zero_quaternion).rejected, reject::kNotFinite);
  EXPECT_EQ(differential.Add(OdometryMsg(kStart, b, S)).rejected, reject::kStampNotIncreasing);
  EXPECT_EQ(differential.Add(OdometryMsg(kStart - kStep, b, S)).rejected,
            reject::kStampNotIncreasing);
  Matrix6d not_spd = S;
  not_spd(2, 2) = -1.0;
  EXPECT_EQ(differential.Add(OdometryMsg(kStart + kStep, b, not_spd)).rejected,
            reject::kBadCovariance);
  // No covariance at all (twist and pose zero) is not "perfectly known".
  EXPECT_EQ(differential.Add(OdometryMsg(kStart + kStep, b, Matrix6d::Zero())).rejected,
            reject::kBadCovariance);
  // The next good message chains from the last accepted one.
  const auto good = differential.Add(OdometryMsg(kStart + 2 * kStep, b, S));
  ASSERT_TRUE(good.relative) << good.rejected;
  EXPECT_EQ(good.relative->t_from_ns, kStart);
  EXPECT_LT(PoseMinus(good.relative->T_from_to, a.Inverse() * b).norm(), 1e-9);
}

geometry_msgs::PoseWithCovarianceStamped PoseMsg(const std::string& frame,
                                                 const Pose3& pose,
                                                 const Matrix6d& ros_covariance) {
  geometry_msgs::PoseWithCovarianceStamped msg;
  msg.header.stamp = ToRosTime(kStart);
  msg.header.frame_id = frame;
  msg.pose.pose = ToPoseMsg(pose);
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(msg.pose.covariance.data()) =
      ros_covariance;
  return msg;
}

TEST(AbsolutePoseInput, MapFramePosesAreOfBaseLink) {
  std::mt19937 rng(6);
  const Pose3 T_B_C = RandomPose(rng, 0.2), T_M_B = RandomPose(rng);
  const Matrix6d S = StepCovariance();
  const AbsoluteResult result = ToAbsolutePose(PoseMsg("map", T_M_B, S), TestFrames(), T_B_C);
  ASSERT_TRUE(result.pose) << result.rejected;
  EXPECT_EQ(result.pose->t_ns, kStart);
  EXPECT_LT(PoseMinus(result.pose->T_M_C, T_M_B * T_B_C).norm(), 1e-9);
  const Matrix6d expected = ConjugatedCovariance(
      Pose3(), T_M_B, T_B_C, FromRosCovariance(PoseMsg("map", T_M_B, S).pose.covariance, T_M_B));
  EXPECT_LT((result.pose->covariance - expected).norm(), 1e-12);
}

// visp_tracker's object_position_covariance: the model's pose in the camera, with ROS's
// covariance. The camera pose's covariance must describe the same spread: checked by mapping
// ROS perturbations of T_C_M through the inverse numerically.
TEST(AbsolutePoseInput, CameraFramePosesAreTheModelInTheCameraAndAreInverted) {
  std::mt19937 rng(8);
  const Pose3 T_C_M = RandomPose(rng);
  const Matrix6d S = StepCovariance();
  const AbsoluteResult result =
      ToAbsolutePose(PoseMsg(TestFrames().camera, T_C_M, S), TestFrames(), RandomPose(rng, 0.2));
  ASSERT_TRUE(result.pose) << result.rejected;
  EXPECT_LT(PoseMinus(result.pose->T_M_C, T_C_M.Inverse()).norm(), 1e-9);
  Matrix6d J;
  const double h = 1e-7;
  for (int k = 0; k < 6; ++k) {
    const Vector6d d = h * Vector6d::Unit(k);
    const Pose3 perturbed(T_C_M.translation() + d.head<3>(),
                          ExpSO3<double>(Eigen::Vector3d(d.tail<3>())) * T_C_M.rotation());
    J.col(k) = PoseMinus(perturbed.Inverse(), T_C_M.Inverse()) / h;
  }
  const Matrix6d expected = J * S * J.transpose();
  EXPECT_LT((result.pose->covariance - expected).norm(), 1e-5 * expected.norm());
}

TEST(AbsolutePoseInput, RefusesUnknownFramesNanAndNonSpdCovariances) {
  const Matrix6d S = StepCovariance();
  EXPECT_EQ(ToAbsolutePose(PoseMsg("world", Pose3(), S), TestFrames(), Pose3()).rejected,
            reject::kUnknownFrame);
  EXPECT_EQ(ToAbsolutePose(PoseMsg("", Pose3(), S), TestFrames(), Pose3()).rejected,
            reject::kUnknownFrame);
  auto nan = PoseMsg("map", Pose3(), S);
  nan.pose.covariance[7] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ToAbsolutePose(nan, TestFrames(), Pose3()).rejected, reject::kNotFinite);
  Matrix6d asymmetric = S;
  asymmetric(0, 1) = 1e-3;
  EXPECT_EQ(ToAbsolutePose(PoseMsg("map", Pose3(), asymmetric), TestFrames(), Pose3()).rejected,
            reject::kBadCovariance);
  EXPECT_EQ(
      ToAbsolutePose(PoseMsg("map", Pose3(), Matrix6d::Zero()), TestFrames(), Pose3()).rejected,
      reject::kBadCovariance);
}

}  // namespace
}  // namespace mbfuse::ros_bridge
