// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/mapping/point_map.h"

#include <cmath>
#include <stdexcept>

namespace mbfuse {
namespace {

// 21 bits per axis (+-1048576 voxels: +-21 km at 2 cm) packed into one key.
uint64_t VoxelKey(const Eigen::Vector3d& p, double voxel) {
  auto axis = [&](double x) {
    return static_cast<uint64_t>(static_cast<int64_t>(std::floor(x / voxel)) + (1 << 20)) &
           0x1FFFFF;
  };
  return axis(p.x()) | (axis(p.y()) << 21) | (axis(p.z()) << 42);
}

}  // namespace

PointMap::PointMap(const PointMapOptions& options) : options_(options) {
  if (!(options.voxel_m > 0.0) || options.pixel_step < 1) {
    throw std::invalid_argument("PointMap: voxel_m must be positive and pixel_step >= 1");
  }
}

void PointMap::Integrate(const RgbdFrame& frame, const Pose3& T_M_C) {
  if (frame.depth_m.type() != CV_32FC1 || frame.bgr.type() != CV_8UC3 ||
      frame.depth_m.size() != frame.bgr.size()) {
    throw std::invalid_argument(
        "PointMap::Integrate: needs CV_32FC1 depth registered to CV_8UC3 colour");
  }
  const Eigen::Matrix3d R = T_M_C.rotation().toRotationMatrix();
  const Eigen::Vector3d& t = T_M_C.translation();
  for (int v = 0; v < frame.depth_m.rows; v += options_.pixel_step) {
    const float* depth = frame.depth_m.ptr<float>(v);
    const cv::Vec3b* color = frame.bgr.ptr<cv::Vec3b>(v);
    for (int u = 0; u < frame.depth_m.cols; u += options_.pixel_step) {
      const double z = depth[u];
      if (!(z > 0.0 && z <= options_.max_depth_m))
        continue;
      const Eigen::Vector3d p = R * (z * frame.camera.Ray(u, v)) + t;
      const uint64_t key = VoxelKey(p, options_.voxel_m);
      auto it = voxels_.find(key);
      if (it == voxels_.end()) {
        if (voxels_.size() >= options_.max_voxels) {
          ++dropped_;
          continue;
        }
        it = voxels_.emplace(key, Voxel{}).first;
      }
      it->second.sum += p;
      it->second.color_sum += Eigen::Vector3d(color[u][2], color[u][1], color[u][0]);  // RGB.
      ++it->second.count;
    }
  }
  ++frames_;
}

PointCloud PointMap::Cloud() const {
  PointCloud cloud;
  cloud.points.reserve(voxels_.size());
  cloud.colors.reserve(voxels_.size());
  for (const auto& [key, voxel] : voxels_) {
    cloud.points.push_back(voxel.sum / voxel.count);
    const Eigen::Vector3d c = voxel.color_sum / voxel.count;
    cloud.colors.push_back({static_cast<uint8_t>(std::lround(c.x())),
                            static_cast<uint8_t>(std::lround(c.y())),
                            static_cast<uint8_t>(std::lround(c.z()))});
  }
  return cloud;
}

MapFrameSelector::MapFrameSelector(const MapFrameOptions& options) : options_(options) {
  if (options.every < 1 || options.keyframe_distance_m < 0.0 || options.keyframe_angle_deg < 0.0)
    throw std::invalid_argument("MapFrameSelector: every must be >= 1 and limits >= 0");
}

bool MapFrameSelector::Select(int index, const Pose3& T_M_C) {
  if (options_.keyframe_distance_m <= 0.0 && options_.keyframe_angle_deg <= 0.0)
    return index % options_.every == 0;
  if (last_) {
    const double moved = (T_M_C.translation() - last_->translation()).norm();
    const double turned_deg = T_M_C.rotation().angularDistance(last_->rotation()) * 180.0 / M_PI;
    const bool far = options_.keyframe_distance_m > 0.0 && moved >= options_.keyframe_distance_m;
    const bool turned =
        options_.keyframe_angle_deg > 0.0 && turned_deg >= options_.keyframe_angle_deg;
    if (!far && !turned)
      return false;
  }
  last_ = T_M_C;
  return true;
}

}  // namespace mbfuse
