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
  DueAfterFrame(frame, motion, std::nullopt, false);
  if (out->localization == LocalizationStatus::kNoPose)
    out->localization = LocalizationStatus::kSearching;  // The first frame: nothing stepped yet.
}

void Pipeline::Impl::WatchForLoss(const RgbdFrame& frame,
                                  const std::optional<Pose3>& motion,
                                  PipelineFrame* out) {
  const RelocalizationOptions& o = options_.relocalization;
  if (out->TrackerHeld()) {
    last_held_ns_ = frame.t_ns;
    relocalizing_ = false;  // The tracker found the model again by itself.
    return;
  }
  if (!out->estimate)
    return;
  if (!relocalizing_) {
    const bool lost_long =
        last_held_ns_ >= 0 && (frame.t_ns - last_held_ns_) * 1e-9 > o.after_lost_s;
    const bool uncertain =
        LargestSigma(out->estimate->covariance.topLeftCorner<3, 3>()) > o.max_position_sigma_m;
    if (!lost_long && !uncertain)
      return;
    EnsureLocalizer().Start(RegionAround(*out->estimate, o));
    relocalizing_ = true;
  }
  DueAfterFrame(frame, motion, out->estimate, out->alignment_verdict == Verdict::kAccepted);
}

void Pipeline::Impl::DueAfterFrame(const RgbdFrame& frame,
                                   const std::optional<Pose3>& motion,
                                   const std::optional<PoseEstimate>& estimate,
                                   bool depth_fused) {
  SearchDue due;
  due.frame = frame;  // Copied: once Process() returns, the caller may write to its images.
  due.frame.bgr = frame.bgr.clone();
  due.frame.depth_m = frame.depth_m.clone();
  due.motion = motion;
  due.estimate = estimate;
  due.depth_fused = depth_fused;
  search_due_ = std::move(due);
}

void Pipeline::Impl::StepSearch() {
  if (!search_due_)
    return;
  const SearchDue due = std::move(*search_due_);
  search_due_.reset();
  const Stopwatch time;
  PipelineFrame report;
  try {
    if (due.estimate)
      StepRelocalisation(due, &report);
    else
      StepInitialisation(due, &report);
  } catch (const std::exception& e) {
    // The fuser refused the winner (a covariance it cannot take): no pose from this step.
    report.track.reason = std::string("the search's pose was refused: ") + e.what();
  }
  report.localization_ms = time.ElapsedMs();  // The step, and what its winner started.
  search_report_ = std::move(report);
}

void Pipeline::Impl::ReportSearch(PipelineFrame* out) {
  if (!search_report_)
    return;
  const PipelineFrame report = std::move(*search_report_);
  search_report_.reset();
  out->searched = report.searched;
  out->hypotheses = report.hypotheses;
  out->localization_ms = report.localization_ms;
  out->kidnapped = report.kidnapped;
  if (report.searched || report.localization != LocalizationStatus::kNoPose)
    out->localization = report.localization;
  if (out->track.reason.empty())
    out->track.reason = report.track.reason;
}

void Pipeline::Impl::StepInitialisation(const SearchDue& due, PipelineFrame* report) {
  const RgbdFrame& frame = due.frame;
  const LocalizationStep step = localizer_->Step(frame, due.motion);
  Describe(step, report);
  if (!step.winner)
    return;
  // The winner starts the tracker and, as an absolute pose, the estimator; the next frame is
  // tracked from it.
  try {
    tracker_->InitFromPose(frame, *step.winner);
  } catch (const std::exception& e) {
    report->track.reason = std::string("initialisation failed: ") + e.what();
    report->localization = LocalizationStatus::kAmbiguous;  // The winner comes again.
    return;
  }
  fuser_->AddAbsolute(FoundPose(frame.t_ns, *step.winner, step.winner_covariance, step.best_score));
  last_held_ns_ = frame.t_ns;
}

void Pipeline::Impl::StepRelocalisation(const SearchDue& due, PipelineFrame* report) {
  const RgbdFrame& frame = due.frame;
  const PoseEstimate& estimate = *due.estimate;
  const LocalizationStep step = localizer_->Step(frame, due.motion, estimate.T_M_C);
  Describe(step, report);
  if (!step.winner)
    return;
  // Against where the search placed the winner, not the fuser's covariance of it: that one is
  // 1 m along a corridor's axis (the depth does not see it), and a jump of 4.5 m along it would
  // pass as consistent and be fused as a 4.5 cm correction.
  const bool contradicts = Contradicts(estimate.T_M_C,
                                       estimate.covariance,
                                       *step.winner,
                                       localizer_->ResolutionCovariance(),
                                       options_.relocalization.kidnap_quantile);
  // A kidnap needs the frames to say that the estimate is wrong, not only that another pose fits
  // them: the estimate itself, aligned and scored as the winner was, must score clearly worse.
  // (Measured on door_sweep: a correct estimate replaced by a pose 13.9 m away, whose score had
  // overtaken the true one's while the camera turned fast.)
  if (contradicts &&
      !(step.reference_score < step.best_score - options_.localization.decide_margin)) {
    relocalizing_ = false;
    last_held_ns_ = frame.t_ns;  // The estimate stands; look again after another after_lost_s.
    report->localization = LocalizationStatus::kTracking;
    return;
  }
  Recover(frame, step, contradicts, due.depth_fused, report);
}

void Pipeline::Impl::Recover(const RgbdFrame& frame,
                             const LocalizationStep& step,
                             bool kidnap,
                             bool depth_fused,
                             PipelineFrame* out) {
  const Pose3& T_M_C = *step.winner;
  relocalizing_ = false;
  last_held_ns_ = frame.t_ns;
  bool started = false;
  if (!kidnap) {
    // Consistent with the estimate: one more absolute pose, and the tracker starts from the fused
    // pose (along what the depth does not observe, the estimate knows better than the winner). If
    // the tracker cannot start, the pose stays fused: it agreed with the estimate.
    // The frame's depth fix, when accepted, holds the depth the winner's covariance counts.
    fuser_->AddAbsolute(
        FoundPose(frame.t_ns,
                  T_M_C,
                  depth_fused ? localizer_->WinnerCovarianceWithoutDepth() : step.winner_covariance,
                  1.0));
    const std::optional<PoseEstimate> fused = fuser_->Latest();
    started = StartTracker(frame, fused && fused->t_ns == frame.t_ns ? fused->T_M_C : T_M_C, out);
  } else if ((started = StartTracker(frame, T_M_C, out))) {
    // A kidnap: the estimate so far stays as it was, and a new window starts at the found pose,
    // with no velocity from before the jump.
    out->kidnapped = true;
    ++kidnaps_;
    for (const PoseEstimate& e : fuser_->Trajectory()) {
      if (e.t_ns < frame.t_ns)
        before_kidnaps_.push_back(e);
    }
    fuser_->SetPose(frame.t_ns, T_M_C, step.winner_covariance);  // The depth fix went with it.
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
