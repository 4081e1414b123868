// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

namespace mbfuse {

/// A pinhole camera in the optical convention (x right, y down, z forward). Pixel (u, v) = (column,
/// row) has its centre at integer coordinates, as in OpenCV and ViSP. The depth image is registered
/// to this camera (one depth per colour pixel).
struct PinholeCamera {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
  /// Brown-Conrady coefficients in OpenCV's order [k1 k2 p1 p2 k3]; zero for synthetic sequences.
  std::array<double, 5> distortion{};
  /// Raw depth units per metre in the sequence's 16-bit depth images (TUM: 5000, OpenNI: 1000).
  double depth_scale = 5000.0;

  /// Projects a point in the camera frame (no distortion). Meaningless for z <= 0.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_C) const {
    return {fx * p_C.x() / p_C.z() + cx, fy * p_C.y() / p_C.z() + cy};
  }
  /// The ray through pixel (u, v), scaled so that z = 1: a point at depth z is z * Ray(u, v).
  Eigen::Vector3d Ray(double u, double v) const { return {(u - cx) / fx, (v - cy) / fy, 1.0}; }
  bool Contains(const Eigen::Vector2d& uv) const {
    return uv.x() >= -0.5 && uv.y() >= -0.5 && uv.x() < width - 0.5 && uv.y() < height - 0.5;
  }
  bool HasDistortion() const;
  /// Horizontal and vertical field of view, radians.
  double HorizontalFov() const;
  double VerticalFov() const;
};

/// Kinect v1 / Xtion-like intrinsics at 640x480 (the ROS default 525 px focal length).
PinholeCamera KinectCamera();

/// Throws std::invalid_argument naming what is wrong if the camera is unusable (non-positive size
/// or focal length, non-finite values, non-positive depth scale).
void ValidateCamera(const PinholeCamera& camera, const std::string& where);

/// Reads and writes `camera.yaml` (OpenCV FileStorage YAML): image_width, image_height, fx, fy, cx,
/// cy, distortion [k1 k2 p1 p2 k3], depth_scale. Reading throws std::runtime_error naming the file
/// and the missing or bad key.
PinholeCamera ReadCameraYaml(const std::string& path);
void WriteCameraYaml(const std::string& path, const PinholeCamera& camera);

}  // namespace mbfuse
