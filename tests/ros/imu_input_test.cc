// SPDX-License-Identifier: BSD-3-Clause
// sensor_msgs/Imu in (REP-145), the body's twist out (REP-105), and odometry held for the IMU.
#include "imu_input.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "ros_conversions.h"
#include "testing/random_poses.h"

namespace mbfuse::ros_bridge {
namespace {

using testing::RandomPose;

sensor_msgs::Imu ImuMsg(int64_t t_ns, const std::string& frame = "imu_link") {
  ImuSample sample;
  sample.t_ns = t_ns;
  sample.gyro = Eigen::Vector3d(0.1, -0.2, 0.3);
  sample.accel = Eigen::Vector3d(0.0, 0.0, 9.81);
  return ToImuMsg(sample, frame);  // No orientation: REP-145 allows it, nothing needs it.
}

TEST(ImuInput, TakesRatesAndSpecificForceAndRefusesWhatItCannotUse) {
  const int64_t t = 1'700'000'000'123'456'789LL;
  const ImuResult ok = ToImuSample(ImuMsg(t), "imu_link");
  ASSERT_TRUE(ok.sample) << ok.rejected;
  EXPECT_EQ(ok.sample->t_ns, t);
  EXPECT_EQ(ok.sample->gyro, Eigen::Vector3d(0.1, -0.2, 0.3));
  EXPECT_EQ(ok.sample->accel, Eigen::Vector3d(0.0, 0.0, 9.81));
  EXPECT_EQ(ImuMsg(t).orientation_covariance[0], -1.0);
  EXPECT_TRUE(ToImuSample(ImuMsg(t, "camera_imu_optical_frame"), "").sample);  // Any frame.
  EXPECT_EQ(ToImuSample(ImuMsg(t, "base_link"), "imu_link").rejected, reject::kUnknownFrame);
  sensor_msgs::Imu no_gyro = ImuMsg(t);
  no_gyro.angular_velocity_covariance[0] = -1.0;
  EXPECT_EQ(ToImuSample(no_gyro, "").rejected, reject::kNotProvided);
  sensor_msgs::Imu no_accel = ImuMsg(t);
  no_accel.linear_acceleration_covariance[0] = -1.0;
  EXPECT_EQ(ToImuSample(no_accel, "").rejected, reject::kNotProvided);
  sensor_msgs::Imu nan = ImuMsg(t);
  nan.linear_acceleration.y = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ToImuSample(nan, "").rejected, reject::kNotFinite);
}

// A camera on a helix, turning; the IMU and the body elsewhere on the rig.
Pose3 Camera(double t) {
  const Eigen::Vector3d p(std::cos(0.7 * t), std::sin(0.7 * t), 0.2 * t);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.9 * t, Eigen::Vector3d(0.2, 0.3, 1).normalized()));
  return Pose3(p, q);
}

Eigen::Vector3d AngularRate(const Pose3& before, const Pose3& after, double dt) {
  return LogSO3<double>(before.rotation().conjugate() * after.rotation()) / dt;
}

TEST(ImuInput, TheTwistIsTheBodysVelocityInItsOwnFrame) {
  std::mt19937 rng(3);
  ImuOptions imu;
  imu.T_C_I = RandomPose(rng, 0.05);
  const Pose3 T_B_C = RandomPose(rng, 0.2);
  const double t = 1.3, h = 1e-5;
  const auto imu_pose = [&](double s) { return Camera(s) * imu.T_C_I; };
  const auto body_pose = [&](double s) { return Camera(s) * T_B_C.Inverse(); };
  MotionEstimate motion;
  motion.velocity_M = (imu_pose(t + h).translation() - imu_pose(t - h).translation()) / (2 * h);
  motion.gyro_bias = Eigen::Vector3d(0.01, -0.02, 0.005);
  const Eigen::Vector3d gyro =
      AngularRate(imu_pose(t - h), imu_pose(t + h), 2 * h) + motion.gyro_bias;
  const PoseEstimate estimate =
      EstimateWithBody(0, Camera(t), Matrix6d::Identity(), T_B_C, EstimateStatus::kFused);
  const BodyTwist twist = TwistOfBody(estimate, motion, gyro, 0.005, imu, T_B_C);
  const Eigen::Vector3d v_M =
      (body_pose(t + h).translation() - body_pose(t - h).translation()) / (2 * h);
  EXPECT_LT((twist.linear - body_pose(t).rotation().conjugate() * v_M).norm(), 1e-7);
  EXPECT_LT((twist.angular - AngularRate(body_pose(t - h), body_pose(t + h), 2 * h)).norm(), 1e-7);
}

// The covariance is the velocity's and gyroscope bias's (correlated) and the reading's white noise
// pushed through the twist, lever arm included (tens of centimetres here).
TEST(ImuInput, TheTwistsCovarianceIsTheMotionsPropagated) {
  std::mt19937 rng(4);
  ImuOptions imu;
  imu.T_C_I = RandomPose(rng, 0.03);
  const Pose3 T_B_C = RandomPose(rng, 0.1);
  const PoseEstimate estimate =
      EstimateWithBody(0, RandomPose(rng), Matrix6d::Identity(), T_B_C, EstimateStatus::kFused);
  MotionEstimate motion;
  motion.velocity_M = Eigen::Vector3d(0.5, -0.2, 0.1);
  const Eigen::MatrixXd A = testing::RandomMatrix(rng, 9, 9);
  motion.covariance = 1e-4 * A * A.transpose();
  const Eigen::Vector3d gyro(0.3, -0.1, 0.2);
  const double interval = 0.005;
  const BodyTwist twist = TwistOfBody(estimate, motion, gyro, interval, imu, T_B_C);
  // Numerical Jacobian over [v; b_g; the reading] (the accelerometer bias does not enter).
  Eigen::Matrix<double, 6, 9> J = Eigen::Matrix<double, 6, 9>::Zero();
  for (int i = 0; i < 9; ++i) {
    MotionEstimate moved = motion;
    Eigen::Vector3d moved_gyro = gyro;
    const double step = 1e-6;
    (i < 3 ? moved.velocity_M(i) : i < 6 ? moved.gyro_bias(i - 3) : moved_gyro(i - 6)) += step;
    const BodyTwist after = TwistOfBody(estimate, moved, moved_gyro, interval, imu, T_B_C);
    J.col(i) << (after.linear - twist.linear) / step, (after.angular - twist.angular) / step;
  }
  Matrix9d inputs = Matrix9d::Zero();
  inputs.topLeftCorner<6, 6>() = motion.covariance.topLeftCorner<6, 6>();
  const double white = imu.noise.gyro_noise_density * imu.noise.gyro_noise_density / interval;
  inputs.bottomRightCorner<3, 3>() = white * Eigen::Matrix3d::Identity();
  const Matrix6d expected = J * inputs * J.transpose();
  EXPECT_LT((twist.covariance - expected).norm(), 1e-6 * expected.norm())
      << twist.covariance << "\n\n"
      << expected;
  EXPECT_LT((twist.covariance - twist.covariance.transpose()).norm(), 1e-15);
}

RelativePose Step(int k) {
  RelativePose odometry;
  odometry.t_from_ns = (k - 1) * 33'000'000LL;
  odometry.t_to_ns = k * 33'000'000LL;
  return odometry;
}

TEST(OdometryHold, HoldsOdometryUntilTheReadingsPassItsEnd) {
  OdometryHold hold(100'000'000);
  int64_t without = 0;
  hold.AddOdometry(Step(1));
  EXPECT_TRUE(hold.Release(&without).empty());
  hold.AddReadingStamp(Step(1).t_to_ns - 1);
  EXPECT_TRUE(hold.Release(&without).empty());
  hold.AddReadingStamp(Step(1).t_to_ns);
  const std::vector<RelativePose> released = hold.Release(&without);
  ASSERT_EQ(released.size(), 1U);
  EXPECT_EQ(released[0].t_to_ns, Step(1).t_to_ns);
  EXPECT_EQ(without, 0);
  // The IMU stops: odometry waits while 100 ms of newer odometry comes, then goes without it.
  for (int k = 2; k <= 5; ++k) {
    hold.AddOdometry(Step(k));
    EXPECT_TRUE(hold.Release(&without).empty()) << k;
  }
  hold.AddOdometry(Step(6));  // 132 ms after step 2's end.
  const std::vector<RelativePose> late = hold.Release(&without);
  ASSERT_EQ(late.size(), 1U);
  EXPECT_EQ(late[0].t_to_ns, Step(2).t_to_ns);
  EXPECT_EQ(without, 1);
  hold.Clear();
  hold.AddReadingStamp(Step(9).t_to_ns);
  EXPECT_TRUE(hold.Release(&without).empty());
}

}  // namespace
}  // namespace mbfuse::ros_bridge
