// SPDX-License-Identifier: BSD-3-Clause
// Relative motion from matched RGB-D features: RANSAC on 3D-3D pairs, then a Ceres refinement of
// reprojection and depth errors whose information matrix gives the covariance.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/odometry/rgbd_odometry.h"

namespace mbfuse::internal {

/// One match: a feature of the reference frame (pixel, measured depth) and the 3D point of the
/// same feature in the current frame (camera coordinates).
struct FeatureMatch {
  Eigen::Vector2d uv_ref;
  double z_ref = 0.0;
  Eigen::Vector3d p_ref;  ///< The reference feature lifted to 3D.
  Eigen::Vector3d p_cur;
};

struct MotionEstimate {
  bool ok = false;
  std::string failure;
  Pose3 T_ref_cur;      ///< p_ref = T_ref_cur * p_cur.
  Matrix6d covariance;  ///< Pose3Manifold tangent of T_ref_cur (docs/conventions.md).
  int inliers = 0;
};

MotionEstimate EstimateMotion(const std::vector<FeatureMatch>& matches,
                              const PinholeCamera& camera,
                              const OdometryOptions& options,
                              uint64_t seed);

/// Rigid transform (no scale) that maps src onto dst in least squares (Kabsch / Umeyama).
Pose3 AlignPoints(const std::vector<Eigen::Vector3d>& src, const std::vector<Eigen::Vector3d>& dst);

}  // namespace mbfuse::internal
