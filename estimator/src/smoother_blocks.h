// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// The smoother's parameter blocks as poses and vectors, for its source files.
#include <Eigen/Core>

#include "mbfuse/estimator/internal/linearization.h"
#include "mbfuse/factors/imu_preintegration.h"
#include "mbfuse/factors/pose3.h"

namespace mbfuse::smoother_blocks {

inline Pose3 PoseOf(const internal::PoseBlock& block) { return Pose3::Map(block.data()); }

inline internal::PoseBlock BlockOf(const Pose3& pose) {
  internal::PoseBlock block{};
  pose.Write(block.data());
  return block;
}

inline Vector9d VectorOf(const internal::MotionBlock& block) { return Vector9d(block.data()); }

inline internal::MotionBlock BlockOf(const Vector9d& motion) {
  internal::MotionBlock block{};
  Vector9d::Map(block.data()) = motion;
  return block;
}

// Square-root information of independent per-axis sigmas for [v; b_g; b_a].
inline Matrix9d MotionSqrtInformation(double sigma_v, double sigma_bg, double sigma_ba) {
  Vector9d inverse;
  inverse << Eigen::Vector3d::Constant(1.0 / sigma_v), Eigen::Vector3d::Constant(1.0 / sigma_bg),
      Eigen::Vector3d::Constant(1.0 / sigma_ba);
  return inverse.asDiagonal();
}

}  // namespace mbfuse::smoother_blocks
