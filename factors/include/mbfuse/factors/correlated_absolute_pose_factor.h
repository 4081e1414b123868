// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cmath>
#include <memory>
#include <stdexcept>

#include <ceres/autodiff_cost_function.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// An absolute pose measurement whose error is correlated with the previous one's: errors of a
/// first-order Gauss-Markov process, e_now = rho e_prev + w with w ~ N(0, (1 - rho^2) Sigma), so
/// that each error alone is N(0, Sigma). With e_j = T_j [-] T_j_meas (AbsolutePoseFactor's error),
///   r = S_w * (e_now - rho * e_prev),   S_w^T S_w = ((1 - rho^2) Sigma)^-1
/// Fused after the previous measurement's own factor, the pair's likelihood is exactly the
/// process's p(e_prev) p(e_now | e_prev): a run of correlated poses counts for what it holds, not
/// for as many independent ones (a tracker that starts each frame from the last estimate makes
/// similar errors on similar views). rho = 0 is AbsolutePoseFactor on the newer pose.
/// Blocks: T_prev, T_now, Pose3 [tx ty tz qx qy qz qw] on Pose3Manifold.
class CorrelatedAbsolutePoseFactor {
 public:
  static constexpr int kNumResiduals = 6;

  CorrelatedAbsolutePoseFactor(const Pose3& T_prev_meas,
                               const Pose3& T_now_meas,
                               double rho,
                               const Matrix6d& S_w)
      : T_prev_meas_(T_prev_meas), T_now_meas_(T_now_meas), rho_(rho), S_w_(S_w) {}

  template <typename T>
  bool operator()(const T* T_prev, const T* T_now, T* residuals) const {
    const Vector6T<T> e_prev = PoseMinus<T>(Pose3T<T>::Map(T_prev), T_prev_meas_.Cast<T>());
    const Vector6T<T> e_now = PoseMinus<T>(Pose3T<T>::Map(T_now), T_now_meas_.Cast<T>());
    Eigen::Map<Vector6T<T>> residuals_map(residuals);
    residuals_map = S_w_.cast<T>() * (e_now - T(rho_) * e_prev);
    return true;
  }

  /// S_now: the newer measurement's own square-root information (S^T S = Sigma^-1); rho in
  /// [0, 1).
  static std::unique_ptr<ceres::CostFunction> Create(const Pose3& T_prev_meas,
                                                     const Pose3& T_now_meas,
                                                     double rho,
                                                     const Matrix6d& S_now);

 private:
  Pose3 T_prev_meas_;
  Pose3 T_now_meas_;
  double rho_;
  Matrix6d S_w_;
};

inline std::unique_ptr<ceres::CostFunction> CorrelatedAbsolutePoseFactor::Create(
    const Pose3& T_prev_meas, const Pose3& T_now_meas, double rho, const Matrix6d& S_now) {
  if (!(rho >= 0.0 && rho < 1.0))
    throw std::invalid_argument("CorrelatedAbsolutePoseFactor: rho must be in [0, 1)");
  using Cost = ceres::
      AutoDiffCostFunction<CorrelatedAbsolutePoseFactor, kNumResiduals, kPoseSize, kPoseSize>;
  return std::make_unique<Cost>(new CorrelatedAbsolutePoseFactor(
      T_prev_meas, T_now_meas, rho, S_now / std::sqrt(1.0 - rho * rho)));
}

}  // namespace mbfuse
