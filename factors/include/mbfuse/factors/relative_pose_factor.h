// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>

#include <ceres/autodiff_cost_function.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// Relative pose measurement T_a_b between poses a and b (e.g. visual odometry between frames).
///   T_a_b_pred = T_M_a^-1 * T_M_b
///   e = T_a_b_pred [-] T_a_b_meas = [ t_pred - t_meas ; Log(q_meas^-1 * q_pred) ]
///   r = S * e      (6x1; [m m m rad rad rad]; S^T S = Sigma^-1)
/// Sigma is over the Pose3Manifold tangent of T_a_b itself: translation noise in frame a, rotation
/// noise in frame b (docs/conventions.md's one convention, applied to the relative pose).
/// Blocks: T_M_a, T_M_b, each Pose3 [tx ty tz qx qy qz qw] on Pose3Manifold.
class RelativePoseFactor {
 public:
  static constexpr int kNumResiduals = 6;

  RelativePoseFactor(const Pose3& T_a_b_meas, const Matrix6d& S) : T_a_b_meas_(T_a_b_meas), S_(S) {}

  template <typename T>
  bool operator()(const T* T_M_a, const T* T_M_b, T* residuals) const {
    const Pose3T<T> T_a_b = Pose3T<T>::Map(T_M_a).Inverse() * Pose3T<T>::Map(T_M_b);
    Eigen::Map<Vector6T<T>> residuals_map(residuals);
    residuals_map = S_.cast<T>() * PoseMinus<T>(T_a_b, T_a_b_meas_.Cast<T>());
    return true;
  }

  static std::unique_ptr<ceres::CostFunction> Create(const Pose3& T_a_b_meas, const Matrix6d& S) {
    using Cost =
        ceres::AutoDiffCostFunction<RelativePoseFactor, kNumResiduals, kPoseSize, kPoseSize>;
    return std::make_unique<Cost>(new RelativePoseFactor(T_a_b_meas, S));
  }

 private:
  Pose3 T_a_b_meas_;
  Matrix6d S_;
};

}  // namespace mbfuse
