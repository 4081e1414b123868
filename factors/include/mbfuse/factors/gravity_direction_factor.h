// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>

#include <ceres/autodiff_cost_function.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// Roll and pitch from a measured gravity direction (an accelerometer or AHRS at rest): 2-DoF,
/// yaw is unobservable from it.
///   g_C_pred = R_M_C^T * g_M                (g_M: unit "down" direction in the model frame)
///   e = B^T (g_C_meas x g_C_pred)           (B: 3x2 orthonormal basis orthogonal to g_C_meas)
///   r = e / sigma_rad                       (2x1; |e| = sin(tilt error) ~ radians; isotropic)
/// Note: an error of exactly 180 degrees also has zero residual; gate such measurements upstream.
/// Blocks: T_M_C, Pose3 [tx ty tz qx qy qz qw] on Pose3Manifold.
class GravityDirectionFactor {
 public:
  static constexpr int kNumResiduals = 2;

  /// @param g_C_meas measured gravity direction in the camera frame (normalised here).
  /// @param sigma_rad standard deviation of the tilt error, radians (> 0).
  /// @param g_M gravity direction in the model frame (normalised here); default: -z.
  GravityDirectionFactor(const Eigen::Vector3d& g_C_meas,
                         double sigma_rad,
                         const Eigen::Vector3d& g_M = -Eigen::Vector3d::UnitZ())
      : g_C_meas_(g_C_meas.normalized()), g_M_(g_M.normalized()), inv_sigma_(1.0 / sigma_rad) {
    // Any unit vector not parallel to g_C_meas seeds the basis; pick the least aligned axis.
    Eigen::Index min_axis = 0;
    g_C_meas_.cwiseAbs().minCoeff(&min_axis);
    const Eigen::Vector3d seed = Eigen::Vector3d::Unit(min_axis);
    B_.col(0) = g_C_meas_.cross(seed).normalized();
    B_.col(1) = g_C_meas_.cross(B_.col(0));
  }

  template <typename T>
  bool operator()(const T* T_M_C, T* residuals) const {
    const Vector3T<T> g_C_pred =
        Pose3T<T>::Map(T_M_C).rotation().conjugate() * Vector3T<T>(g_M_.cast<T>());
    const Vector3T<T> c = Vector3T<T>(g_C_meas_.cast<T>()).cross(g_C_pred);
    Eigen::Map<Eigen::Matrix<T, 2, 1>> residuals_map(residuals);
    residuals_map = T(inv_sigma_) * (B_.transpose().cast<T>() * c);
    return true;
  }

  static std::unique_ptr<ceres::CostFunction> Create(
      const Eigen::Vector3d& g_C_meas,
      double sigma_rad,
      const Eigen::Vector3d& g_M = -Eigen::Vector3d::UnitZ()) {
    using Cost = ceres::AutoDiffCostFunction<GravityDirectionFactor, kNumResiduals, kPoseSize>;
    return std::make_unique<Cost>(new GravityDirectionFactor(g_C_meas, sigma_rad, g_M));
  }

 private:
  Eigen::Vector3d g_C_meas_;
  Eigen::Vector3d g_M_;
  Eigen::Matrix<double, 3, 2> B_;
  double inv_sigma_;
};

}  // namespace mbfuse
