// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cmath>
#include <memory>

#include <ceres/autodiff_cost_function.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// The axes that define a heading (see YawFactor).
struct YawAxes {
  /// Up direction of the model frame.
  Eigen::Vector3d up_M = Eigen::Vector3d::UnitZ();
  /// Direction of zero yaw, orthogonal to up_M (yaw grows counter-clockwise about up_M).
  Eigen::Vector3d reference_M = Eigen::Vector3d::UnitX();
  /// Camera axis whose heading is measured (the optical axis by default).
  Eigen::Vector3d forward_C = Eigen::Vector3d::UnitZ();
};

/// Heading (yaw) of a camera axis about the model's vertical (a compass or an AHRS heading): 1-DoF.
///   f_M = R_M_C * f_C,  a = f_M . x_ref,  b = f_M . (up x x_ref),  yaw_pred = atan2(b, a)
///   e = wrap(yaw_pred - yaw_meas) = atan2(b cos(y) - a sin(y), a cos(y) + b sin(y))
///   r = e / sigma_rad        (1x1, radians)
/// Undefined when f_M is vertical; Evaluate then returns false (Ceres rejects the step).
/// Blocks: T_M_C, Pose3 [tx ty tz qx qy qz qw] on Pose3Manifold.
class YawFactor {
 public:
  static constexpr int kNumResiduals = 1;

  using Axes = YawAxes;

  YawFactor(double yaw_meas_rad, double sigma_rad, const Axes& axes)
      : cos_yaw_(std::cos(yaw_meas_rad)),
        sin_yaw_(std::sin(yaw_meas_rad)),
        inv_sigma_(1.0 / sigma_rad),
        x_ref_(axes.reference_M.normalized()),
        y_ref_(axes.up_M.normalized().cross(axes.reference_M.normalized())),
        f_C_(axes.forward_C.normalized()) {}

  template <typename T>
  bool operator()(const T* T_M_C, T* residuals) const {
    using std::atan2;
    const Vector3T<T> f_M = Pose3T<T>::Map(T_M_C).rotation() * Vector3T<T>(f_C_.cast<T>());
    const T a = f_M.dot(x_ref_.cast<T>());
    const T b = f_M.dot(y_ref_.cast<T>());
    if (a * a + b * b < T(1e-12)) {
      return false;  // Looking straight up or down: heading undefined.
    }
    residuals[0] = T(inv_sigma_) * atan2(b * cos_yaw_ - a * sin_yaw_, a * cos_yaw_ + b * sin_yaw_);
    return true;
  }

  static std::unique_ptr<ceres::CostFunction> Create(double yaw_meas_rad,
                                                     double sigma_rad,
                                                     const YawAxes& axes = YawAxes()) {
    using Cost = ceres::AutoDiffCostFunction<YawFactor, kNumResiduals, kPoseSize>;
    return std::make_unique<Cost>(new YawFactor(yaw_meas_rad, sigma_rad, axes));
  }

 private:
  double cos_yaw_;
  double sin_yaw_;
  double inv_sigma_;
  Eigen::Vector3d x_ref_;
  Eigen::Vector3d y_ref_;
  Eigen::Vector3d f_C_;
};

}  // namespace mbfuse
