// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "mbfuse/depth_model/depth_check.h"
#include "mbfuse/geometry/pinhole_camera.h"

namespace mbfuse {

struct ScenePlaneOptions {
  int grid_step_px = 8;  ///< Depth pixels on a grid this coarse: 4,800 at 640 x 480.
  int ransac_iterations = 200;
  /// The floor's normal within this of the camera's "up" (-y): the camera is held roughly level.
  double max_floor_tilt_deg = 30.0;
  double min_camera_height_m = 0.3;
  double inlier_sigmas = 2.5;  ///< A point is on a plane within this many DepthNoiseModel sigmas.
  /// A wall needs this many grid points and this long a stretch: a door leaf or a box is not one.
  int min_wall_points = 60;
  double min_wall_extent_m = 0.6;
  int max_walls = 3;
  uint64_t seed = 1;  ///< RANSAC draws: the same depth gives the same planes.
  DepthNoiseModel noise;
};

/// A vertical plane seen in the depth image, in the camera frame.
struct WallPlane {
  Eigen::Vector3d normal_C;  ///< Horizontal (perpendicular to up_C), pointing at the camera.
  double distance_m = 0.0;   ///< From the camera: normal_C . x = -distance_m on the wall.
  int points = 0;
  /// The seen stretch: the ends of the inliers along the wall (camera frame, at camera height).
  Eigen::Vector3d first_C = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_C = Eigen::Vector3d::Zero();
};

/// What the depth image says about where the camera stands, before any model: the floor under it
/// (its height, roll and pitch) and the walls around it (its heading, up to which wall they are).
struct ScenePlanes {
  bool floor = false;
  Eigen::Vector3d up_C = Eigen::Vector3d(0, -1, 0);  ///< The floor's normal, towards the camera.
  double height_m = 0.0;                             ///< The camera above the floor.
  std::vector<WallPlane> walls;                      ///< Most points first.
  int points = 0;                                    ///< Grid points with a depth.
};

/// Finds the floor (the largest plane below the camera whose normal is near the camera's up) and up
/// to max_walls vertical planes in depth_m (CV_32FC1, metres, 0 = none). Throws
/// std::invalid_argument if depth_m is not CV_32FC1 of the camera's size.
ScenePlanes FindScenePlanes(const cv::Mat& depth_m,
                            const PinholeCamera& camera,
                            const ScenePlaneOptions& options);

}  // namespace mbfuse
