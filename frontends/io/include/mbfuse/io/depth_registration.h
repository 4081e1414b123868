// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <opencv2/core/mat.hpp>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"

namespace mbfuse {

/// Re-projects a depth image (metres, CV_32FC1, 0 = none) taken by `depth_camera` into
/// `color_camera`, given T_color_depth (p_color = T_color_depth * p_depth): each depth pixel is
/// lifted to 3D, moved and splatted to its nearest colour pixel, the nearest surface winning.
/// Colour pixels that receive nothing get 0. Distortion is ignored (both cameras must be pinhole).
cv::Mat RegisterDepth(const cv::Mat& depth_m,
                      const PinholeCamera& depth_camera,
                      const Pose3& T_color_depth,
                      const PinholeCamera& color_camera);

}  // namespace mbfuse
