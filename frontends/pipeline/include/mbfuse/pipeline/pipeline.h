// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mbfuse/common/worker_thread.h"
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
  /// ...or the fused position is this uncertain (largest sigma).
  double max_position_sigma_m = 0.5;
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

struct PipelineOptions {
  /// kModel is the tracker alone (docs/estimator.md lists the modes).
  FusionMode mode = FusionMode::kSmoothing;
  FuserOptions fuser;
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
  /// The fuser gets the tracker's covariance times this. The tracker's covariance is right frame by
  /// frame, but its errors are correlated from one frame to the next (similar views give similar
  /// errors), and a fuser that takes them as independent trusts a run of them too much. For errors
  /// with lag-1 correlation rho (AR(1)) the independent-equivalent variance is (1 + rho) / (1 -
  /// rho) times larger (benchmarks/README.md measures rho and the ATE against this scale). >= 1.
  double absolute_covariance_scale = 2.5;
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
  std::optional<PoseEstimate> estimate;  ///< The estimate at this frame's stamp, if there is one.
  bool odometry_ok = false;
  std::string odometry_failure;
  TrackResult track;               ///< status kNotInitialized when the tracker did not run.
  bool tracked = false;            ///< Whether the tracker ran this frame.
  std::optional<Verdict> verdict;  ///< The fuser's verdict on the tracker's pose.
  int loop_closures_accepted = 0;
  bool motion_prior = false;  ///< The motion prior carried the estimate to this frame.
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
  /// Which measurement held this frame's estimate: "tracker", "depth", "odometry",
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

  /// Processes one frame. Bad input in a frame gives a frame without a pose, never an exception.
  /// `next`, when the caller already holds the frame after this one (a recording read ahead, a
  /// queue behind a live sensor), starts its odometry on a second thread now (with `concurrent`);
  /// the next call must then be Process(*next), or it throws std::logic_error. The frame's images
  /// are shared, not copied, and must not be written to meanwhile.
  PipelineFrame Process(const RgbdFrame& frame, const RgbdFrame* next = nullptr);

  /// The best estimate of every frame that has one (smoothed where the mode smooths).
  std::vector<PoseEstimate> Trajectory() const;
  Diagnostics diagnostics() const;
  FusionMode mode() const { return options_.mode; }
  /// How many times the motion prior carried the estimate over a gap in odometry.
  int motion_priors() const { return motion_priors_; }
  int relocalisations() const { return relocalisations_; }
  int kidnaps() const { return kidnaps_; }

 private:
  void Initialize(const RgbdFrame& frame);
  /// Adds the motion prior from the fuser's latest state to t_ns, if there is a gap; true if added.
  bool CarryOn(int64_t t_ns);
  void AlignDepth(const RgbdFrame& frame, PipelineFrame* out);
  /// This frame's odometry: run ahead (waited for here) or now; then starts next's, if given.
  OdometryResult RunOdometry(const RgbdFrame& frame, const RgbdFrame* next, PipelineFrame* out);
  /// Adds the odometry (or the motion prior) to the fuser; returns the motion from the previous
  /// frame when odometry measured it.
  std::optional<Pose3> FuseOdometry(const RgbdFrame& frame,
                                    const OdometryResult& odometry,
                                    PipelineFrame* out);
  /// Fuses the tracker's pose in out->track, if valid.
  void FuseTrack(PipelineFrame* out);
  // pipeline_localization.cc: the search before the first pose and after a loss.
  Localizer& EnsureLocalizer();
  bool Relocalizes() const;
  /// Before the first pose (kAuto): one search step; initialises on a winner.
  void Localize(const RgbdFrame& frame, const std::optional<Pose3>& motion, PipelineFrame* out);
  /// After the estimate: starts a search after a loss, steps it, and recovers on a winner.
  void WatchForLoss(const RgbdFrame& frame, const std::optional<Pose3>& motion, PipelineFrame* out);
  void Recover(const RgbdFrame& frame,
               const Pose3& T_M_C,
               const Matrix6d& found_covariance,
               bool kidnap,
               PipelineFrame* out);

  PipelineOptions options_;
  PinholeCamera camera_;
  std::unique_ptr<Fuser> fuser_;
  std::unique_ptr<RgbdOdometry> odometry_;  // Null where the mode uses no odometry (model).
  std::unique_ptr<ModelTracker> tracker_;
  InitMode init_mode_ = InitMode::kPoints;
  std::vector<Eigen::Vector3d> init_points_;
  std::vector<Eigen::Vector2d> init_pixels_;
  std::optional<Pose3> init_pose_;
  int frames_ = 0;
  int motion_priors_ = 0;
  MotionPrior motion_prior_;
  const ModelSurface* surface_ = nullptr;  // The tracker's, for the depth alignment (.cao models).
  std::string model_path_;
  std::unique_ptr<PolygonModel> model_;  // For the localizer, read when first needed.
  std::unique_ptr<Localizer> localizer_;
  bool relocalizing_ = false;
  int64_t last_held_ns_ = -1;                 // The last frame the tracker held.
  int64_t previous_ns_ = -1;                  // The last frame processed.
  std::vector<PoseEstimate> before_kidnaps_;  // Trajectories of windows a kidnap restarted.
  int relocalisations_ = 0;
  int kidnaps_ = 0;
  // The next frame's odometry, run ahead on the worker. Last, so that the worker stops (and its
  // task ends) before what the task uses goes.
  RgbdFrame ahead_frame_;
  OdometryResult ahead_result_;
  double ahead_ms_ = 0.0;
  bool ahead_running_ = false;
  std::unique_ptr<WorkerThread> odometry_thread_;
};

}  // namespace mbfuse
