// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbfuse/common/stamped_pose.h"
#include "mbfuse/pipeline/pipeline.h"
#include "mbfuse/runner/consistency.h"

namespace mbfuse {

/// Ground truth is matched to estimates within 10 ms: exact for synthetic sequences, the nearest
/// mocap sample for real TUM ones.
constexpr int64_t kTruthMatchNs = 10'000'000;

inline StampedPose ToStamped(const PoseEstimate& e) { return {e.t_ns, e.T_M_C, e.covariance}; }

/// A frame's time by stage (report.json's per-frame `ms`): where a slow frame's time went.
nlohmann::json StageTimesMs(const PipelineFrame& f);

/// What a run did, for report.json (docs/executables.md lists its keys): frame results go in one
/// at a time, the report comes out at the end. A new per-frame number is a field of PipelineFrame
/// (pipeline.h) and a line of Row() or Add() here, nothing else (docs/architecture.md).
class ReportRecorder {
 public:
  /// `mode` decides which keys a row has (no odometry key where the mode uses none).
  explicit ReportRecorder(FusionMode mode) : mode_(mode) {}

  /// A frame the source could not give (a missing or corrupt image), with its reason.
  void Skipped(const std::string& reason);
  /// A processed frame. `frame_ms` is its whole time (read, process and what the caller did
  /// with it), `read_ms` the read's and `process_ms` Process()'s.
  void Add(const PipelineFrame& f, double read_ms, double process_ms, double frame_ms);

  int frames() const { return frames_; }
  /// The stamps of the frames with a valid tracker pose.
  std::vector<int64_t> tracker_valid_ns() const;

  /// The sections of report.json this recorder knows (everything but what the run itself says:
  /// the sequence, the init and the thread settings). `trajectory` and `online` are the run's
  /// best and online estimates, `truth` the sequence's ground truth (may be empty).
  nlohmann::json Report(const Pipeline& pipeline,
                        const std::vector<StampedPose>& trajectory,
                        const std::vector<StampedPose>& online,
                        const std::vector<StampedPose>& truth) const;
  /// Why no frame got a pose: the first failed initialisation, else the tracker's statuses.
  std::string WhyNoPose() const;

  /// One row of report.json's "per_frame": what the tracker said, the depth check's agreement,
  /// the depth alignment's rank and the fuser's verdict, and which measurement held the estimate.
  static nlohmann::json Row(const PipelineFrame& f, FusionMode mode);

 private:
  void AddTracking(const PipelineFrame& f);
  void AddLocalization(const PipelineFrame& f);
  nlohmann::json Metrics(const std::vector<StampedPose>& trajectory,
                         const std::vector<StampedPose>& online,
                         const std::vector<StampedPose>& truth) const;
  nlohmann::json Localization(const std::vector<StampedPose>& truth) const;
  nlohmann::json Consistency(const std::vector<StampedPose>& truth) const;

  FusionMode mode_;
  int frames_ = 0, skipped_ = 0, with_pose_ = 0;
  std::map<std::string, int> skip_reasons_;
  std::vector<double> odometry_ms_, tracker_ms_, fuser_ms_, frame_ms_, read_ms_, process_ms_;
  int odometry_ahead_ = 0;
  // The tracker: how often it ran and held, when it was lost and found again.
  int tracked_ = 0, valid_ = 0, lost_events_ = 0, reacquired_events_ = 0, closures_ = 0;
  bool was_valid_ = false, lost_ = false;
  std::map<std::string, int> track_statuses_;
  std::string first_init_failure_;
  // Gaps between poses.
  double longest_gap_s_ = 0.0;
  int64_t last_pose_t_ = -1, first_t_ = -1, last_t_ = -1;
  // The depth alignment and what held each frame.
  int aligned_ = 0, alignment_accepted_ = 0, alignment_gated_ = 0;
  std::map<std::string, int> alignment_ranks_, held_by_;
  std::vector<HeldEstimate> held_estimates_;  // For the NEES by what held each frame.
  // The tracker's valid poses: its false-valid count and its calibration in the pipeline.
  std::vector<TrackedPose> tracked_poses_;
  std::vector<DepthFix> depth_fixes_;  // The depth alignment's fixes: their calibration.
  // The localizer.
  std::map<std::string, int> localization_states_;
  std::vector<double> search_ms_;
  int max_hypotheses_ = 0, kidnaps_ = 0;
  std::optional<PoseEstimate> first_pose_;
  nlohmann::json recoveries_ = nlohmann::json::array();
  nlohmann::json per_frame_ = nlohmann::json::array();
};

}  // namespace mbfuse
