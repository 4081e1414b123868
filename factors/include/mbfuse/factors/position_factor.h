// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>

#include <ceres/autodiff_cost_function.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// Position of a point rigidly attached to the camera (a GPS antenna, a total-station prism),
/// measured in the model frame: 3-DoF, GPS-like.
///   e = t + R * p_C - p_M_meas      (p_C: lever arm in the camera frame, metres)
///   r = S * e      (3x1; metres; S^T S = Sigma^-1, Sigma 3x3 in M)
/// Blocks: T_M_C, Pose3 [tx ty tz qx qy qz qw] on Pose3Manifold.
class PositionFactor {
 public:
  static constexpr int kNumResiduals = 3;

  PositionFactor(const Eigen::Vector3d& p_M_meas,
                 const Eigen::Matrix3d& S,
                 const Eigen::Vector3d& p_C = Eigen::Vector3d::Zero())
      : p_M_meas_(p_M_meas), S_(S), p_C_(p_C) {}

  template <typename T>
  bool operator()(const T* T_M_C, T* residuals) const {
    const Vector3T<T> p_M = Pose3T<T>::Map(T_M_C) * Vector3T<T>(p_C_.cast<T>());
    Eigen::Map<Vector3T<T>> residuals_map(residuals);
    residuals_map = S_.cast<T>() * (p_M - p_M_meas_.cast<T>());
    return true;
  }

  static std::unique_ptr<ceres::CostFunction> Create(
      const Eigen::Vector3d& p_M_meas,
      const Eigen::Matrix3d& S,
      const Eigen::Vector3d& p_C = Eigen::Vector3d::Zero()) {
    using Cost = ceres::AutoDiffCostFunction<PositionFactor, kNumResiduals, kPoseSize>;
    return std::make_unique<Cost>(new PositionFactor(p_M_meas, S, p_C));
  }

 private:
  Eigen::Vector3d p_M_meas_;
  Eigen::Matrix3d S_;
  Eigen::Vector3d p_C_;
};

}  // namespace mbfuse
