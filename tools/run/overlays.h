// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/videoio.hpp>

#include "mbfuse/estimator/fuser.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/pipeline/pipeline.h"

namespace mbfuse {

/// mbfuse_run's overlays: the model drawn at each frame's estimate, coloured by what held it
/// (green: the tracker, cyan: depth against the model, orange: odometry, magenta: the motion
/// prior), with the mode, the tracker's status and where the localisation stands. Every
/// `every`-th frame goes to <out>/overlays/NNNNNN.png, and every frame to `video` (MJPG) if one
/// is named.
class OverlayWriter {
 public:
  OverlayWriter(
      std::string out, int every, std::string video, const PolygonModel& model, FusionMode mode);

  void Add(const RgbdFrame& frame, const PipelineFrame& f);

  /// Each PNG written, by stamp, relative to <out>/viewer (for the viewer's slider).
  const std::vector<std::pair<int64_t, std::string>>& written() const { return written_; }

 private:
  cv::Mat Draw(const RgbdFrame& frame, const PipelineFrame& f) const;

  std::string out_;
  int every_;
  std::string video_;
  const PolygonModel& model_;
  FusionMode mode_;
  int index_ = 0;
  cv::VideoWriter writer_;
  std::vector<std::pair<int64_t, std::string>> written_;
};

}  // namespace mbfuse
