// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>

#include <ceres/autodiff_cost_function.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// Absolute pose measurement of one pose (e.g. the model-based tracker's T_M_C).
///   e = T_M_C [-] T_M_C_meas = [ t - t_meas ; Log(q_meas^-1 * q) ]
///   r = S * e      (6x1; [m m m rad rad rad]; S^T S = Sigma^-1, Sigma over the Pose3Manifold
///   tangent)
/// Blocks: T_M_C, Pose3 [tx ty tz qx qy qz qw] on Pose3Manifold.
class AbsolutePoseFactor {
 public:
  static constexpr int kNumResiduals = 6;

  AbsolutePoseFactor(const Pose3& T_meas, const Matrix6d& S) : T_meas_(T_meas), S_(S) {}

  template <typename T>
  bool operator()(const T* T_M_C, T* residuals) const {
    const Vector6T<T> e = PoseMinus<T>(Pose3T<T>::Map(T_M_C), T_meas_.Cast<T>());
    Eigen::Map<Vector6T<T>> residuals_map(residuals);
    residuals_map = S_.cast<T>() * e;
    return true;
  }

  static std::unique_ptr<ceres::CostFunction> Create(const Pose3& T_meas, const Matrix6d& S) {
    using Cost = ceres::AutoDiffCostFunction<AbsolutePoseFactor, kNumResiduals, kPoseSize>;
    return std::make_unique<Cost>(new AbsolutePoseFactor(T_meas, S));
  }

 private:
  Pose3 T_meas_;
  Matrix6d S_;
};

}  // namespace mbfuse
