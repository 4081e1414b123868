// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// Relative pose from odometry: T_from_to maps points in the camera frame at t_to into the camera
/// frame at t_from. The covariance is over the Pose3Manifold tangent of T_from_to
/// (docs/conventions.md).
struct RelativePose {
  int64_t t_from_ns = 0;
  int64_t t_to_ns = 0;
  Pose3 T_from_to;
  Matrix6d covariance = Matrix6d::Identity();
};

/// Absolute camera pose in the model frame (e.g. from the model-based tracker), with covariance
/// over the Pose3Manifold tangent of T_M_C and a tracker-defined quality in [0, 1] (informative).
struct AbsolutePose {
  int64_t t_ns = 0;
  Pose3 T_M_C;
  Matrix6d covariance = Matrix6d::Identity();
  double quality = 1.0;
};

/// An absolute pose that observes only part of the pose: depth aligned to a corridor's walls, floor
/// and ceiling says where the camera is across the corridor, how high and how it is turned, and
/// nothing along it. `information` is over the Pose3Manifold tangent of T_M_C, symmetric positive
/// semi-definite and may be singular; the fuser constrains only the directions it observes (its
/// rank), and T_M_C along the others is not used.
struct PartialAbsolutePose {
  int64_t t_ns = 0;
  Pose3 T_M_C;
  Matrix6d information = Matrix6d::Zero();
};

/// Whether an estimate is backed by a recent absolute pose.
enum class EstimateStatus {
  kFused,         ///< An absolute pose was accepted within FuserOptions::fused_timeout_s.
  kDeadReckoning  ///< Odometry only since then: the error grows with the distance travelled.
};

/// A fused pose with its marginal covariance, for the camera (C) and for the body (B).
struct PoseEstimate {
  int64_t t_ns = 0;
  Pose3 T_M_C;
  Matrix6d covariance = Matrix6d::Zero();  ///< Over the tangent of T_M_C.
  Pose3 T_M_B;
  Matrix6d covariance_body = Matrix6d::Zero();  ///< Over the tangent of T_M_B.
  EstimateStatus status = EstimateStatus::kDeadReckoning;
};

/// With an IMU: the newest state's motion, [v; b_g; b_a], and its covariance over those 9.
struct MotionEstimate {
  int64_t t_ns = 0;
  Eigen::Vector3d velocity_M = Eigen::Vector3d::Zero();  ///< The IMU's velocity, in M [m/s].
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   ///< [rad/s]
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  ///< [m/s^2]
  Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();
};

/// What became of an absolute pose.
enum class Verdict {
  kInitialized,  ///< It initialised the estimator.
  kAccepted,     ///< Fused.
  kGated,        ///< Rejected by the chi-squared test against the prediction.
  kTooOld,       ///< Older than the window or the replay history.
  kDeferred,     ///< Newer than the latest odometry: held until odometry reaches its stamp.
  kIgnored,      ///< The mode does not use absolute poses after initialisation (odometry mode).
  kSolveFailed   ///< The optimisation failed; the previous state was kept.
};

const char* ToString(Verdict verdict);

/// An estimate of the camera pose with the body pose and covariance derived from it
/// (T_M_B = T_M_C * T_B_C^-1, its covariance moved through the composition's Jacobian).
PoseEstimate EstimateWithBody(int64_t t_ns,
                              const Pose3& T_M_C,
                              const Matrix6d& covariance,
                              const Pose3& T_B_C,
                              EstimateStatus status);

/// Counters and timings, for reports and tests.
struct Diagnostics {
  int64_t odometry_received = 0;
  int64_t odometry_dropped = 0;  ///< Stale odometry before (re)initialisation.
  int64_t absolute_received = 0;
  int64_t absolute_accepted = 0;  ///< Including the one that initialised.
  int64_t absolute_gated = 0;
  int64_t absolute_too_old = 0;
  int64_t absolute_ignored = 0;
  int64_t absolute_deferred = 0;  ///< Deferred at arrival; their final verdict is counted too.
  int64_t solves = 0;
  int64_t failed_solves = 0;
  int64_t solver_iterations = 0;  ///< Summed over the solves (steps tried, not the first cost).
  int window_size = 0;            ///< States currently optimised (smoother) or kept (filters).
  int marginalization_prior_rank = 0;
  double last_solve_ms = 0.0;
  double last_mahalanobis_sq = 0.0;  ///< Of the last measurement tested by a chi-squared gate.
  int last_gate_dof = 0;             ///< Its degrees of freedom.
  int64_t factors_gated = 0;         ///< Loop closures and user factors rejected by their gate.
  /// Factors on a leaving state that could not be linearised, dropped instead of marginalised.
  int64_t marginalization_dropped_factors = 0;
  int64_t partial_accepted = 0;  ///< Partial absolute poses fused.
  int64_t imu_steps = 0;         ///< Steps joined by preintegrated IMU readings.
  int64_t imu_gaps = 0;          ///< Steps with an IMU whose readings did not cover them.
  /// With an IMU: newest covariances updated by the factor on that state alone, not the window.
  int64_t covariance_folds = 0;
};

}  // namespace mbfuse
