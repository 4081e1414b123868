// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// How a new state joins the previous one through the IMU, shared by the smoother and the inertial
// filter (docs/estimator.md, "The IMU"): the readings kept, the link's factor and prediction, and
// the new state fused with its links alone.
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <ceres/cost_function.h>

#include "mbfuse/estimator/internal/linearization.h"
#include "mbfuse/estimator/options.h"
#include "mbfuse/factors/imu_preintegration.h"
#include "mbfuse/factors/pose3.h"

namespace mbfuse::internal {

/// Appends a reading, dropping those before the last one at or before keep_from_ns (the start of
/// the next step needs that one).
void KeepImuReading(const ImuSample& sample,
                    int64_t keep_from_ns,
                    std::vector<ImuSample>* readings);

/// The factor that joins a state at t_from_ns to a new one at t_to_ns through the IMU, and the new
/// state as the IMU predicts it.
struct InertialLink {
  /// An ImuFactor over both poses and motion blocks where the readings cover the step; else a
  /// MotionStateChangeFactor over the motion blocks alone, and the prediction is `from`'s.
  std::unique_ptr<ceres::CostFunction> cost;
  std::optional<ImuPreintegration> preintegration;  ///< With the ImuFactor.
  Pose3 T_M_C_to;
  Vector9d motion_to = Vector9d::Zero();
};
InertialLink LinkThroughImu(const std::vector<ImuSample>& readings,
                            const ImuOptions& imu,
                            int64_t t_from_ns,
                            const Pose3& T_M_C_from,
                            const Vector9d& motion_from,
                            int64_t t_to_ns);

/// The camera pose and motion block at the end of a preintegration from those at its start (the
/// biases carried over).
void PredictThroughImu(const ImuPreintegration& preintegration,
                       const ImuOptions& imu,
                       const Pose3& T_M_C_from,
                       const Vector9d& motion_from,
                       Pose3* T_M_C_to,
                       Vector9d* motion_to);

/// A new state fused with the factors that join it to the previous one (terms over poses and
/// motion blocks indexed 0 for the previous state, 1 for the new), the past summarised by the
/// previous state's joint covariance P_i (15 x 15: pose tangent, then motion block). With A_i,
/// A_j the whitened Jacobians and r0 the residual at the new state's prediction:
///   W = (A_i P_i A_i^T + I)^-1,  P_j = (A_j^T W A_j)^-1,  dx_j = -P_j A_j^T W r0:
/// the Kalman filter's propagation and update in one, and the newest state's marginal in the
/// linearised window. nullopt where A_j lacks full rank or a factor fails to evaluate.
struct LinkedState {
  Pose3 T_M_C;
  Vector9d motion = Vector9d::Zero();
  Eigen::MatrixXd covariance;  ///< 15 x 15.
  /// 30 x 30 over [from; to] (each state's pose, then its motion): the pair's joint marginal,
  /// where asked for (the smoother folds correlated poses into it; the ekf keeps no pair).
  std::optional<Eigen::MatrixXd> pair_covariance;
};
std::optional<LinkedState> FuseThroughLinks(const std::vector<ResidualTerm>& terms,
                                            const PoseBlock& x_from,
                                            const MotionBlock& motion_from,
                                            const Eigen::MatrixXd& P_from,
                                            const PoseBlock& x_to,
                                            const MotionBlock& motion_to,
                                            bool with_pair_covariance = false);

}  // namespace mbfuse::internal
