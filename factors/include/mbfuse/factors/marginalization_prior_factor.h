// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include <ceres/dynamic_autodiff_cost_function.h>

#include "mbfuse/factors/imu_preintegration.h"
#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// Dense Gaussian prior over n poses and m motion blocks, the result of marginalising states out
/// of a window.
///   d_i = x_i [-] xbar_i  (Pose3Manifold minus, exact at any x, not only at xbar)
///   e_j = m_j - mbar_j    (motion blocks are Euclidean)
///   r = S * [d_1; ...; d_n; e_1; ...; e_m] + b   (k x 1 whitened; k = rank, k <= 6n + 9m)
/// with S^T S = H_marg and S^T b = g_marg at the linearisation point xbar, which is stored by value
/// and never moves. The prior's Jacobian is the exact derivative of x [-] xbar at the current x, so
/// the information H_marg stays expressed at xbar while the states move. This is NOT
/// first-estimate Jacobians (FEJ): FEJ would also evaluate the window's other factors on these
/// states at xbar, which this estimator does not do; their Jacobians follow the current estimate.
/// Blocks: x_1 ... x_n, each Pose3 [tx ty tz qx qy qz qw] on Pose3Manifold, then m_1 ... m_m
/// (kMotionSize each).
class MarginalizationPriorFactor {
 public:
  MarginalizationPriorFactor(std::vector<Pose3> linearization_points,
                             std::vector<Vector9d> motion_linearization_points,
                             Eigen::MatrixXd S,
                             Eigen::VectorXd b)
      : xbar_(std::move(linearization_points)),
        mbar_(std::move(motion_linearization_points)),
        S_(std::move(S)),
        b_(std::move(b)) {}

  template <typename T>
  bool operator()(T const* const* blocks, T* residuals) const {
    const int n = static_cast<int>(xbar_.size());
    const int m = static_cast<int>(mbar_.size());
    Eigen::Matrix<T, Eigen::Dynamic, 1> d(kPoseTangentSize * n + kMotionSize * m);
    for (int i = 0; i < n; ++i) {
      d.template segment<kPoseTangentSize>(kPoseTangentSize * i) =
          PoseMinus<T>(Pose3T<T>::Map(blocks[i]), xbar_[i].Cast<T>());
    }
    for (int j = 0; j < m; ++j) {
      d.template segment<kMotionSize>(kPoseTangentSize * n + kMotionSize * j) =
          Eigen::Map<const Eigen::Matrix<T, kMotionSize, 1>>(blocks[n + j]) - mbar_[j].cast<T>();
    }
    Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 1>>(residuals, S_.rows()) =
        S_.cast<T>() * d + b_.cast<T>();
    return true;
  }

  /// @param linearization_points xbar, one per pose block; @param motion_linearization_points
  /// mbar, one per motion block (none without an IMU).
  /// @param S k x (6n + 9m) square-root information; @param b k residual offset.
  static std::unique_ptr<ceres::CostFunction> Create(
      std::vector<Pose3> linearization_points,
      Eigen::MatrixXd S,
      Eigen::VectorXd b,
      std::vector<Vector9d> motion_linearization_points = {}) {
    constexpr int kStride = 4;
    const int n = static_cast<int>(linearization_points.size());
    const int m = static_cast<int>(motion_linearization_points.size());
    const int k = static_cast<int>(S.rows());
    auto cost =
        std::make_unique<ceres::DynamicAutoDiffCostFunction<MarginalizationPriorFactor, kStride>>(
            new MarginalizationPriorFactor(std::move(linearization_points),
                                           std::move(motion_linearization_points),
                                           std::move(S),
                                           std::move(b)));
    for (int i = 0; i < n; ++i) {
      cost->AddParameterBlock(kPoseSize);
    }
    for (int j = 0; j < m; ++j) {
      cost->AddParameterBlock(kMotionSize);
    }
    cost->SetNumResiduals(k);
    return cost;
  }

 private:
  std::vector<Pose3> xbar_;
  std::vector<Vector9d> mbar_;
  Eigen::MatrixXd S_;
  Eigen::VectorXd b_;
};

}  // namespace mbfuse
