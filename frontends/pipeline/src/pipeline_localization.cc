// SPDX-License-Identifier: BSD-3-Clause
// The pipeline's search for its pose: before the first one (--init auto) and after a loss.
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "mbfuse/common/stopwatch.h"
#include "mbfuse/pipeline/pipeline.h"
#include "pipeline_impl.h"

namespace mbfuse {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

double LargestSigma(const Eigen::Matrix3d& covariance) {
  return std::sqrt(std::max(
      0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvalues().maxCoeff()));
}

/// Where the search may look: a few sigmas around the estimate, at least the configured minimum.
SearchRegion RegionAround(const PoseEstimate& estimate, const RelocalizationOptions& o) {
  SearchRegion region;
  region.predicted_T_M_C = estimate.T_M_C;
  region.radius_m = std::max(
      o.min_radius_m, o.region_sigmas * LargestSigma(estimate.covariance.topLeftCorner<3, 3>()));
  // The heading's variance: the rotation covariance (in C) along M's z axis seen in C.
  const Eigen::Vector3d up_C = estimate.T_M_C.rotation().conjugate() * Eigen::Vector3d::UnitZ();
  const double yaw_sigma =
      std::sqrt(std::max(0.0, up_C.dot(estimate.covariance.bottomRightCorner<3, 3>() * up_C)));
  region.yaw_tolerance_rad =
      std::min(M_PI, std::max(o.min_yaw_tolerance_deg * kDegToRad, o.region_sigmas * yaw_sigma));
  return region;
}

/// What a search step says about the frame.
void Describe(const LocalizationStep& step, PipelineFrame* out);

LocalizationStatus StatusOf(const LocalizationStep& step) {
  switch (step.state) {
    case LocalizationState::kSearching:
      return LocalizationStatus::kSearching;
    case LocalizationState::kAmbiguous:
      return LocalizationStatus::kAmbiguous;
    case LocalizationState::kFound:
      return LocalizationStatus::kRelocalised;
  }
  return LocalizationStatus::kSearching;
}

void Describe(const LocalizationStep& step, PipelineFrame* out) {
  out->searched = true;
  out->localization = StatusOf(step);
  out->hypotheses = step.hypotheses;
  out->localization_ms = step.time_ms;
}

AbsolutePose FoundPose(int64_t t_ns,
                       const Pose3& T_M_C,
                       const Matrix6d& covariance,
                       double quality) {
  AbsolutePose pose;
  pose.t_ns = t_ns;
  pose.T_M_C = T_M_C;
  pose.covariance = covariance;
  pose.quality = quality;
  return pose;
}

}  // namespace

const char* ToString(LocalizationStatus status) {
  switch (status) {
    case LocalizationStatus::kTracking:
      return "tracking";
    case LocalizationStatus::kSearching:
      return "searching";
    case LocalizationStatus::kAmbiguous:
      return "ambiguous";
    case LocalizationStatus::kRelocalised:
      return "relocalised";
    case LocalizationStatus::kNoPose:
      return "no_pose";
  }
  return "unknown";
}

Localizer& Pipeline::Impl::EnsureLocalizer() {
  if (!localizer_) {
    // The tracker's model and surface: the file is read and indexed once.
    if (!tracker_->model() || !tracker_->surface())
      throw std::invalid_argument(
          model_path_ +
          ": the pose search (--init auto, relocalisation) needs a model it can read itself (.cao, "
          ".ifc, .gltf, .glb, .obj, .ply; not .wrl)");
    localizer_ = std::make_unique<Localizer>(
        *tracker_->model(), *tracker_->surface(), camera_, options_.localization);
  }
  return *localizer_;
}

bool Pipeline::Impl::Relocalizes() const {
  return options_.relocalization.enabled || init_mode_ == InitMode::kAuto;
}

void Pipeline::Impl::Localize(const RgbdFrame& frame,
                              const std::optional<Pose3>& motion,
                              PipelineFrame* out) {
  EnsureLocalizer();
  DueAfterFrame(frame, motion, std::nullopt, false, std::nullopt);
  if (out->localization == LocalizationStatus::kNoPose)
    out->localization = LocalizationStatus::kSearching;  // No step has reported yet.
}

bool Pipeline::Impl::DepthMisfits(const PipelineFrame& f) const {
  const double min_share = options_.depth_alignment.min_model_share;
  // Without enough depth the alignment says nothing of where the camera is.
  if (!f.alignment || f.alignment->ok || min_share <= 0.0 ||
      f.alignment->depth_points < options_.depth_alignment.min_points)
    return false;
  return f.alignment->ModelShare() < min_share;
}

void Pipeline::Impl::WatchForLoss(const RgbdFrame& frame,
                                  const std::optional<Pose3>& motion,
                                  PipelineFrame* out) {
  const RelocalizationOptions& o = options_.relocalization;
  if (out->TrackerHeld()) {
    last_held_ns_ = frame.t_ns;
    misfit_frames_ = 0;
    relocalizing_ = false;  // The tracker found the model again by itself.
    return;
  }
  misfit_frames_ = DepthMisfits(*out) ? misfit_frames_ + 1 : 0;
  if (!out->estimate)
    return;
  std::optional<SearchRegion> start;
  if (!relocalizing_) {
    const bool lost_long =
        last_held_ns_ >= 0 && (frame.t_ns - last_held_ns_) * 1e-9 > o.after_lost_s;
    const bool uncertain =
        LargestSigma(out->estimate->covariance.topLeftCorner<3, 3>()) > o.max_position_sigma_m;
    const bool elsewhere = o.after_misfit_frames > 0 && misfit_frames_ >= o.after_misfit_frames;
    if (!lost_long && !uncertain && !elsewhere)
      return;
    EnsureLocalizer();
    start = RegionAround(*out->estimate, o);  // Started by the step: the last may still run.
    relocalizing_ = true;
  }
  DueAfterFrame(frame, motion, out->estimate, out->alignment_verdict == Verdict::kAccepted, start);
}

void Pipeline::Impl::DueAfterFrame(const RgbdFrame& frame,
                                   const std::optional<Pose3>& motion,
                                   const std::optional<PoseEstimate>& estimate,
                                   bool depth_fused,
                                   const std::optional<SearchRegion>& start) {
  SearchDue due;
  due.frame = frame;  // Copied: once Process() returns, the caller may write to its images.
  due.frame.bgr = frame.bgr.clone();
  due.frame.depth_m = frame.depth_m.clone();
  due.motion = motion;
  due.estimate = estimate;
  due.depth_fused = depth_fused;
  due.start = start;
  search_due_ = std::move(due);
}

bool Pipeline::Impl::SearchGoesOn(const SearchDue& due) const {
  return due.estimate ? relocalizing_ : !tracker_->initialized();
}

void Pipeline::Impl::StepSearch() {
  // The step on the frame before: its winner joins now, as a measurement one frame late.
  if (search_run_) {
    if (search_thread_)
      search_thread_->Wait();  // Step() never throws.
    SearchRun run = std::move(*search_run_);
    search_run_.reset();
    const Stopwatch time;
    PipelineFrame report;
    try {
      ApplySearch(run, &report);
    } catch (const std::exception& e) {
      // The fuser refused the winner (a covariance it cannot take): no pose from this step.
      report.track.reason = std::string("the search's pose was refused: ") + e.what();
    }
    report.localization_ms = run.step.time_ms + time.ElapsedMs();
    search_report_ = std::move(report);
  }
  // This frame's step, if the search goes on: on its own thread until after the next frame.
  std::optional<SearchDue> due = std::exchange(search_due_, std::nullopt);
  if (!due || !SearchGoesOn(*due))
    return;
  search_run_.emplace(SearchRun{std::move(*due), LocalizationStep()});
  const auto compute = [this] {
    SearchRun& run = *search_run_;
    if (run.due.start)
      localizer_->Start(*run.due.start);
    run.step = run.due.estimate
                   ? localizer_->Step(run.due.frame, run.due.motion, run.due.estimate->T_M_C)
                   : localizer_->Step(run.due.frame, run.due.motion);
  };
  if (!options_.concurrent) {
    compute();
    return;
  }
  if (!search_thread_)
    search_thread_ = std::make_unique<WorkerThread>();
  search_thread_->Start(compute);
}

void Pipeline::Impl::ReportSearch(PipelineFrame* out) {
  if (!search_report_)
    return;
  const PipelineFrame report = std::move(*search_report_);
  search_report_.reset();
  out->searched = report.searched;  // Every report is a step's (Describe).
  out->hypotheses = report.hypotheses;
  out->localization_ms = report.localization_ms;
  out->kidnapped = report.kidnapped;
  out->localization = report.localization;
  if (out->track.reason.empty())
    out->track.reason = report.track.reason;
}

void Pipeline::Impl::ApplySearch(const SearchRun& run, PipelineFrame* report) {
  const LocalizationStep& step = run.step;
  Describe(step, report);
  // The frame after the step's, which the tracker starts on: the due step's, when the search
  // went on to it (else it ended: the tracker held again, or the frame was skipped).
  const SearchDue* now = search_due_ ? &*search_due_ : nullptr;
  if (!step.winner || !now || !SearchGoesOn(*now))
    return;
  // Where the winner is at that frame: moved as odometry measured (else the camera stood).
  const Pose3 winner_now = *step.winner * now->motion.value_or(Pose3());
  if (run.due.estimate)
    Relocalise(run, winner_now, *now, report);
  else
    InitialiseFromSearch(run, winner_now, *now, report);
}

void Pipeline::Impl::InitialiseFromSearch(const SearchRun& run,
                                          const Pose3& winner_now,
                                          const SearchDue& now,
                                          PipelineFrame* report) {
  const LocalizationStep& step = run.step;
  // The winner starts the tracker, and, as an absolute pose at its frame, the estimator (which
  // takes on the odometry it kept since); the next frame is tracked from the prediction.
  try {
    tracker_->InitFromPose(now.frame, winner_now);
  } catch (const std::exception& e) {
    report->track.reason = std::string("initialisation failed: ") + e.what();
    report->localization = LocalizationStatus::kAmbiguous;  // The winner comes again.
    return;
  }
  fuser_->AddAbsolute(
      FoundPose(run.due.frame.t_ns, *step.winner, step.winner_covariance, step.best_score));
  last_held_ns_ = now.frame.t_ns;
}

void Pipeline::Impl::Relocalise(const SearchRun& run,
                                const Pose3& winner_now,
                                const SearchDue& now,
                                PipelineFrame* report) {
  const LocalizationStep& step = run.step;
  const PoseEstimate& estimate = *run.due.estimate;
  // Against where the search placed the winner, not the fuser's covariance of it: that one is
  // 1 m along a corridor's axis (the depth does not see it), and a jump of 4.5 m along it would
  // pass as consistent and be fused as a 4.5 cm correction.
  const bool contradicts = Contradicts(estimate.T_M_C,
                                       estimate.covariance,
                                       *step.winner,
                                       localizer_->ResolutionCovariance(),
                                       options_.relocalization.kidnap_quantile);
  relocalizing_ = false;
  last_held_ns_ = now.frame.t_ns;  // If the estimate stands: look again after after_lost_s.
  // A kidnap needs the frames to say that the estimate is wrong, not only that another pose fits
  // them: the estimate itself, aligned and scored as the winner was, must score clearly worse.
  // (Measured on door_sweep: a correct estimate replaced by a pose 13.9 m away, whose score had
  // overtaken the true one's while the camera turned fast.)
  if (contradicts &&
      !(step.reference_score < step.best_score - options_.localization.decide_margin)) {
    report->localization = LocalizationStatus::kTracking;
    return;
  }
  bool started = false;
  if (!contradicts) {
    // Consistent with the estimate: one more absolute pose (at the step's frame, one late), and
    // the tracker starts from the fused pose (along what the depth does not observe, the estimate
    // knows better than the winner). If the tracker cannot start, the pose stays fused: it agreed
    // with the estimate. The frame's depth fix, when accepted, holds the depth the winner's
    // covariance counts.
    fuser_->AddAbsolute(FoundPose(
        run.due.frame.t_ns,
        *step.winner,
        run.due.depth_fused ? localizer_->WinnerCovarianceWithoutDepth() : step.winner_covariance,
        1.0));
    const std::optional<PoseEstimate> fused = fuser_->Latest();
    started = StartTracker(
        now.frame, fused && fused->t_ns == now.frame.t_ns ? fused->T_M_C : winner_now, report);
  } else if ((started = StartTracker(now.frame, winner_now, report))) {
    // A kidnap: the estimate so far stays as it was, and a new window starts at the found pose
    // (at the frame after the step's, where it was moved to), with no velocity from before.
    report->kidnapped = true;
    ++kidnaps_;
    for (const PoseEstimate& e : fuser_->Trajectory()) {
      if (e.t_ns < now.frame.t_ns)
        before_kidnaps_.push_back(e);
    }
    fuser_->SetPose(now.frame.t_ns, winner_now, step.winner_covariance);
    motion_prior_.Reset();
  }
  relocalisations_ += started;
}

bool Pipeline::Impl::StartTracker(const RgbdFrame& frame, const Pose3& T_M_C, PipelineFrame* out) {
  try {
    tracker_->InitFromPose(frame, T_M_C);
    return true;
  } catch (const std::exception& e) {
    out->track.reason = std::string("re-initialisation failed: ") + e.what();
    out->localization = LocalizationStatus::kTracking;
    return false;  // A search starts again after after_lost_s.
  }
}

}  // namespace mbfuse
