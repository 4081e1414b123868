// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cmath>
#include <memory>

#include <ceres/sized_cost_function.h>

#include "mbfuse/factors/imu_preintegration.h"
#include "mbfuse/factors/sqrt_information.h"

namespace mbfuse {

/// Preintegrated IMU readings between the states i and j (Forster et al., T-RO 2017, Eq. 45),
/// with the biases' random walk between them.
///
/// The states are camera poses T_M_C and motion blocks [v; b_g; b_a] (kMotionSize). The IMU's
/// pose is T_M_I = T_M_C * T_C_I (T_C_I is Kalibr's T_cam_imu), its velocity v is in M, gravity
/// g_M is known (z up: g_M = [0, 0, -9.81]). With R, p the IMU's rotation and position, dt the
/// interval and the deltas corrected to first order for the bias change db = b_i - b_lin:
///   dR' = dR Exp(dR_dbg db_g),  dv' = dv + dv_dbg db_g + dv_dba db_a,  dp' likewise,
///   e_R = Log(dR'^-1 R_i^-1 R_j)
///   e_v = R_i^-1 (v_j - v_i - g dt) - dv'
///   e_p = R_i^-1 (p_j - p_i - v_i dt - g dt^2 / 2) - dp'
///   r = [S (e_R; e_v; e_p);  (b_g,j - b_g,i) / (s_gw sqrt(dt));  (b_a,j - b_a,i) / (s_aw
///   sqrt(dt))]
/// with S^T S the inverse of the preintegration's covariance and s_gw, s_aw the bias random walks.
/// Blocks: T_M_Ci, T_M_Cj (Pose3, 7 each), motion_i, motion_j (9 each): poses first, as in every
/// factor the smoother holds.
/// Jacobians are analytic (derived in docs/estimator.md, "The IMU"): automatic differentiation
/// over the factor's 32 parameters made it most of a frame's cost.
class ImuFactor final
    : public ceres::SizedCostFunction<15, kPoseSize, kPoseSize, kMotionSize, kMotionSize> {
 public:
  static constexpr int kNumResiduals = 15;

  /// @throws std::invalid_argument if the preintegration's covariance is not positive definite
  /// (an empty preintegration).
  ImuFactor(const ImuPreintegration& preintegration,
            const Pose3& T_C_I,
            const Eigen::Vector3d& gravity_M);

  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override;

  static std::unique_ptr<ceres::CostFunction> Create(const ImuPreintegration& preintegration,
                                                     const Pose3& T_C_I,
                                                     const Eigen::Vector3d& gravity_M) {
    return std::make_unique<ImuFactor>(preintegration, T_C_I, gravity_M);
  }

 private:
  ImuPreintegration pre_;
  Pose3 T_C_I_;
  Eigen::Vector3d gravity_M_;
  Matrix9d S_;
  double inverse_sigma_gw_;
  double inverse_sigma_aw_;
};

}  // namespace mbfuse
