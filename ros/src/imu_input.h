// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <algorithm>
#include <climits>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <sensor_msgs/Imu.h>

#include "mbfuse/estimator/options.h"
#include "mbfuse/estimator/types.h"
#include "measurement_input.h"  // reject:: reasons.

namespace mbfuse::ros_bridge {

/// A reading from a sensor_msgs/Imu (REP-145): angular velocity [rad/s] and specific force
/// [m/s^2, +g up at rest] in the IMU's frame, stamped on the IMU's clock. The noise comes from the
/// calibration, not the message; its orientation is not used. Refused: a frame_id other than
/// `imu_frame` (when that is not empty), non-finite values, and a message whose angular velocity
/// or linear acceleration covariance starts with -1 (REP-145: "this field is not provided").
struct ImuResult {
  std::optional<ImuSample> sample;
  std::string rejected;  ///< A reject:: reason, or empty.
};
ImuResult ToImuSample(const sensor_msgs::Imu& msg, const std::string& imu_frame);
/// The message of a reading, as ToImuSample reads it back (stamp, rates, specific force), with
/// no orientation (REP-145's -1) and unknown covariances (zeros): mbfuse_to_bag's and the tests'.
sensor_msgs::Imu ToImuMsg(const ImuSample& sample, const std::string& frame_id);

/// The body's twist from the IMU's motion (REP-105: nav_msgs/Odometry's twist is in the child
/// frame, base_link), for the estimate at the motion's stamp:
///   w_I = gyro - b_g,  w_B = R_B_I w_I,  v_B = R_M_B^T (v_I + R_M_I (w_I x p_I_B))
/// with p_I_B the body's origin in the IMU's frame. Its covariance, over [v_B; w_B], is that of
/// the velocity and gyroscope bias (with their correlation) and of the reading's white noise,
/// gyro_noise_density^2 / reading_interval_s, propagated through those (linear) expressions.
struct BodyTwist {
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   ///< [m/s], in the body frame.
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();  ///< [rad/s], in the body frame.
  Matrix6d covariance = Matrix6d::Zero();
};
BodyTwist TwistOfBody(const PoseEstimate& estimate,
                      const MotionEstimate& motion,
                      const Eigen::Vector3d& gyro,
                      double reading_interval_s,
                      const ImuOptions& imu,
                      const Pose3& T_B_C);

/// Odometry held until the IMU's readings reach its end: the fuser joins a state with the readings
/// up to its stamp only if they came before the odometry that makes it, and topics do not keep
/// the order they were published in. Odometry that waited while `max_wait_ns` of newer odometry
/// came (the IMU stalled or stopped) is let through without its readings, and counted.
class OdometryHold {
 public:
  explicit OdometryHold(int64_t max_wait_ns) : max_wait_ns_(max_wait_ns) {}

  void AddOdometry(const RelativePose& odometry) { held_.push_back(odometry); }
  /// The latest reading's stamp, on the camera's clock.
  void AddReadingStamp(int64_t t_ns) { latest_reading_ns_ = std::max(latest_reading_ns_, t_ns); }
  /// What may be fused now, in order; `without_readings` counts what waited too long.
  std::vector<RelativePose> Release(int64_t* without_readings);
  void Clear() { held_.clear(); }

 private:
  int64_t max_wait_ns_;
  int64_t latest_reading_ns_ = INT64_MIN;
  std::deque<RelativePose> held_;
};

}  // namespace mbfuse::ros_bridge
