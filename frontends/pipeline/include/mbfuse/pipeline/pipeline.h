// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mbfuse/depth_model/depth_alignment.h"
#include "mbfuse/estimator/fuser.h"
#include "mbfuse/localization/localizer.h"
#include "mbfuse/model_tracker/model_tracker.h"
#include "mbfuse/odometry/rgbd_odometry.h"
#include "mbfuse/pipeline/motion_prior.h"

namespace mbfuse {

/// How the tracker gets its first pose.
enum class InitMode {
  kPoints,       ///< From the sequence's model/door.init + door.2d.txt (what a user clicks).
  kGroundTruth,  ///< From the first ground-truth pose (benchmarks; reports say so).
  kPose,         ///< From PipelineOptions::init_pose.
  kAuto,         ///< Found from what the first frames show (localization/localizer.h).
};

/// When a run that has lost the model looks for itself again (on with InitMode::kAuto).
struct RelocalizationOptions {
  bool enabled = false;  ///< Also without kAuto.
  /// Search when the tracker has held no frame for this long...
  double after_lost_s = 1.0;
  /// ...or the fused position is this uncertain (largest sigma)...
  double max_position_sigma_m = 0.5;
  /// ...or, the tracker not holding, the depth aligned from the estimate has fitted the model
  /// too little (DepthAlignmentOptions::min_model_share) this many frames in a row: the camera is
  /// not where the estimate says (a kidnap into another room). 0: not this way.
  int after_misfit_frames = 5;
  /// The search looks within this many sigmas of the fused estimate, at least this far and this
  /// much off its heading, and doubles the region each time nothing fits.
  double region_sigmas = 3.0;
  double min_radius_m = 0.5;
  double min_yaw_tolerance_deg = 10.0;
  /// A recovered pose farther from the fused one than this chi-squared quantile (6 dof, both
  /// covariances) allows is a kidnap: the window restarts from it rather than bend.
  double kidnap_quantile = 0.999;
};

/// Where the run stands in the building, frame by frame.
enum class LocalizationStatus {
  kTracking,     ///< A pose, and no search running.
  kSearching,    ///< Looking for the pose; no candidate fits yet.
  kAmbiguous,    ///< Several poses fit (or one not long enough); still looking.
  kRelocalised,  ///< A search ended this frame with a pose (the first one, or a recovery).
  kNoPose,       ///< No pose and no search (e.g. clicked points that failed).
};
const char* ToString(LocalizationStatus status);

/// The model tracker's error correlation time in the pipeline [s] (docs/model_tracker.md).
inline constexpr double kTrackerErrorCorrelationTimeS = 0.19;

/// FuserOptions' defaults with the tracker's error correlation. The depth fixes' correlation
/// (FuserOptions::partial_correlation_time_s) stays 0: modelled, it cost accuracy on the
/// project's scenes (benchmarks/README.md, "Depth fixes fused as correlated").
inline FuserOptions FuserOptionsForTracker() {
  FuserOptions options;
  options.absolute_correlation_time_s = kTrackerErrorCorrelationTimeS;
  return options;
}

struct PipelineOptions {
  /// kModel is the tracker alone (docs/estimator.md lists the modes).
  FusionMode mode = FusionMode::kSmoothing;
  /// The tracker's errors are correlated from frame to frame: it starts from the fuser's
  /// prediction and makes similar errors on similar views. Their lag-1 correlation in the
  /// pipeline is 0.81-0.86 at 30 Hz (report.json's consistency.tracker on hallway, door_sweep and
  /// loop), a correlation time of 0.19 s, which the fuser models (FuserOptions).
  FuserOptions fuser = FuserOptionsForTracker();
  SmootherOptions smoother;
  OdometryOptions odometry;
  ModelTrackerOptions tracker;
  /// Run the model tracker on every n-th frame only (the paper's correction-rate experiment).
  int tracker_every_n_frames = 1;
  /// Where odometry fails (no texture) or does not chain (it restarted), this carries the
  /// estimate to the frame (motion_prior.h).
  MotionPriorOptions motion_prior;
  /// Depth aligned to the model's planes from the prediction, fused as a partial absolute pose
  /// (the directions the visible planes pin down; smoothing and batch). It holds the pose where
  /// the tracker has nothing, such as a blank corridor.
  DepthAlignmentOptions depth_alignment;
  /// Also on frames where the tracker's pose was accepted (off: measured worse, see
  /// benchmarks/README.md).
  bool depth_alignment_with_tracker = false;
  /// When Process() is given the next frame too, run that frame's odometry on a second thread
  /// while this frame's tracker and fuser run. Odometry needs nothing but the frames, so every
  /// component gets the same calls in the same order as without it: the results are the same bit
  /// for bit. Off: one thread.
  bool concurrent = true;
  /// The search --init auto and relocalisation run.
  LocalizerOptions localization;
  RelocalizationOptions relocalization;
};

/// What one frame gave.
struct PipelineFrame {
  int64_t t_ns = 0;
  /// Why the frame was not processed (its images do not fit the camera: a resolution change);
  /// empty when it was. A skipped frame changes nothing in the pipeline.
  std::string skipped;
  std::optional<PoseEstimate> estimate;  ///< The estimate at this frame's stamp, if there is one.
  bool odometry_ok = false;
  std::string odometry_failure;
  TrackResult track;               ///< status kNotInitialized when the tracker did not run.
  bool tracked = false;            ///< Whether the tracker ran this frame.
  std::optional<Verdict> verdict;  ///< The fuser's verdict on the tracker's pose.
  int loop_closures_accepted = 0;
  bool motion_prior = false;  ///< The motion prior carried the estimate to this frame.
  bool inertial = false;      ///< The IMU alone carried it (a state from AddInertialState).
  std::optional<DepthAlignment> alignment;   ///< When the depth was aligned to the model.
  std::optional<Verdict> alignment_verdict;  ///< The fuser's verdict on it.
  double odometry_ms = 0.0, tracker_ms = 0.0, fuser_ms = 0.0, alignment_ms = 0.0;
  /// The odometry had run ahead on the second thread (odometry_ms is its time there).
  bool odometry_ahead = false;
  LocalizationStatus localization = LocalizationStatus::kNoPose;
  int hypotheses = 0;      ///< Followed by the search (when searching or ambiguous).
  bool searched = false;   ///< The localizer ran this frame.
  bool kidnapped = false;  ///< The recovery contradicted the estimate: the window restarted.
  double localization_ms = 0.0;

  /// Whether the tracker's pose was fused (or taken, in model mode) this frame.
  bool TrackerHeld() const;
  /// Which measurement held this frame's estimate: "tracker", "depth", "odometry", "imu",
  /// "motion_prior" or "none".
  const char* HeldBy() const;
};

/// docs/architecture.md's data flow: frame -> odometry and model tracker (started from the fuser's
/// prediction) -> fuser -> estimate. One pipeline runs every mode.
class Pipeline {
 public:
  /// Throws std::invalid_argument for an unknown mode, std::runtime_error if the model cannot load.
  Pipeline(const std::string& model_path,
           const PinholeCamera& camera,
           const PipelineOptions& options);
  ~Pipeline();

  /// Sets how the first frame initialises the tracker (before the first Process()).
  void SetInitialization(InitMode mode,
                         const std::vector<Eigen::Vector3d>& points_M = {},
                         const std::vector<Eigen::Vector2d>& pixels = {},
                         const std::optional<Pose3>& pose = std::nullopt);

  /// Processes one frame. Bad input in a frame gives a frame without a pose, never an exception:
  /// images that do not fit the camera give a `skipped` frame, an odometry that throws a frame
  /// without odometry (the same with and without the second thread).
  /// `next`, when the caller already holds the frame after this one (a recording read ahead, a
  /// queue behind a live sensor), starts its odometry on a second thread now (with `concurrent`);
  /// the next call must then be Process(*next), or it throws std::logic_error. The frame's images
  /// are shared, not copied, and must not be written to meanwhile.
  PipelineFrame Process(const RgbdFrame& frame, const RgbdFrame* next = nullptr);

  /// The best estimate of every frame that has one (smoothed where the mode smooths).
  std::vector<PoseEstimate> Trajectory() const;
  Diagnostics diagnostics() const;
  FusionMode mode() const;
  /// Adds an IMU reading (on the IMU's clock; PipelineOptions::fuser.imu says how it relates to
  /// the frames'). Readings up to a frame's stamp come before the frame's Process(); where
  /// odometry fails the IMU then carries the estimate (the motion prior only without one).
  /// @throws std::invalid_argument for a non-finite reading or one not after the previous one.
  void AddImu(const ImuSample& sample);
  /// With an IMU: the latest state's velocity and biases (Fuser::LatestMotion).
  std::optional<MotionEstimate> LatestMotion() const;
  /// How many times the motion prior carried the estimate over a gap in odometry.
  int motion_priors() const;
  /// How many frames the IMU alone carried the estimate to.
  int inertial_states() const;
  int relocalisations() const;
  int kidnaps() const;

 private:
  class Impl;  // src/pipeline_impl.h: what happens to a frame, by concern.
  std::unique_ptr<Impl> impl_;
};

}  // namespace mbfuse
