// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/io/depth_registration.h"

#include <cmath>
#include <stdexcept>

namespace mbfuse {

cv::Mat RegisterDepth(const cv::Mat& depth_m,
                      const PinholeCamera& depth_camera,
                      const Pose3& T_color_depth,
                      const PinholeCamera& color_camera) {
  if (depth_m.type() != CV_32FC1 || depth_m.cols != depth_camera.width ||
      depth_m.rows != depth_camera.height) {
    throw std::invalid_argument("RegisterDepth: depth must be CV_32FC1 of the depth camera's size");
  }
  cv::Mat registered = cv::Mat::zeros(color_camera.height, color_camera.width, CV_32FC1);
  const Eigen::Matrix3d R = T_color_depth.rotation().toRotationMatrix();
  const Eigen::Vector3d& t = T_color_depth.translation();
  for (int v = 0; v < depth_m.rows; ++v) {
    const float* row = depth_m.ptr<float>(v);
    for (int u = 0; u < depth_m.cols; ++u) {
      const double z = row[u];
      if (!(z > 0.0))
        continue;
      const Eigen::Vector3d p = R * (z * depth_camera.Ray(u, v)) + t;
      if (p.z() <= 0.0)
        continue;
      const Eigen::Vector2d uv = color_camera.Project(p);
      const long cu = std::lround(uv.x());
      const long cv_ = std::lround(uv.y());
      if (cu < 0 || cv_ < 0 || cu >= color_camera.width || cv_ >= color_camera.height)
        continue;
      float& target = registered.at<float>(static_cast<int>(cv_), static_cast<int>(cu));
      if (target == 0.0f || p.z() < target)
        target = static_cast<float>(p.z());
    }
  }
  return registered;
}

}  // namespace mbfuse
