// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The smoother's parameter blocks as poses and vectors, for its source files.
#include <Eigen/Core>

#include "mbfuse/estimator/internal/linearization.h"
#include "mbfuse/estimator/options.h"
#include "mbfuse/estimator/types.h"
#include "mbfuse/factors/imu_preintegration.h"
#include "mbfuse/factors/pose3.h"

namespace mbfuse::smoother_blocks {

/// A state's tangent with an IMU: its pose, then its motion block.
constexpr int kStateTangentSize = kPoseTangentSize + kMotionSize;

inline Pose3 PoseOf(const internal::PoseBlock& block) { return Pose3::Map(block.data()); }

inline internal::PoseBlock BlockOf(const Pose3& pose) {
  internal::PoseBlock block{};
  pose.Write(block.data());
  return block;
}

inline Vector9d VectorOf(const internal::MotionBlock& block) { return Vector9d(block.data()); }

inline internal::MotionBlock BlockOf(const Vector9d& motion) {
  internal::MotionBlock block{};
  Vector9d::Map(block.data()) = motion;
  return block;
}

// Per-axis sigmas for [v; b_g; b_a].
inline Vector9d MotionSigmas(double sigma_v, double sigma_bg, double sigma_ba) {
  Vector9d sigmas;
  sigmas << Eigen::Vector3d::Constant(sigma_v), Eigen::Vector3d::Constant(sigma_bg),
      Eigen::Vector3d::Constant(sigma_ba);
  return sigmas;
}

// What the first state's motion block is known to: ImuOptions's initial sigmas.
inline Vector9d InitialMotionSigmas(const ImuOptions& imu) {
  return MotionSigmas(
      imu.initial_velocity_sigma_mps, imu.initial_gyro_bias_sigma, imu.initial_accel_bias_sigma);
}

// The first state's joint covariance with an IMU: the initial pose's, and the motion block's from
// ImuOptions's initial sigmas, uncorrelated.
inline Eigen::MatrixXd InitialStateCovariance(const Matrix6d& pose_covariance,
                                              const ImuOptions& imu) {
  Eigen::MatrixXd state = Eigen::MatrixXd::Zero(kStateTangentSize, kStateTangentSize);
  state.topLeftCorner<kPoseTangentSize, kPoseTangentSize>() = pose_covariance;
  state.bottomRightCorner<kMotionSize, kMotionSize>() =
      InitialMotionSigmas(imu).cwiseAbs2().asDiagonal();
  return state;
}

// A state's motion block [v; b_g; b_a] and its covariance as what LatestMotion() gives.
inline MotionEstimate MotionEstimateOf(int64_t t_ns,
                                       const Vector9d& motion,
                                       const Matrix9d& covariance) {
  MotionEstimate estimate;
  estimate.t_ns = t_ns;
  estimate.velocity_M = motion.segment<3>(0);
  estimate.gyro_bias = motion.segment<3>(3);
  estimate.accel_bias = motion.segment<3>(6);
  estimate.covariance = covariance;
  return estimate;
}

// Square-root information of independent sigmas.
inline Matrix9d MotionSqrtInformation(const Vector9d& sigmas) {
  return sigmas.cwiseInverse().asDiagonal();
}

}  // namespace mbfuse::smoother_blocks
