// SPDX-License-Identifier: BSD-3-Clause
#include "imu_input.h"

#include <algorithm>
#include <cmath>

#include "ros_conversions.h"

namespace mbfuse::ros_bridge {

ImuResult ToImuSample(const sensor_msgs::Imu& msg, const std::string& imu_frame) {
  ImuResult result;
  if (!imu_frame.empty() && msg.header.frame_id != imu_frame) {
    result.rejected = reject::kUnknownFrame;
    return result;
  }
  if (msg.angular_velocity_covariance[0] == -1.0 || msg.linear_acceleration_covariance[0] == -1.0) {
    result.rejected = reject::kNotProvided;
    return result;
  }
  ImuSample sample;
  sample.t_ns = ToNanoseconds(msg.header.stamp);
  sample.gyro =
      Eigen::Vector3d(msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z);
  sample.accel = Eigen::Vector3d(
      msg.linear_acceleration.x, msg.linear_acceleration.y, msg.linear_acceleration.z);
  if (!sample.gyro.allFinite() || !sample.accel.allFinite()) {
    result.rejected = reject::kNotFinite;
    return result;
  }
  result.sample = sample;
  return result;
}

sensor_msgs::Imu ToImuMsg(const ImuSample& sample, const std::string& frame_id) {
  sensor_msgs::Imu msg;
  msg.header.stamp = ToRosTime(sample.t_ns);
  msg.header.frame_id = frame_id;
  msg.orientation_covariance[0] = -1.0;
  msg.angular_velocity.x = sample.gyro.x();
  msg.angular_velocity.y = sample.gyro.y();
  msg.angular_velocity.z = sample.gyro.z();
  msg.linear_acceleration.x = sample.accel.x();
  msg.linear_acceleration.y = sample.accel.y();
  msg.linear_acceleration.z = sample.accel.z();
  return msg;
}

BodyTwist TwistOfBody(const PoseEstimate& estimate,
                      const MotionEstimate& motion,
                      const Eigen::Vector3d& gyro,
                      double reading_interval_s,
                      const ImuOptions& imu,
                      const Pose3& T_B_C) {
  const Pose3 T_I_B = imu.T_C_I.Inverse() * T_B_C.Inverse();
  const Eigen::Matrix3d R_M_I =
      (estimate.T_M_C.rotation() * imu.T_C_I.rotation()).toRotationMatrix();
  const Eigen::Matrix3d R_B_I = T_I_B.rotation().toRotationMatrix().transpose();
  const Eigen::Matrix3d R_B_M = estimate.T_M_B.rotation().toRotationMatrix().transpose();
  const Eigen::Vector3d w_I = gyro - motion.gyro_bias;
  BodyTwist twist;
  twist.angular = R_B_I * w_I;
  twist.linear = R_B_M * (motion.velocity_M + R_M_I * w_I.cross(T_I_B.translation()));
  // Linear in x = [v; b_g; n_g] (n_g: the reading's white noise, w_I = gyro + n_g - b_g):
  //   d linear = R_B_M dv - L (dn_g - db_g),  d angular = R_B_I (dn_g - db_g),
  // with L = R_B_M R_M_I [p_I_B]x the lever arm's.
  const Eigen::Matrix3d L = R_B_M * R_M_I * Hat<double>(T_I_B.translation());
  Eigen::Matrix<double, 6, 9> J;
  J << R_B_M, L, -L, Eigen::Matrix3d::Zero(), -R_B_I, R_B_I;
  Matrix9d inputs = Matrix9d::Zero();
  inputs.topLeftCorner<6, 6>() = motion.covariance.topLeftCorner<6, 6>();
  inputs.bottomRightCorner<3, 3>() = imu.noise.gyro_noise_density * imu.noise.gyro_noise_density /
                                     std::max(reading_interval_s, 1e-6) *
                                     Eigen::Matrix3d::Identity();
  twist.covariance = J * inputs * J.transpose();
  twist.covariance = 0.5 * (twist.covariance + twist.covariance.transpose()).eval();
  return twist;
}

std::vector<RelativePose> OdometryHold::Release(int64_t* without_readings) {
  std::vector<RelativePose> released;
  while (!held_.empty()) {
    const bool covered = latest_reading_ns_ >= held_.front().t_to_ns;
    const bool waited = held_.back().t_to_ns - held_.front().t_to_ns > max_wait_ns_;
    if (!covered && !waited)
      break;
    if (!covered)
      ++*without_readings;
    released.push_back(held_.front());
    held_.pop_front();
  }
  return released;
}

}  // namespace mbfuse::ros_bridge
