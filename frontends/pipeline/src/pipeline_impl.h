// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mbfuse/pipeline/motion_prior.h"
#include "mbfuse/pipeline/pipeline.h"
#include "odometry_ahead.h"

namespace mbfuse {

/// What Pipeline does, by concern: the odometry (run ahead, odometry_ahead.h) and its fusion with
/// the motion prior, the tracker and its fusion, the depth against the model (pipeline.cc), and
/// the search for the pose before the first one and after a loss (pipeline_localization.cc).
class Pipeline::Impl {
 public:
  Impl(const std::string& model_path, const PinholeCamera& camera, const PipelineOptions& options);

  void SetInitialization(InitMode mode,
                         const std::vector<Eigen::Vector3d>& points_M,
                         const std::vector<Eigen::Vector2d>& pixels,
                         const std::optional<Pose3>& pose);
  PipelineFrame Process(const RgbdFrame& frame, const RgbdFrame* next);
  std::vector<PoseEstimate> Trajectory() const;

  const PipelineOptions& options() const { return options_; }
  /// The fuser, once nothing runs between frames on the second thread.
  const Fuser& fuser() const {
    WaitBetweenFrames();
    return *fuser_;
  }
  void AddImu(const ImuSample& sample) {
    WaitBetweenFrames();
    fuser_->AddImu(sample);
  }
  int motion_priors() const { return motion_priors_; }
  int inertial_states() const { return inertial_states_; }
  int relocalisations() const {
    WaitBetweenFrames();
    return relocalisations_;
  }
  int kidnaps() const {
    WaitBetweenFrames();
    return kidnaps_;
  }

 private:
  /// Process() once the last frame's work between frames is done.
  PipelineFrame ProcessFrame(const RgbdFrame& frame, const RgbdFrame* next);
  /// Where the next frame has not come: matches the closing frame's loop closures
  /// (RgbdOdometry::TakeLoopClosures) on the second thread now, and fuses them there once
  /// WorkAfterFrame() says this frame is done, then steps the search if one is due (StepSearch).
  void MatchClosuresBetweenFrames();
  /// The work that comes after a frame's pose: the closing frame's loop closures, then the
  /// search's step. Lets the second thread do it (above), or does it now on one thread; where the
  /// next frame's odometry runs ahead, the next frame does it before its odometry. Every way, it
  /// happens at the same point: after this frame, before the next one's odometry.
  void WorkAfterFrame(PipelineFrame* out);
  /// Waits for the work between frames on the second thread, if any (every entry that touches
  /// the fuser or the odometry does).
  void WaitBetweenFrames() const;
  void Initialize(const RgbdFrame& frame);
  /// Why the frame's images do not fit the camera, or "" when they do.
  std::string Unfit(const RgbdFrame& frame) const;
  // The odometry and the motion prior.
  /// This frame's odometry: run ahead (waited for here) or now; then starts next's, if given.
  OdometryResult RunOdometry(const RgbdFrame& frame, const RgbdFrame* next, PipelineFrame* out);
  /// Adds the odometry (or the motion prior) to the fuser; returns the motion from the previous
  /// frame when odometry measured it.
  std::optional<Pose3> FuseOdometry(const RgbdFrame& frame,
                                    const OdometryResult& odometry,
                                    PipelineFrame* out);
  /// Fuses the odometry's loop closures (the last closing frame's) together; how many it took.
  int FuseLoopClosures(const std::vector<RelativePose>& closures);
  /// Carries the fuser's latest state to t_ns, if there is a gap: with the IMU alone where it can
  /// (out->inertial), else with the motion prior (out->motion_prior).
  void CarryOn(int64_t t_ns, PipelineFrame* out);
  // The tracker and the depth.
  /// Runs the tracker from the fuser's prediction for this frame, if it is due.
  void Track(const RgbdFrame& frame, int index, PipelineFrame* out);
  /// Fuses the tracker's pose in out->track, if valid.
  void FuseTrack(PipelineFrame* out);
  void AlignDepth(const RgbdFrame& frame, PipelineFrame* out);
  // pipeline_localization.cc: the search before the first pose and after a loss. Its step on a
  // frame runs on a thread of its own beside the next frame, and its winner joins after that
  // frame's pose (WorkAfterFrame), as a measurement one frame late; the frame after reports it.
  /// What a search step after a frame needs of it.
  struct SearchDue {
    RgbdFrame frame;                       // Its images copied.
    std::optional<Pose3> motion;           // From the frame before, for the hypotheses.
    std::optional<PoseEstimate> estimate;  // The frame's, when relocalising; none before a pose.
    bool depth_fused = false;              // The frame's depth fix was accepted.
    std::optional<SearchRegion> start;     // A new search starts here first.
  };
  /// A step launched, and once done, what it said.
  struct SearchRun {
    SearchDue due;
    LocalizationStep step;
  };
  Localizer& EnsureLocalizer();
  bool Relocalizes() const;
  /// Before the first pose (kAuto): a search step is due on the frame.
  void Localize(const RgbdFrame& frame, const std::optional<Pose3>& motion, PipelineFrame* out);
  /// After the estimate: decides to search after a loss; a step is due on the frame.
  void WatchForLoss(const RgbdFrame& frame, const std::optional<Pose3>& motion, PipelineFrame* out);
  /// Whether the frame's depth, aligned from the estimate, fitted the model too little.
  bool DepthMisfits(const PipelineFrame& f) const;
  void DueAfterFrame(const RgbdFrame& frame,
                     const std::optional<Pose3>& motion,
                     const std::optional<PoseEstimate>& estimate,
                     bool depth_fused,
                     const std::optional<SearchRegion>& start);
  /// Whether the search a step is due for still goes on (the tracker has not found the model).
  bool SearchGoesOn(const SearchDue& due) const;
  /// After a frame (on either thread): applies the step launched after the frame before, then
  /// launches this frame's if the search goes on (on search_thread_, or now on one thread).
  void StepSearch();
  /// The last applied step's report into the frame after it.
  void ReportSearch(PipelineFrame* out);
  /// A step's winner: the estimator and the tracker started from it, at the frame after its own.
  void ApplySearch(const SearchRun& run, PipelineFrame* report);
  void InitialiseFromSearch(const SearchRun& run,
                            const Pose3& winner_now,
                            const SearchDue& now,
                            PipelineFrame* report);
  /// One more absolute pose, or a kidnap.
  void Relocalise(const SearchRun& run,
                  const Pose3& winner_now,
                  const SearchDue& now,
                  PipelineFrame* report);
  /// Starts the tracker at T_M_C after a recovery; false, with the reason in `out`, if it cannot.
  bool StartTracker(const RgbdFrame& frame, const Pose3& T_M_C, PipelineFrame* out);

  PipelineOptions options_;
  PinholeCamera camera_;
  std::string model_path_;
  std::unique_ptr<Fuser> fuser_;
  std::unique_ptr<ModelTracker> tracker_;  // Before the localizer, which uses its model.
  InitMode init_mode_ = InitMode::kPoints;
  std::vector<Eigen::Vector3d> init_points_;
  std::vector<Eigen::Vector2d> init_pixels_;
  std::optional<Pose3> init_pose_;
  int frames_ = 0;
  int64_t previous_ns_ = -1;  // The last frame processed.
  // The odometry and the motion prior.
  int motion_priors_ = 0;
  int inertial_states_ = 0;
  MotionPrior motion_prior_;
  int closures_accepted_after_frame_ = 0;  // Fused after the last frame, counted in the next.
  std::optional<std::promise<void>> frame_done_;  // Set when the thread may fuse the closures.
  // The depth alignment: the tracker's surface (.cao models), for the partial fixes.
  const ModelSurface* surface_ = nullptr;
  // The search for the pose.
  std::unique_ptr<Localizer> localizer_;
  bool relocalizing_ = false;
  int64_t last_held_ns_ = -1;  // The last frame the tracker held.
  int misfit_frames_ = 0;      // Frames in a row whose depth fitted the model too little.
  std::vector<PoseEstimate> before_kidnaps_;    // Trajectories of windows a kidnap restarted.
  std::optional<SearchDue> search_due_;         // A step due on the last frame.
  std::optional<SearchRun> search_run_;         // Launched after the frame before it.
  std::optional<PipelineFrame> search_report_;  // What the last applied step said.
  int relocalisations_ = 0;
  int kidnaps_ = 0;
  // The search's own thread (made at its first step), after the localizer and the search run it
  // uses, so that it stops before they go.
  std::unique_ptr<WorkerThread> search_thread_;
  // Null where the mode uses no odometry (model). Last, so that its thread stops before
  // anything else goes (its task may wait for the search's).
  std::unique_ptr<OdometryAhead> odometry_;
};

}  // namespace mbfuse
