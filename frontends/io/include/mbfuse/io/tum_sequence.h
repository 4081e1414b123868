// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mbfuse/common/stamp_association.h"  // AssociateStamps.
#include "mbfuse/common/tum_trajectory.h"     // FormatSeconds, ParseSecondsToNs.
#include "mbfuse/io/frame_source.h"

namespace mbfuse {

/// One line of a TUM `rgb.txt` / `depth.txt`: "timestamp filename".
struct TumIndexEntry {
  int64_t t_ns = 0;
  std::string file;  ///< Relative to the sequence folder.
  int line = 0;      ///< Line number in the index file, for messages.
};

/// Reads a TUM index file. '#' and blank lines are skipped. Throws std::runtime_error naming the
/// file and line for a missing file or a line that is not "timestamp filename".
std::vector<TumIndexEntry> ReadTumIndex(const std::string& path);

/// Intrinsics when a folder has no camera.yaml: TUM's published calibration when the folder name
/// says freiburg1/2/3 (or fr1/fr2/fr3), else the Kinect default. `how` says which was used.
PinholeCamera GuessTumCamera(const std::string& folder, std::string* how);

struct TumSequenceOptions {
  double max_difference_s = 0.02;  ///< associate.py's default.
  /// Overrides camera.yaml (or the guess when there is none).
  std::optional<PinholeCamera> camera;
};

/// A TUM RGB-D folder (rgb/ depth/ rgb.txt depth.txt [groundtruth.txt] [camera.yaml]), read as is.
/// Real TUM sequences load unchanged. Ground truth, when present, is returned whole (TUM's runs at
/// 100 Hz, not at frame stamps).
class TumSequence final : public FrameSource {
 public:
  explicit TumSequence(const std::string& folder, const TumSequenceOptions& options = {});

  FrameResult Next() override;
  const PinholeCamera& camera() const override { return camera_; }
  int size() const override { return static_cast<int>(pairs_.size()); }
  std::vector<StampedPose> groundtruth() const override { return groundtruth_; }
  std::string description() const override { return description_; }

  /// Stamp of frame i (the colour image's).
  int64_t stamp_ns(int i) const { return rgb_[pairs_[i].first].t_ns; }

 private:
  std::string folder_;
  PinholeCamera camera_;
  std::vector<TumIndexEntry> rgb_;
  std::vector<TumIndexEntry> depth_;
  std::vector<std::pair<size_t, size_t>> pairs_;
  std::vector<StampedPose> groundtruth_;
  std::string description_;
  size_t next_ = 0;
};

/// Writes a TUM RGB-D folder: PNG colour, 16-bit PNG depth (camera.depth_scale units per metre),
/// rgb.txt, depth.txt, camera.yaml, and groundtruth.txt when poses are given. Image names are the
/// stamps with 6 decimals, like TUM's; stamps must be whole microseconds and increasing.
class TumSequenceWriter {
 public:
  TumSequenceWriter(const std::string& folder, const PinholeCamera& camera);
  void Write(int64_t t_ns, const cv::Mat& bgr, const cv::Mat& depth_m);
  void WriteGroundTruth(const std::vector<StampedPose>& poses) const;
  const std::string& folder() const { return folder_; }

 private:
  std::string folder_;
  PinholeCamera camera_;
  std::ofstream rgb_index_;
  std::ofstream depth_index_;
  int64_t last_t_ns_ = -1;
};

}  // namespace mbfuse
