// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>

#include <ceres/autodiff_cost_function.h>

#include "mbfuse/factors/imu_preintegration.h"

namespace mbfuse {

/// A Gaussian prior on a motion block [v; b_g; b_a] (kMotionSize): r = S (m - mean), S^T S the
/// prior's information. The smoother's first state gets one (the velocity and biases before any
/// reading). Block: motion (9).
class MotionStatePriorFactor {
 public:
  MotionStatePriorFactor(const Vector9d& mean, const Matrix9d& S) : mean_(mean), S_(S) {}

  template <typename T>
  bool operator()(const T* motion, T* residuals) const {
    const Eigen::Map<const Eigen::Matrix<T, kMotionSize, 1>> m(motion);
    Eigen::Map<Eigen::Matrix<T, kMotionSize, 1>> r(residuals);
    r = S_.cast<T>() * (m - mean_.cast<T>());
    return true;
  }

  static std::unique_ptr<ceres::CostFunction> Create(const Vector9d& mean, const Matrix9d& S) {
    using Cost = ceres::AutoDiffCostFunction<MotionStatePriorFactor, kMotionSize, kMotionSize>;
    return std::make_unique<Cost>(new MotionStatePriorFactor(mean, S));
  }

 private:
  Vector9d mean_;
  Matrix9d S_;
};

/// How much a motion block may change between two states that no IMU readings join (a gap in the
/// readings): r = S (m_j - m_i). Blocks: motion_i (9), motion_j (9).
class MotionStateChangeFactor {
 public:
  explicit MotionStateChangeFactor(const Matrix9d& S) : S_(S) {}

  template <typename T>
  bool operator()(const T* motion_i, const T* motion_j, T* residuals) const {
    const Eigen::Map<const Eigen::Matrix<T, kMotionSize, 1>> m_i(motion_i);
    const Eigen::Map<const Eigen::Matrix<T, kMotionSize, 1>> m_j(motion_j);
    Eigen::Map<Eigen::Matrix<T, kMotionSize, 1>> r(residuals);
    r = S_.cast<T>() * (m_j - m_i);
    return true;
  }

  static std::unique_ptr<ceres::CostFunction> Create(const Matrix9d& S) {
    using Cost =
        ceres::AutoDiffCostFunction<MotionStateChangeFactor, kMotionSize, kMotionSize, kMotionSize>;
    return std::make_unique<Cost>(new MotionStateChangeFactor(S));
  }

 private:
  Matrix9d S_;
};

}  // namespace mbfuse
