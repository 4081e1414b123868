// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mbfuse/common/stamped_pose.h"
#include "mbfuse/io/frame_source.h"
#include "mbfuse/io/imu_file.h"
#include "mbfuse/pipeline/pipeline.h"

namespace mbfuse {

struct RunOptions {
  PipelineOptions pipeline;
  InitMode init = InitMode::kPoints;
  std::string model_path;  ///< Default: <sequence>/model/building.cao.
  int max_frames = 0;      ///< 0: all.
  /// Frames read and decoded ahead on a reader thread (io/read_ahead_source.h); 0 reads each one
  /// when it is processed. The results are the same either way.
  int read_ahead_frames = 2;
  /// Fuse the IMU beside the sequence (imu.txt and imu.yaml, docs/executables.md), if there: its
  /// calibration sets pipeline.fuser.imu. ekf, smoothing and batch use it (UsesImu).
  bool use_imu = true;
  /// Called after every processed frame (overlays, live displays).
  std::function<void(const RgbdFrame&, const PipelineFrame&)> on_frame;
  /// Called at once with a problem the user should hear of during the run (the first failed
  /// initialisation), not only in the report afterwards.
  std::function<void(const std::string&)> on_problem;
  /// Asked before every frame: true ends the run there, as the end of the sequence would, with
  /// everything up to that frame in the output and "interrupted": true in the report (Ctrl-C).
  std::function<bool()> stop_requested;
};

// The implicit noexcept move goes through nlohmann::json's noexcept move constructor, whose
// payload reset clang-tidy takes for a possible throw.
// NOLINTNEXTLINE(bugprone-exception-escape)
struct RunOutput {
  /// docs/executables.md's report.json keys (and more). A run in which no frame got a pose has a
  /// "failure" key saying why, and no error metrics; one that stop_requested ended has
  /// "interrupted": true.
  nlohmann::json report;
  std::vector<StampedPose> trajectory;    ///< Best estimates (what trajectory.txt holds).
  std::vector<StampedPose> online;        ///< The estimate each frame had when it was processed.
  std::vector<int64_t> tracker_valid_ns;  ///< Stamps of the frames with a valid tracker pose.
  std::vector<StampedPose> truth;         ///< The sequence's ground truth (empty if none).
};

/// Runs the pipeline over a sequence (any kind OpenSequence reads: a TUM folder such as
/// mbfuse_gen's output, ViSP's Castle-simu, an .oni recording, a live OpenNI2 device). Throws
/// std::runtime_error with one clear message when the sequence, its model or its initialisation
/// files are unusable (clicks that no pose fits included, before the first frame); single bad
/// frames are skipped and counted. `progress(done, total)` is called after every frame.
/// The fuser's IMU options with a Kalibr calibration's noise, T_cam_imu and time shift, enabled
/// (the rest of `options` kept): how mbfuse_run and the ROS node's ~imu0_calibration take one.
ImuOptions WithImuCalibration(ImuOptions options, const ImuCalibration& calibration);

RunOutput RunSequence(const std::string& folder,
                      const RunOptions& options,
                      const std::function<void(int, int)>& progress = {});

/// The wireframe a run of `folder` uses: options.model_path, else the sequence's own
/// (DefaultModelPath: <folder>/model/building.cao for a TUM folder).
std::string SequenceModelPath(const std::string& folder, const RunOptions& options);

/// Sets how `pipeline` starts from options.init, as a run does: the clicks beside `model`
/// (<model>.init + <model>.2d.txt, else door.init + door.2d.txt), <model>.0.pos, or the search;
/// checks the files it needs now, before the first frame, and says which in `described`. Returns
/// false for kGroundTruth: the caller sets the ground-truth pose at the first frame.
bool SetUpInitialization(const std::string& folder,
                         const std::string& model,
                         const RunOptions& options,
                         const FrameSource& sequence,
                         const std::vector<StampedPose>& truth,
                         Pipeline* pipeline,
                         std::string* described);

/// Parses a mode-independent init name: "points", "groundtruth", "auto".
InitMode ParseInitMode(const std::string& name);

}  // namespace mbfuse
