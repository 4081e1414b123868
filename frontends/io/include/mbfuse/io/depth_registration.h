// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"

namespace mbfuse {

/// A depth camera's distortion as librealsense models it for deprojection ("inverse
/// Brown-Conrady", the SR300's and the D400's depth stream): the coefficients [k1 k2 p1 p2 k3] take
/// a pixel's normalised coordinates straight to the undistorted ray, without iterating. All zero:
/// a pinhole.
struct InverseBrownConrady {
  std::array<double, 5> k{};

  bool IsPinhole() const;
  /// The ray through pixel (u, v) of `camera`, scaled so that z = 1.
  Eigen::Vector3d Ray(const PinholeCamera& camera, double u, double v) const;
};

/// Re-projects a depth image (metres, CV_32FC1, 0 = none) taken by `depth_camera` into
/// `color_camera`, given T_color_depth (p_color = T_color_depth * p_depth): each depth pixel is
/// lifted to 3D and moved into the colour camera; each square of four neighbours on one surface
/// (within 5 % in depth) is drawn there as two triangles, 1/z interpolated (exact on planes), the
/// nearest surface winning; what no triangle covers (depth edges) gets the nearest depth pixel that
/// lands on it. Colour pixels that receive nothing get 0 (holes stay holes). The depth pixels are
/// lifted through `depth_lift`; the cameras' own `distortion` fields are ignored (the colour camera
/// is taken as a pinhole).
cv::Mat RegisterDepth(const cv::Mat& depth_m,
                      const PinholeCamera& depth_camera,
                      const Pose3& T_color_depth,
                      const PinholeCamera& color_camera,
                      const InverseBrownConrady& depth_lift = {});

}  // namespace mbfuse
