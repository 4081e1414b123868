// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/pipeline/pipeline.h"

#include <cmath>
#include <future>
#include <stdexcept>
#include <utility>

#include <Eigen/Eigenvalues>

#include "mbfuse/common/stopwatch.h"
#include "pipeline_impl.h"

namespace mbfuse {
Pipeline::Impl::Impl(const std::string& model_path,
                     const PinholeCamera& camera,
                     const PipelineOptions& options)
    : options_(options),
      camera_(camera),
      model_path_(model_path),
      motion_prior_(options.motion_prior) {
  fuser_ = MakeFuser(options.mode, options.fuser, options.smoother);
  if (UsesOdometry(options.mode))
    odometry_ = std::make_unique<OdometryAhead>(MakeFeatureOdometry(camera, options.odometry));
  if (options.tracker_every_n_frames < 1)
    throw std::invalid_argument("tracker_every_n_frames must be >= 1");
  tracker_ = std::make_unique<ModelTracker>(model_path, camera, options.tracker);
  if (UsesOdometry(options.mode) && options.depth_alignment.enabled)
    surface_ = tracker_->surface();  // The tracker's: the model is read and indexed once.
}

bool PipelineFrame::TrackerHeld() const {
  return track.valid() &&
         (!verdict || *verdict == Verdict::kAccepted || *verdict == Verdict::kInitialized);
}

const char* PipelineFrame::HeldBy() const {
  if (!estimate)
    return "none";
  if (TrackerHeld())
    return "tracker";
  if (alignment_verdict && *alignment_verdict == Verdict::kAccepted)
    return "depth";
  if (inertial && !odometry_ok)
    return "imu";
  return motion_prior && !odometry_ok ? "motion_prior" : "odometry";
}

void Pipeline::Impl::SetInitialization(InitMode mode,
                                       const std::vector<Eigen::Vector3d>& points_M,
                                       const std::vector<Eigen::Vector2d>& pixels,
                                       const std::optional<Pose3>& pose) {
  init_mode_ = mode;
  init_points_ = points_M;
  init_pixels_ = pixels;
  init_pose_ = pose;
  if (mode == InitMode::kAuto)
    EnsureLocalizer();  // A model the search cannot use fails now, not at the first frame.
}

void Pipeline::Impl::CarryOn(int64_t t_ns, PipelineFrame* out) {
  const std::optional<PoseEstimate> latest = fuser_->Latest();
  if (!latest || latest->t_ns >= t_ns)
    return;
  if (fuser_->AddInertialState(t_ns)) {  // False without an IMU or its readings.
    out->inertial = true;
    ++inertial_states_;
    return;
  }
  fuser_->AddOdometry(motion_prior_.Step(*latest, t_ns));
  out->motion_prior = true;
  ++motion_priors_;
}

void Pipeline::Impl::AlignDepth(const RgbdFrame& frame, PipelineFrame* out) {
  const std::optional<PoseEstimate> latest = fuser_->Latest();
  if (!surface_ || !latest || latest->t_ns != frame.t_ns || frame.depth_m.type() != CV_32FC1 ||
      frame.depth_m.size() != frame.bgr.size())
    return;
  const Stopwatch time;
  // Search as far as the prediction may be off: 3 sigma of its largest position uncertainty.
  const double sigma_m = std::sqrt(std::max(
      0.0,
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(latest->covariance.topLeftCorner<3, 3>())
          .eigenvalues()
          .maxCoeff()));
  out->alignment = AlignDepthToModel(
      *surface_, frame.depth_m, camera_, latest->T_M_C, options_.depth_alignment, 3.0 * sigma_m);
  if (out->alignment->ok) {
    PartialAbsolutePose fix;
    fix.t_ns = frame.t_ns;
    fix.T_M_C = out->alignment->T_M_C;
    fix.information = out->alignment->information;
    out->alignment_verdict = fuser_->AddPartialAbsolute(fix);
  }
  out->alignment_ms = time.ElapsedMs();
  out->fuser_ms += out->alignment_ms;
}

void Pipeline::Impl::Initialize(const RgbdFrame& frame) {
  if (init_mode_ == InitMode::kAuto)
    return;  // Localize() initialises once the search has a winner.
  if (init_mode_ == InitMode::kPoints) {
    tracker_->InitFromPoints(frame, init_points_, init_pixels_);
  } else {
    if (!init_pose_)
      throw std::invalid_argument("initialisation needs a pose");
    tracker_->InitFromPose(frame, *init_pose_);
  }
}

OdometryResult Pipeline::Impl::RunOdometry(const RgbdFrame& frame,
                                           const RgbdFrame* next,
                                           PipelineFrame* out) {
  if (const RgbdFrame* announced = odometry_->running();
      announced && (announced->t_ns != frame.t_ns || announced->index != frame.index)) {
    const int64_t announced_ns = announced->t_ns;
    odometry_->Abandon();
    throw std::logic_error("Pipeline::Process: got the frame at " + std::to_string(frame.t_ns) +
                           " ns, but the last call announced the one at " +
                           std::to_string(announced_ns) + " ns as next");
  }
  OdometryResult result;
  try {
    result = odometry_->Take(frame, &out->odometry_ms, &out->odometry_ahead);
  } catch (const std::exception& e) {
    // What the odometry threw, on either thread: this frame has no odometry, and the next goes on.
    result = OdometryResult();
    result.failure = std::string("odometry failed: ") + e.what();
  }
  // The next frame's odometry runs while this one's tracker and fuser do. Only where the next
  // Process() is sure to reach its odometry: before the tracker is initialised, a failed
  // initialisation returns before it (and the one-thread pipeline would never see that frame);
  // a frame that does not fit the camera is skipped before it.
  if (next && options_.concurrent && (tracker_->initialized() || init_mode_ == InitMode::kAuto) &&
      Unfit(*next).empty())
    odometry_->Start(*next);
  else if (options_.concurrent)
    MatchClosuresBetweenFrames();
  return result;
}

std::optional<Pose3> Pipeline::Impl::FuseOdometry(const RgbdFrame& frame,
                                                  const OdometryResult& odometry,
                                                  PipelineFrame* out) {
  std::optional<Pose3> motion;
  out->odometry_failure = odometry.failure;
  // Where the odometry ran ahead, the work after the last frame comes now (WorkAfterFrame left
  // it): the closures it brought, then the search's step (its time is the search's own).
  const Stopwatch closure_time;
  out->loop_closures_accepted += FuseLoopClosures(odometry.loop_closures);
  out->fuser_ms += closure_time.ElapsedMs();
  if (out->odometry_ahead)
    StepSearch();
  const Stopwatch odometry_time;
  try {
    if (odometry.odometry) {
      const RelativePose& step = *odometry.odometry;
      const std::optional<PoseEstimate> latest = fuser_->Latest();
      if (latest && latest->t_ns > step.t_from_ns && latest->t_ns < step.t_to_ns) {
        // Odometry across frames it could not measure, over which the motion prior carried the
        // estimate: the prior takes it on to this frame too, and the odometry joins the state it
        // starts from to this one, as a loop closure does (the smoother fuses it; modes that
        // keep no past states cannot, and keep the prior's step).
        CarryOn(frame.t_ns, out);
        const Verdict bridged = fuser_->AddLoopClosure(step);
        out->odometry_ok = bridged == Verdict::kAccepted;
        if (!out->odometry_ok)
          out->odometry_failure = std::string("odometry across the motion prior's frames: ") +
                                  ToString(bridged) + " as a closure";
      } else {
        CarryOn(step.t_from_ns, out);
        fuser_->AddOdometry(step);
        out->odometry_ok = true;
        if (step.t_from_ns == previous_ns_)
          motion = step.T_from_to;
      }
    }
  } catch (const std::invalid_argument& e) {
    out->odometry_ok = false;
    out->odometry_failure = std::string("fuser refused odometry: ") + e.what();
  }
  if (!out->odometry_ok)
    CarryOn(frame.t_ns, out);  // No texture: carry the estimate on.
  out->fuser_ms += odometry_time.ElapsedMs();
  return motion;
}

int Pipeline::Impl::FuseLoopClosures(const std::vector<RelativePose>& closures) {
  int accepted = 0;
  if (closures.empty())
    return accepted;
  try {
    for (const Verdict verdict : fuser_->AddLoopClosures(closures))
      accepted += verdict == Verdict::kAccepted;
  } catch (const std::invalid_argument&) {
    // A malformed closure: the frame's closures are dropped, its odometry stands.
  }
  return accepted;
}

void Pipeline::Impl::MatchClosuresBetweenFrames() {
  frame_done_.emplace();
  // The keyframe matches run beside this frame's tracker and fuser; the solve waits for its pose.
  odometry_->RunBetweenFrames([this, done = frame_done_->get_future().share()] {
    const std::vector<RelativePose> closures = odometry_->odometry().TakeLoopClosures();
    done.wait();
    closures_accepted_after_frame_ += FuseLoopClosures(closures);
    StepSearch();
  });
}

void Pipeline::Impl::WorkAfterFrame(PipelineFrame* out) {
  if (frame_done_) {
    frame_done_->set_value();  // The thread does it while the caller waits for a frame.
    frame_done_.reset();
    return;
  }
  if (odometry_ && odometry_->running())
    return;  // The next frame's odometry, run ahead, brings the closures to its FuseOdometry.
  if (odometry_) {
    const Stopwatch time;
    closures_accepted_after_frame_ += FuseLoopClosures(odometry_->odometry().TakeLoopClosures());
    out->fuser_ms += time.ElapsedMs();
  }
  StepSearch();
}

void Pipeline::Impl::WaitBetweenFrames() const {
  if (odometry_)
    odometry_->FinishBetweenFrames();
}

void Pipeline::Impl::FuseTrack(PipelineFrame* out) {
  if (!out->track.valid())
    return;
  const Stopwatch absolute_time;
  try {
    out->verdict = fuser_->AddAbsolute(*out->track.pose);
  } catch (const std::invalid_argument& e) {
    out->track.status = TrackStatus::kBadInput;
    out->track.reason = std::string("fuser refused the pose: ") + e.what();
  }
  out->fuser_ms += absolute_time.ElapsedMs();
}

void Pipeline::Impl::Track(const RgbdFrame& frame, int index, PipelineFrame* out) {
  const bool odometry_only = options_.mode == FusionMode::kOdometry && fuser_->Latest();
  if (odometry_only || index % options_.tracker_every_n_frames != 0)
    return;
  std::optional<Pose3> hint;
  const std::optional<PoseEstimate> latest = fuser_->Latest();
  if (latest && latest->t_ns == frame.t_ns)
    hint = latest->T_M_C;
  out->track = tracker_->Track(frame, hint);
  out->tracked = true;
  out->tracker_ms = out->track.time_ms;
  FuseTrack(out);
}

std::string Pipeline::Impl::Unfit(const RgbdFrame& frame) const {
  const auto size = [](const cv::Mat& m) {
    return std::to_string(m.cols) + " x " + std::to_string(m.rows);
  };
  if (frame.bgr.cols != camera_.width || frame.bgr.rows != camera_.height)
    return "the colour image is " + size(frame.bgr) + ", the camera " +
           std::to_string(camera_.width) + " x " + std::to_string(camera_.height);
  if (!frame.depth_m.empty() &&
      (frame.depth_m.size() != frame.bgr.size() || frame.depth_m.type() != CV_32FC1))
    return "the depth image is " + size(frame.depth_m) + " (metres, float) for a " +
           size(frame.bgr) + " colour image";
  return "";
}

PipelineFrame Pipeline::Impl::Process(const RgbdFrame& frame, const RgbdFrame* next) {
  WaitBetweenFrames();
  PipelineFrame out;
  try {
    out = ProcessFrame(frame, next);
  } catch (...) {
    WorkAfterFrame(&out);  // Never leaves the thread waiting for this frame's end.
    throw;
  }
  // The last frame's closures and search step, done after it, count here.
  out.loop_closures_accepted += std::exchange(closures_accepted_after_frame_, 0);
  ReportSearch(&out);
  WorkAfterFrame(&out);
  return out;
}

PipelineFrame Pipeline::Impl::ProcessFrame(const RgbdFrame& frame, const RgbdFrame* next) {
  PipelineFrame out;
  out.t_ns = frame.t_ns;
  out.skipped = Unfit(frame);
  if (!out.skipped.empty())
    return out;
  const int index = frames_++;
  try {
    if (!tracker_->initialized())
      Initialize(frame);
  } catch (const std::exception& e) {
    out.track.reason = std::string("initialisation failed: ") + e.what();
    return out;
  }
  // 1. Odometry (the fuser buffers it until the first absolute pose initialises it).
  std::optional<Pose3> motion;  // From the previous frame, for the localizer's hypotheses.
  if (odometry_)
    motion = FuseOdometry(frame, RunOdometry(frame, next, &out), &out);
  previous_ns_ = frame.t_ns;
  if (!tracker_->initialized() && init_mode_ == InitMode::kAuto) {
    Localize(frame, motion, &out);  // A winner starts the tracker after this frame.
    return out;
  }
  // 2. Model tracker, started from the fuser's prediction for this frame (the paper's hint).
  Track(frame, index, &out);
  // 3. Depth against the model's planes, where the tracker gave nothing (or always, if asked).
  if (!out.TrackerHeld() || options_.depth_alignment_with_tracker)
    AlignDepth(frame, &out);
  // 4. The estimate at this frame.
  const std::optional<PoseEstimate> latest = fuser_->Latest();
  if (latest && latest->t_ns == frame.t_ns) {
    out.estimate = latest;
    // The velocity comes from frames that odometry measured: through a gap it stays what it was
    // before (estimates carried by the prior itself would feed its own errors back into it).
    if (out.odometry_ok)
      motion_prior_.Observe(*latest);
    else if (out.TrackerHeld() ||
             (out.alignment_verdict == Verdict::kAccepted && out.alignment->rank == 6))
      motion_prior_.RestartGap();  // Not after a partial fix: along what it does not observe,
                                   // the held velocity's error goes on adding up.
  }
  // 5. Lost for too long: look for the pose again (after the pose, WorkAfterFrame).
  if (Relocalizes())
    WatchForLoss(frame, motion, &out);
  if (out.localization == LocalizationStatus::kNoPose && out.estimate)
    out.localization = LocalizationStatus::kTracking;
  return out;
}

std::vector<PoseEstimate> Pipeline::Impl::Trajectory() const {
  WaitBetweenFrames();
  std::vector<PoseEstimate> trajectory = before_kidnaps_;
  for (const PoseEstimate& e : fuser_->Trajectory()) trajectory.push_back(e);
  return trajectory;
}

Pipeline::Pipeline(const std::string& model_path,
                   const PinholeCamera& camera,
                   const PipelineOptions& options)
    : impl_(std::make_unique<Impl>(model_path, camera, options)) {}

Pipeline::~Pipeline() = default;

void Pipeline::SetInitialization(InitMode mode,
                                 const std::vector<Eigen::Vector3d>& points_M,
                                 const std::vector<Eigen::Vector2d>& pixels,
                                 const std::optional<Pose3>& pose) {
  impl_->SetInitialization(mode, points_M, pixels, pose);
}

PipelineFrame Pipeline::Process(const RgbdFrame& frame, const RgbdFrame* next) {
  return impl_->Process(frame, next);
}

std::vector<PoseEstimate> Pipeline::Trajectory() const { return impl_->Trajectory(); }
Diagnostics Pipeline::diagnostics() const { return impl_->fuser().diagnostics(); }
FusionMode Pipeline::mode() const { return impl_->options().mode; }
int Pipeline::motion_priors() const { return impl_->motion_priors(); }
int Pipeline::inertial_states() const { return impl_->inertial_states(); }

std::optional<MotionEstimate> Pipeline::LatestMotion() const {
  return impl_->fuser().LatestMotion();
}
void Pipeline::AddImu(const ImuSample& sample) { impl_->AddImu(sample); }
int Pipeline::relocalisations() const { return impl_->relocalisations(); }
int Pipeline::kidnaps() const { return impl_->kidnaps(); }

}  // namespace mbfuse
