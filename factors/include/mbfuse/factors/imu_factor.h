// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cmath>
#include <memory>

#include <ceres/autodiff_cost_function.h>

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
/// Blocks: T_M_Ci (Pose3, 7), motion_i (9), T_M_Cj (Pose3, 7), motion_j (9).
class ImuFactor {
 public:
  static constexpr int kNumResiduals = 15;

  ImuFactor(const ImuPreintegration& preintegration,
            const Pose3& T_C_I,
            const Eigen::Vector3d& gravity_M)
      : pre_(preintegration),
        T_C_I_(T_C_I),
        gravity_M_(gravity_M),
        S_(SqrtInformationFromCovariance(preintegration.covariance())),
        inverse_sigma_gw_(
            1.0 / (preintegration.noise().gyro_random_walk * std::sqrt(preintegration.dt_s()))),
        inverse_sigma_aw_(
            1.0 / (preintegration.noise().accel_random_walk * std::sqrt(preintegration.dt_s()))) {}

  template <typename T>
  bool operator()(
      const T* T_M_Ci, const T* motion_i, const T* T_M_Cj, const T* motion_j, T* residuals) const {
    using Vector3 = Vector3T<T>;
    const Pose3T<T> T_C_I = T_C_I_.Cast<T>();
    const Pose3T<T> T_M_Ii = Pose3T<T>::Map(T_M_Ci) * T_C_I;
    const Pose3T<T> T_M_Ij = Pose3T<T>::Map(T_M_Cj) * T_C_I;
    const Eigen::Map<const Vector3> v_i(motion_i);
    const Eigen::Map<const Vector3> v_j(motion_j);
    const Eigen::Map<const Vector3> bg_i(motion_i + 3);
    const Eigen::Map<const Vector3> ba_i(motion_i + 6);
    const Eigen::Map<const Vector3> bg_j(motion_j + 3);
    const Eigen::Map<const Vector3> ba_j(motion_j + 6);
    const Vector3 dbg = bg_i - pre_.gyro_bias().cast<T>();
    const Vector3 dba = ba_i - pre_.accel_bias().cast<T>();

    const Eigen::Quaternion<T> dR =
        pre_.delta_rotation().cast<T>() * ExpSO3<T>(pre_.dR_dbg().cast<T>() * dbg);
    const Vector3 dv = pre_.delta_velocity().cast<T>() + pre_.dv_dbg().cast<T>() * dbg +
                       pre_.dv_dba().cast<T>() * dba;
    const Vector3 dp = pre_.delta_position().cast<T>() + pre_.dp_dbg().cast<T>() * dbg +
                       pre_.dp_dba().cast<T>() * dba;

    const T dt(pre_.dt_s());
    const Vector3 g = gravity_M_.cast<T>();
    const Eigen::Quaternion<T> q_i_inv = T_M_Ii.rotation().conjugate();
    Eigen::Matrix<T, 9, 1> e;
    e.template head<3>() = LogSO3<T>(dR.conjugate() * q_i_inv * T_M_Ij.rotation());
    e.template segment<3>(3) = q_i_inv * (v_j - v_i - g * dt) - dv;
    e.template tail<3>() =
        q_i_inv * (T_M_Ij.translation() - T_M_Ii.translation() - v_i * dt - T(0.5) * g * dt * dt) -
        dp;
    Eigen::Map<Eigen::Matrix<T, kNumResiduals, 1>> r(residuals);
    r.template head<9>() = S_.cast<T>() * e;
    r.template segment<3>(9) = T(inverse_sigma_gw_) * (bg_j - bg_i);
    r.template tail<3>() = T(inverse_sigma_aw_) * (ba_j - ba_i);
    return true;
  }

  /// @throws std::invalid_argument if the preintegration's covariance is not positive definite
  /// (an empty preintegration).
  static std::unique_ptr<ceres::CostFunction> Create(const ImuPreintegration& preintegration,
                                                     const Pose3& T_C_I,
                                                     const Eigen::Vector3d& gravity_M) {
    using Cost = ceres::AutoDiffCostFunction<ImuFactor,
                                             kNumResiduals,
                                             kPoseSize,
                                             kMotionSize,
                                             kPoseSize,
                                             kMotionSize>;
    return std::make_unique<Cost>(new ImuFactor(preintegration, T_C_I, gravity_M));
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
