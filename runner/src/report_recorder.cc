// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/runner/report_recorder.h"

#include <algorithm>

#include <sys/resource.h>

#include "mbfuse/common/statistics.h"
#include "mbfuse/evaluation/association.h"
#include "mbfuse/evaluation/trajectory_metrics.h"

namespace mbfuse {
namespace {

nlohmann::json Timing(const std::vector<double>& ms) {
  const SampleSummary s = Summarize(ms);
  return {{"median", s.median}, {"p95", s.p95}, {"max", s.max}};
}

double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0;  // Linux reports kilobytes.
}

/// Median frame time of each quarter of the run: flat when the cost does not grow with length.
std::vector<double> QuarterMedians(const std::vector<double>& ms) {
  std::vector<double> medians;
  for (int q = 0; q < 4; ++q) {
    const size_t begin = ms.size() * q / 4;
    const size_t end = ms.size() * (q + 1) / 4;
    medians.push_back(Percentile(std::vector<double>(ms.begin() + begin, ms.begin() + end), 50));
  }
  return medians;
}

}  // namespace

nlohmann::json StageTimesMs(const PipelineFrame& f) {
  return {{"odometry", f.odometry_ms},
          {"tracker", f.tracker_ms},
          {"alignment", f.alignment_ms},
          {"fuser", f.fuser_ms - f.alignment_ms}};  // fuser_ms holds the alignment's too.
}

nlohmann::json ReportRecorder::Row(const PipelineFrame& f, FusionMode mode) {
  nlohmann::json row = {{"t", f.t_ns * 1e-9}, {"held_by", f.HeldBy()}};
  if (UsesOdometry(mode))
    row["odometry"] = f.odometry_ok ? "ok" : f.odometry_failure;
  row["localization"] = ToString(f.localization);
  if (f.searched) {
    row["hypotheses"] = f.hypotheses;
    row["search_ms"] = f.localization_ms;
  }
  if (f.tracked) {
    row["tracker"] = ToString(f.track.status);
    if (f.track.depth.compared > 0)
      row["depth_agreement"] = f.track.depth.score();
    if (f.track.status != TrackStatus::kValid && !f.track.reason.empty())
      row["tracker_reason"] = f.track.reason;
  }
  // Where a slow frame's time went: the p95 frames are not the median ones (benchmarks/README.md).
  row["ms"] = StageTimesMs(f);
  if (f.alignment) {
    row["alignment_rank"] = f.alignment->rank;
    if (f.alignment->depth_points > 0)
      row["alignment_share"] = f.alignment->ModelShare();
    if (f.alignment->faces_seen_through > 0)
      row["alignment_faces_seen_through"] = f.alignment->faces_seen_through;
    if (f.alignment_verdict)
      row["alignment"] = ToString(*f.alignment_verdict);
  }
  return row;
}

void ReportRecorder::Skipped(const std::string& reason) {
  ++frames_;
  ++skipped_;
  ++skip_reasons_[reason];
}

void ReportRecorder::Add(const PipelineFrame& f,
                         double read_ms,
                         double process_ms,
                         double frame_ms) {
  ++frames_;
  process_ms_.push_back(process_ms);
  read_ms_.push_back(read_ms);
  frame_ms_.push_back(frame_ms);
  odometry_ahead_ += f.odometry_ahead;
  odometry_ms_.push_back(f.odometry_ms);
  if (f.tracked)
    tracker_ms_.push_back(f.tracker_ms);
  fuser_ms_.push_back(f.fuser_ms);
  closures_ += f.loop_closures_accepted;
  if (first_t_ < 0)
    first_t_ = f.t_ns;
  last_t_ = f.t_ns;
  ++held_by_[f.HeldBy()];
  AddLocalization(f);
  if (f.alignment) {
    aligned_ += f.alignment->ok;
    ++alignment_ranks_[std::to_string(f.alignment->rank)];
    alignment_accepted_ += f.alignment_verdict == Verdict::kAccepted;
    alignment_gated_ += f.alignment_verdict == Verdict::kGated;
    if (f.alignment->ok)
      depth_fixes_.push_back(
          {frames_, f.t_ns, f.alignment->T_M_C, f.alignment->information, f.alignment->rank});
  }
  per_frame_.push_back(Row(f, mode_));
  AddTracking(f);
  if (f.estimate) {
    held_estimates_.push_back({ToStamped(*f.estimate), ConsistencyClass(f)});
    ++with_pose_;
    const int64_t since = last_pose_t_ < 0 ? f.t_ns - first_t_ : f.t_ns - last_pose_t_;
    longest_gap_s_ = std::max(longest_gap_s_, since * 1e-9);
    last_pose_t_ = f.t_ns;
  }
}

void ReportRecorder::AddLocalization(const PipelineFrame& f) {
  ++localization_states_[ToString(f.localization)];
  if (f.searched) {
    search_ms_.push_back(f.localization_ms);
    max_hypotheses_ = std::max(max_hypotheses_, f.hypotheses);
  }
  // The first pose is no recovery: recoveries are counted from the second on.
  if (f.localization == LocalizationStatus::kRelocalised && first_pose_) {
    recoveries_.push_back({{"t", f.t_ns * 1e-9}, {"kidnap", f.kidnapped}});
    kidnaps_ += f.kidnapped;
  }
  if (f.estimate && !first_pose_)
    first_pose_ = f.estimate;
}

void ReportRecorder::AddTracking(const PipelineFrame& f) {
  if (!f.tracked && !f.track.reason.empty() && first_init_failure_.empty())
    first_init_failure_ = f.track.reason;
  if (!f.tracked)
    return;
  ++tracked_;
  ++track_statuses_[ToString(f.track.status)];
  valid_ += f.track.valid();
  if (was_valid_ && !f.track.valid()) {
    ++lost_events_;
    lost_ = true;
  }
  if (lost_ && f.track.valid()) {
    ++reacquired_events_;
    lost_ = false;
  }
  was_valid_ = f.track.valid();
  if (f.track.valid())
    tracked_poses_.push_back({frames_, {f.t_ns, f.track.pose->T_M_C, f.track.pose->covariance}});
}

std::vector<int64_t> ReportRecorder::tracker_valid_ns() const {
  std::vector<int64_t> stamps;
  for (const TrackedPose& tracked : tracked_poses_) stamps.push_back(tracked.pose.t_ns);
  return stamps;
}

namespace {

/// Poses the tracker called valid that are wrong (IsFalseValid) against the truth.
int FalseValid(const std::vector<TrackedPose>& valid, const std::vector<StampedPose>& truth) {
  int wrong = 0;
  for (const TrackedPose& tracked : valid) {
    const std::optional<PoseError> e = ErrorAgainstTruth(tracked.pose, truth, kTruthMatchNs);
    wrong += e && IsFalseValid(e->position_m, e->rotation_deg);
  }
  return wrong;
}

}  // namespace

nlohmann::json ReportRecorder::Metrics(const std::vector<StampedPose>& trajectory,
                                       const std::vector<StampedPose>& online,
                                       const std::vector<StampedPose>& truth) const {
  double longest_gap_s = longest_gap_s_;
  // A run that ends without a pose has its last gap too.
  if (last_t_ >= 0)
    longest_gap_s =
        std::max(longest_gap_s, (last_t_ - (last_pose_t_ < 0 ? first_t_ : last_pose_t_)) * 1e-9);
  nlohmann::json metrics = {
      {"availability", frames_ > 0 ? static_cast<double>(with_pose_) / frames_ : 0.0},
      {"longest_gap_s", longest_gap_s}};
  // A run without a pose has no error to report: an ATE of an empty trajectory would read as 0.
  if (truth.empty() || trajectory.empty())
    return metrics;
  const AssociatedPoses best_pairs = AssociateWithTruth(trajectory, truth, kTruthMatchNs);
  const AssociatedPoses online_pairs = AssociateWithTruth(online, truth, kTruthMatchNs);
  const TrajectoryErrors best = CompareTrajectories(best_pairs.estimate, best_pairs.truth);
  const TrajectoryErrors now = CompareTrajectories(online_pairs.estimate, online_pairs.truth);
  metrics.update({{"ate_rmse_m", best.ate_rmse_m},
                  {"ate_max_m", best.ate_max_m},
                  {"rpe_trans_rmse_m", best.rpe_trans_rmse_m},
                  {"rpe_rot_rmse_deg", best.rpe_rot_rmse_deg},
                  {"max_jump_m", best.max_jump_m},
                  {"online_ate_rmse_m", now.ate_rmse_m},
                  {"online_max_jump_m", now.max_jump_m},
                  {"nees_mean", now.nees_mean},
                  {"confidently_wrong_frames", now.confidently_wrong},
                  {"tracker_false_valid_frames", FalseValid(tracked_poses_, truth)},
                  {"matched", best.matched}});
  return metrics;
}

/// The localisation summary: when the first pose came and how far from the truth it was, what the
/// search kept, and each recovery.
nlohmann::json ReportRecorder::Localization(const std::vector<StampedPose>& truth) const {
  nlohmann::json out = {{"states", localization_states_},
                        {"max_hypotheses", max_hypotheses_},
                        {"recoveries", recoveries_},
                        {"kidnaps", kidnaps_},
                        {"search_ms", Timing(search_ms_)}};
  if (!first_pose_)
    return out;
  out["time_to_first_pose_s"] = (first_pose_->t_ns - first_t_) * 1e-9;
  if (const std::optional<PoseError> error =
          ErrorAgainstTruth(ToStamped(*first_pose_), truth, kTruthMatchNs)) {
    out["first_pose_error_m"] = error->position_m;
    out["first_pose_error_deg"] = error->rotation_deg;
  }
  return out;
}

nlohmann::json ReportRecorder::Consistency(const std::vector<StampedPose>& truth) const {
  nlohmann::json out = ConsistencyReport(held_estimates_, truth, kTruthMatchNs);
  if (!out.empty()) {
    out["tracker"] = TrackerErrorReport(tracked_poses_, truth, kTruthMatchNs);
    out["depth"] = DepthFixErrorReport(depth_fixes_, truth, kTruthMatchNs);
  }
  return out;
}

nlohmann::json ReportRecorder::Report(const Pipeline& pipeline,
                                      const std::vector<StampedPose>& trajectory,
                                      const std::vector<StampedPose>& online,
                                      const std::vector<StampedPose>& truth) const {
  const Diagnostics d = pipeline.diagnostics();
  return {
      {"mode", ToString(mode_)},
      {"frames", frames_},
      {"skipped_frames", skipped_},
      {"skip_reasons", skip_reasons_},
      {"metrics", Metrics(trajectory, online, truth)},
      {"absolute",
       {{"received", d.absolute_received},
        {"accepted", d.absolute_accepted},
        {"gated", d.absolute_gated},
        {"tracked_frames", tracked_},
        {"valid_frames", valid_},
        {"statuses", track_statuses_}}},
      {"events",
       {{"lost", lost_events_},
        {"reacquired", reacquired_events_},
        {"loop_closures_accepted", closures_},
        {"motion_priors", pipeline.motion_priors()}}},
      {"depth_alignment",
       {{"aligned", aligned_},
        {"accepted", alignment_accepted_},
        {"gated", alignment_gated_},
        {"ranks", alignment_ranks_}}},
      {"held_by", held_by_},
      {"consistency", Consistency(truth)},
      {"localization", Localization(truth)},
      {"per_frame", per_frame_},
      {"timing_ms",
       {{"odometry", Timing(odometry_ms_)},
        {"tracker", Timing(tracker_ms_)},
        {"fuser", Timing(fuser_ms_)},
        {"read", Timing(read_ms_)},
        {"process", Timing(process_ms_)},
        {"frame", Timing(frame_ms_)}}},
      {"threads", {{"odometry_ahead_frames", odometry_ahead_}}},
      {"peak_rss_mb", PeakRssMb()},
      {"frame_ms_median_by_quarter", QuarterMedians(frame_ms_)},
  };
}

std::string ReportRecorder::WhyNoPose() const {
  std::string why = first_init_failure_;
  if (why.empty()) {
    for (const auto& [status, count] : track_statuses_)
      why += (why.empty() ? "tracker: " : ", ") + status + " x" + std::to_string(count);
  }
  return "no frame got a pose" + (why.empty() ? "" : " (" + why + ")");
}

}  // namespace mbfuse
