// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>

#include <ceres/autodiff_cost_function.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// Absolute pose measured at a time between two states a and b (a late measurement whose stamp
/// falls between odometry stamps). The pose at that time is the geodesic interpolation
///   T(alpha) = T_M_a [+] alpha * (T_M_b [-] T_M_a),   alpha = (t - t_a) / (t_b - t_a) in [0, 1]
///   e = T(alpha) [-] T_meas,   r = S * e   (6x1; [m m m rad rad rad]; S^T S = Sigma^-1)
/// Blocks: T_M_a, T_M_b, each Pose3 [tx ty tz qx qy qz qw] on Pose3Manifold.
class InterpolatedAbsolutePoseFactor {
 public:
  static constexpr int kNumResiduals = 6;

  InterpolatedAbsolutePoseFactor(const Pose3& T_meas, const Matrix6d& S, double alpha)
      : T_meas_(T_meas), S_(S), alpha_(alpha) {}

  template <typename T>
  bool operator()(const T* T_M_a, const T* T_M_b, T* residuals) const {
    const Pose3T<T> interpolated =
        PoseInterpolate<T>(Pose3T<T>::Map(T_M_a), Pose3T<T>::Map(T_M_b), T(alpha_));
    Eigen::Map<Vector6T<T>> residuals_map(residuals);
    residuals_map = S_.cast<T>() * PoseMinus<T>(interpolated, T_meas_.Cast<T>());
    return true;
  }

  static std::unique_ptr<ceres::CostFunction> Create(const Pose3& T_meas,
                                                     const Matrix6d& S,
                                                     double alpha) {
    using Cost = ceres::
        AutoDiffCostFunction<InterpolatedAbsolutePoseFactor, kNumResiduals, kPoseSize, kPoseSize>;
    return std::make_unique<Cost>(new InterpolatedAbsolutePoseFactor(T_meas, S, alpha));
  }

 private:
  Pose3 T_meas_;
  Matrix6d S_;
  double alpha_;
};

}  // namespace mbfuse
