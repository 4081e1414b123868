// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "mbfuse/factors/imu_preintegration.h"
#include "mbfuse/factors/pose3.h"

namespace mbfuse {

// An IMU beside a sequence (docs/executables.md, "IMU files"): its readings in `imu.txt`, EuRoC's
// and TUM-VI's CSV (`t_ns,w_x,w_y,w_z,a_x,a_y,a_z`, rad/s and m/s^2 in the IMU's frame), and its
// calibration in `imu.yaml` with Kalibr's names.

/// A Kalibr calibration: the IMU's noise (imu.yaml) and where it sits (camchain-imucam.yaml's
/// T_cam_imu and timeshift_cam_imu: t_imu = t_cam + time_shift_s).
struct ImuCalibration {
  ImuNoise noise;
  Pose3 T_C_I;
  double time_shift_s = 0.0;
  double update_rate_hz = 200.0;
};

/// Reads readings: comma-separated (spaces allowed), '#' lines are comments, stamps in ns and
/// strictly increasing.
/// @throws std::runtime_error naming the file and line for a malformed line, a non-finite value,
/// a stamp that does not increase, or a file that cannot be read or holds no reading.
std::vector<ImuSample> ReadImuCsv(const std::string& path);
/// Writes readings with EuRoC's header line (full double precision).
/// @throws std::runtime_error if the file cannot be written.
void WriteImuCsv(const std::string& path, const std::vector<ImuSample>& samples);

/// A simulated IMU's true biases at one reading (mbfuse_gen's imu_biases.txt).
struct ImuBiasSample {
  int64_t t_ns = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< [rad/s]
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< [m/s^2]
};

/// Reads imu_biases.txt (`t_ns b_g_x b_g_y b_g_z b_a_x b_a_y b_a_z`, the readings' layout).
/// @throws std::runtime_error as ReadImuCsv.
std::vector<ImuBiasSample> ReadImuBiases(const std::string& path);

/// Reads accelerometer_noise_density, accelerometer_random_walk, gyroscope_noise_density,
/// gyroscope_random_walk (required), update_rate, and T_cam_imu (a 4x4 list of rows) and
/// timeshift_cam_imu, at the top level or under cam0 as Kalibr's camchain-imucam.yaml has them
/// (identity and 0 when absent).
/// @throws std::runtime_error naming the file and the key for a missing or bad value, a T_cam_imu
/// that is not a rigid transform (rotation orthonormal to 1e-6, last row 0 0 0 1).
ImuCalibration ReadImuCalibration(const std::string& path);
/// Writes what ReadImuCalibration reads.
void WriteImuCalibration(const std::string& path, const ImuCalibration& calibration);

}  // namespace mbfuse
