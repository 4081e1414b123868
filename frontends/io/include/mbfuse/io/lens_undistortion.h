// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/io/frame_source.h"

namespace mbfuse {

/// Takes a camera's lens distortion (Brown-Conrady, OpenCV's [k1 k2 p1 p2 k3]) out of its frames
/// once, where they are read, so that everything downstream (odometry, the model tracker, the
/// depth checks, the mapper) sees the pinhole camera it assumes: the same size, focal lengths and
/// principal point, no distortion. A pixel of the undistorted image takes the colour at its
/// distorted position (bilinear) and the depth of the nearest distorted pixel (depth is not
/// blended across edges; a 3D point keeps its depth z, only its pixel moves). Pixels whose ray
/// falls outside the recorded image are black with no depth.
class LensUndistortion {
 public:
  /// Throws std::invalid_argument (ValidateCamera's message) for an unusable camera.
  explicit LensUndistortion(const PinholeCamera& distorted);

  /// The camera of the undistorted frames: `distorted` with its distortion zeroed.
  const PinholeCamera& camera() const { return pinhole_; }
  /// Replaces the frame's colour and depth with their undistorted images and its camera with
  /// camera(). A frame of another size is left as it is and false returned.
  bool Apply(RgbdFrame* frame) const;

 private:
  PinholeCamera pinhole_;
  cv::Mat color_map_, color_map_fraction_;  // Fixed point, for bilinear colour.
  cv::Mat depth_map_;                       // Whole pixels, for the nearest depth.
};

/// A source whose frames come out undistorted (LensUndistortion); camera() has no distortion.
class UndistortedSource : public FrameSource {
 public:
  explicit UndistortedSource(std::unique_ptr<FrameSource> source);
  FrameResult Next() override;
  const PinholeCamera& camera() const override { return undistortion_.camera(); }
  int size() const override { return source_->size(); }
  std::vector<StampedPose> groundtruth() const override { return source_->groundtruth(); }
  std::string description() const override;

 private:
  std::unique_ptr<FrameSource> source_;
  LensUndistortion undistortion_;
};

/// `source` itself when its camera has no distortion, else an UndistortedSource over it.
std::unique_ptr<FrameSource> WithoutLensDistortion(std::unique_ptr<FrameSource> source);

}  // namespace mbfuse
