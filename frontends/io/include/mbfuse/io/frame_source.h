// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mbfuse/common/stamped_pose.h"
#include "mbfuse/geometry/pinhole_camera.h"

namespace mbfuse {

/// One RGB-D frame: colour (CV_8UC3, BGR as OpenCV stores it) and depth registered to it in metres
/// (CV_32FC1, 0 = no depth), with the camera that took it. The image type is OpenCV's because every
/// consumer (odometry, model tracker, mapper) works on it; ViSP and OpenNI types stay hidden.
struct RgbdFrame {
  int64_t t_ns = 0;
  int index = 0;  ///< Position in the source, from 0.
  cv::Mat bgr;
  cv::Mat depth_m;
  PinholeCamera camera;
};

enum class FrameStatus {
  kFrame,    ///< `frame` holds the next frame.
  kSkipped,  ///< This frame could not be read (missing or corrupt file); `message` says why.
  kEnd,      ///< No more frames.
};

struct FrameResult {
  FrameStatus status = FrameStatus::kEnd;
  RgbdFrame frame;
  std::string message;
};

/// A sequence of RGB-D frames: a recorded folder, a renderer or a live device. Opening a source
/// that cannot work (missing index files, garbled lines, no device) throws std::runtime_error with
/// one clear message; a single unreadable frame later is reported as kSkipped, and reading goes on.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual FrameResult Next() = 0;
  virtual const PinholeCamera& camera() const = 0;
  /// Number of frames if known in advance, else -1 (live devices).
  virtual int size() const { return -1; }
  /// Ground-truth camera poses T_M_C when the source has them (else empty).
  virtual std::vector<StampedPose> groundtruth() const { return {}; }
  virtual std::string description() const = 0;
};

/// Depth image in raw sensor units (CV_16UC1) to metres (CV_32FC1); 0 stays 0 (no depth).
cv::Mat DepthToMetres(const cv::Mat& raw, double units_per_metre);
/// Metres to 16-bit units, rounded; 0, NaN and negative become 0, values beyond 65535 units too.
cv::Mat DepthToUnits(const cv::Mat& depth_m, double units_per_metre);

}  // namespace mbfuse
