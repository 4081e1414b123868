// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <optional>
#include <unordered_map>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/triangle_mesh.h"
#include "mbfuse/io/frame_source.h"

namespace mbfuse {

struct PointMapOptions {
  double voxel_m = 0.02;          ///< Points are averaged per voxel of this size.
  double max_depth_m = 4.0;       ///< Farther depth is too noisy to map (sigma ~2 cm at 4 m).
  int pixel_step = 2;             ///< Every n-th pixel in both directions.
  size_t max_voxels = 4'000'000;  ///< Memory bound (~100 MB): new voxels beyond it are dropped.
};

/// A coloured point cloud in the model frame built from depth frames at estimated poses,
/// voxel-averaged with bounded memory.
class PointMap {
 public:
  explicit PointMap(const PointMapOptions& options = {});

  /// Adds the frame's depth pixels, lifted with its camera and moved by T_M_C.
  void Integrate(const RgbdFrame& frame, const Pose3& T_M_C);
  /// One point per voxel: the mean position and colour of what fell in it.
  PointCloud Cloud() const;
  size_t voxels() const { return voxels_.size(); }
  size_t dropped() const { return dropped_; }
  int frames() const { return frames_; }

 private:
  struct Voxel {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Vector3d color_sum = Eigen::Vector3d::Zero();
    int count = 0;
  };
  PointMapOptions options_;
  std::unordered_map<uint64_t, Voxel> voxels_;
  size_t dropped_ = 0;
  int frames_ = 0;
};

/// Which frames go into the map. Every n-th frame spends most of its work on frames that see what
/// the last one saw when the camera stands or moves slowly; keyframes (the camera moved or turned
/// this much since the last mapped frame) spread it by viewpoint instead.
struct MapFrameOptions {
  int every = 5;                     ///< With keyframe limits of 0: every n-th frame index.
  double keyframe_distance_m = 0.0;  ///< > 0 (or the angle > 0): keyframes instead.
  double keyframe_angle_deg = 0.0;
};

class MapFrameSelector {
 public:
  /// Throws std::invalid_argument for every < 1 or negative limits.
  explicit MapFrameSelector(const MapFrameOptions& options);
  /// Whether frame `index` at T_M_C goes into the map (the first frame always does, by keyframes).
  bool Select(int index, const Pose3& T_M_C);

 private:
  MapFrameOptions options_;
  std::optional<Pose3> last_;
};

}  // namespace mbfuse
