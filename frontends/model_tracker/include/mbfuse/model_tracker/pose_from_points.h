// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <vector>

#include <Eigen/Core>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"

namespace mbfuse {

/// The camera pose T_M_C whose projection puts each model point points_M[i] on pixels[i] (u, v), as
/// when a user clicks the corners of a door or the points of a ViSP .init file. Any 4 or more
/// points work, coplanar or not: SQPnP finds the global least-squares minimum, Levenberg-Marquardt
/// polishes it. Throws std::invalid_argument, saying why, for fewer than 4 points, lists of
/// different lengths, non-finite values or points that do not span a plane (collinear or
/// repeated); std::runtime_error when no pose fits: a root-mean-square reprojection error above
/// `max_rms_px`, or a point behind the camera.
Pose3 PoseFromPoints(const PinholeCamera& camera,
                     const std::vector<Eigen::Vector3d>& points_M,
                     const std::vector<Eigen::Vector2d>& pixels,
                     double max_rms_px = 5.0);

}  // namespace mbfuse
