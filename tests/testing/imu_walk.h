// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// A walk with an IMU for the smoother's tests: the camera's motion, its simulated IMU and a driver
// that feeds readings, odometry, IMU-only states and absolute poses in the order a pipeline would.
#include <cmath>
#include <cstdint>
#include <random>

#include <gtest/gtest.h>

#include "mbfuse/common/imu_simulator.h"
#include "mbfuse/estimator/fuser.h"

namespace mbfuse::testing {

constexpr double kFrameRate = 30.0;
constexpr double kImuRate = 200.0;

inline int64_t Ns(double t_s) { return std::llround(t_s * 1e9); }

// The camera on an IMU board: 3 cm to the side, turned 90 deg (optical z forward, the IMU's x).
inline Pose3 CameraFromImu() {
  return Pose3(Eigen::Vector3d(0.03, 0.0, 0.01),
               Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY())));
}

// A walk along x at ~1 m/s with a gentle sway and a turn of the head: T_M_C(t).
inline Pose3 WalkingCamera(double t) {
  const Eigen::Vector3d p(
      1.0 * t + 0.1 * std::sin(0.8 * t), 0.15 * std::sin(1.1 * t), 1.4 + 0.03 * std::sin(3.0 * t));
  const Eigen::Quaterniond yaw(
      Eigen::AngleAxisd(0.3 * std::sin(0.5 * t), Eigen::Vector3d::UnitZ()));
  const Eigen::Quaterniond tilt(
      Eigen::AngleAxisd(0.05 * std::sin(1.7 * t), Eigen::Vector3d::UnitX()));
  // Optical frame looking along x: z forward = M's x, x right = -y, y down = -z.
  Eigen::Matrix3d look;
  look << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return Pose3(p, yaw * tilt * Eigen::Quaterniond(look));
}

inline FuserOptions ImuFuserOptions(const ImuModel& model) {
  FuserOptions options;
  options.imu.enabled = true;
  options.imu.noise = model.noise;
  options.imu.T_C_I = CameraFromImu();
  return options;
}

inline SimulatedImu SimulateWalkImu(const ImuModel& model, double duration_s, uint64_t seed) {
  const Pose3 T_C_I = CameraFromImu();
  return SimulateImu([&](double t) { return WalkingCamera(t) * T_C_I; },
                     0.0,
                     duration_s + 0.1,
                     kImuRate,
                     model,
                     seed);
}

inline Matrix6d Diagonal(double sigma_m, double sigma_rad) {
  Vector6d d;
  d << Eigen::Vector3d::Constant(sigma_m * sigma_m),
      Eigen::Vector3d::Constant(sigma_rad * sigma_rad);
  return d.asDiagonal();
}

/// Drives a fuser along the walk: readings up to each frame first, then the frame's odometry
/// (noisy) while `odometry_until_s`, else AddInertialState; absolute poses every 6th frame while
/// `absolute_until_s`.
struct Drive {
  double duration_s = 10.0;
  double odometry_until_s = 1e9;
  double absolute_until_s = 1e9;
  int absolute_every_n_frames = 6;
  bool feed_imu = true;
};

inline void RunWalk(Fuser& fuser, const SimulatedImu& imu, const Drive& drive, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  const auto noise = [&](double sigma) {
    Eigen::Vector3d v;
    for (int i = 0; i < 3; ++i) v(i) = sigma * unit(rng);  // In order: reproducible everywhere.
    return v;
  };
  const Matrix6d odometry_covariance = Diagonal(0.003, 0.002);
  const Matrix6d absolute_covariance = Diagonal(0.01, 0.005);
  std::size_t next_reading = 0;
  const int frames = static_cast<int>(drive.duration_s * kFrameRate);
  for (int k = 0; k <= frames; ++k) {
    const double t = k / kFrameRate;
    while (drive.feed_imu && next_reading < imu.samples.size() &&
           imu.samples[next_reading].t_ns <= Ns(t) + Ns(1.0 / kImuRate)) {
      fuser.AddImu(imu.samples[next_reading++]);
    }
    if (k > 0) {
      const double t_prev = (k - 1) / kFrameRate;
      if (t <= drive.odometry_until_s) {
        RelativePose odometry;
        odometry.t_from_ns = Ns(t_prev);
        odometry.t_to_ns = Ns(t);
        Vector6d d;
        d.head<3>() = noise(0.003);
        d.tail<3>() = noise(0.002);
        odometry.T_from_to = PosePlus(WalkingCamera(t_prev).Inverse() * WalkingCamera(t), d);
        odometry.covariance = odometry_covariance;
        fuser.AddOdometry(odometry);
      } else {
        ASSERT_TRUE(fuser.AddInertialState(Ns(t))) << "t " << t;
      }
    }
    if (k % drive.absolute_every_n_frames == 0 && t <= drive.absolute_until_s) {
      AbsolutePose absolute;
      absolute.t_ns = Ns(t);
      Vector6d d;
      d.head<3>() = noise(0.01);
      d.tail<3>() = noise(0.005);
      absolute.T_M_C = PosePlus(WalkingCamera(t), d);
      absolute.covariance = absolute_covariance;
      fuser.AddAbsolute(absolute);
    }
  }
}

}  // namespace mbfuse::testing
