// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mbfuse/factors/imu_preintegration.h"
#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// A class of IMU: the noise it reports (the ImuNoise a calibration would give) and how far its
/// biases start from zero.
struct ImuModel {
  std::string name;
  ImuNoise noise;
  double initial_gyro_bias_sigma = 0.0;   ///< Per axis [rad/s].
  double initial_accel_bias_sigma = 0.0;  ///< Per axis [m/s^2].
  /// Whether its readings carry that noise (an ideal IMU reports a noise the estimator can take,
  /// but its readings are exact).
  bool noisy = true;
};

/// "bmi055" (a RealSense D435i's: ImuNoise's defaults, turn-on biases of 0.3 deg/s and 0.05 m/s^2)
/// or "ideal" (no noise and no bias, for tests); nullopt for another name.
std::optional<ImuModel> ImuModelNamed(std::string_view name);
/// The names ImuModelNamed knows, joined by ", ".
std::string ImuModelNames();

/// Readings of an IMU that moves along T_M_I(t), with its model's white noise and bias random
/// walks, and the true biases at each reading.
struct SimulatedImu {
  std::vector<ImuSample> samples;
  std::vector<Eigen::Vector3d> gyro_bias;   ///< True, at each sample.
  std::vector<Eigen::Vector3d> accel_bias;  ///< True, at each sample.
};

/// Simulates readings at rate_hz over [t0_s, t1_s] from the motion's derivatives (central
/// differences over +-1 ms: the rate from the relative rotation, the acceleration from the second
/// difference of position; errors ~1e-5 of the values, far below a MEMS IMU's noise). Gravity is
/// -gravity_mps2 along M's z. Deterministic for a seed.
SimulatedImu SimulateImu(const std::function<Pose3(double t_s)>& T_M_I,
                         double t0_s,
                         double t1_s,
                         double rate_hz,
                         const ImuModel& model,
                         uint64_t seed,
                         double gravity_mps2 = 9.81);

}  // namespace mbfuse
