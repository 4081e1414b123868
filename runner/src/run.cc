// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/runner/run.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <stdexcept>

#include <sys/resource.h>

#include "mbfuse/common/statistics.h"
#include "mbfuse/common/stopwatch.h"
#include "mbfuse/evaluation/association.h"
#include "mbfuse/evaluation/trajectory_metrics.h"
#include "mbfuse/io/read_ahead_source.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/model_tracker/pose_from_points.h"
#include "mbfuse/runner/sequence_source.h"

namespace mbfuse {
namespace fs = std::filesystem;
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

/// Ground truth is matched to estimates within 10 ms: exact for synthetic sequences, the nearest
/// mocap sample for real TUM ones.
constexpr int64_t kTruthMatchNs = 10'000'000;

StampedPose ToStamped(const PoseEstimate& e) { return {e.t_ns, e.T_M_C, e.covariance}; }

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

/// The localisation summary: when the first pose came and how far from the truth it was, what the
/// search kept, and each recovery.
nlohmann::json Localization(const std::optional<PoseEstimate>& first_pose,
                            int64_t first_t,
                            const std::vector<StampedPose>& truth,
                            const std::map<std::string, int>& states,
                            int max_hypotheses,
                            const nlohmann::json& recoveries,
                            int kidnaps,
                            const std::vector<double>& search_ms) {
  nlohmann::json out = {{"states", states},
                        {"max_hypotheses", max_hypotheses},
                        {"recoveries", recoveries},
                        {"kidnaps", kidnaps},
                        {"search_ms", Timing(search_ms)}};
  if (!first_pose)
    return out;
  out["time_to_first_pose_s"] = (first_pose->t_ns - first_t) * 1e-9;
  if (const std::optional<PoseError> error =
          ErrorAgainstTruth(ToStamped(*first_pose), truth, kTruthMatchNs)) {
    out["first_pose_error_m"] = error->position_m;
    out["first_pose_error_deg"] = error->rotation_deg;
  }
  return out;
}

}  // namespace

InitMode ParseInitMode(const std::string& name) {
  if (name == "points")
    return InitMode::kPoints;
  if (name == "groundtruth")
    return InitMode::kGroundTruth;
  if (name == "auto")
    return InitMode::kAuto;
  throw std::invalid_argument("unknown init '" + name + "' (points, groundtruth, auto)");
}

std::string SequenceModelPath(const std::string& folder, const RunOptions& options) {
  return options.model_path.empty() ? DefaultModelPath(folder) : options.model_path;
}

RunOutput RunSequence(const std::string& folder,
                      const RunOptions& options,
                      const std::function<void(int, int)>& progress) {
  if (options.read_ahead_frames < 0)
    throw std::invalid_argument("read_ahead_frames must be >= 0 (0: no reader thread), not " +
                                std::to_string(options.read_ahead_frames));
  OpenedSequence opened = OpenSequence(folder);
  ReadAheadSource* reader = nullptr;
  if (options.read_ahead_frames > 0) {
    auto read_ahead =
        std::make_unique<ReadAheadSource>(std::move(opened.source), options.read_ahead_frames);
    reader = read_ahead.get();
    opened.source = std::move(read_ahead);
  }
  FrameSource& sequence = *opened.source;
  const std::vector<StampedPose> truth = sequence.groundtruth();
  const std::string model = SequenceModelPath(folder, options);
  if (model.empty())
    throw std::runtime_error(folder + ": a " + opened.kind + " source has no model: give --model");
  if (!fs::exists(model))
    throw std::runtime_error(model + ": no model (give --model or a model/ folder)");
  Pipeline pipeline(model, sequence.camera(), options.pipeline);
  if (options.init == InitMode::kPoints) {
    const std::string init = (fs::path(model).parent_path() / "door.init").string();
    const std::string clicks = (fs::path(model).parent_path() / "door.2d.txt").string();
    for (const std::string& file : {init, clicks}) {
      if (!fs::exists(file)) {
        throw std::runtime_error(file + ": no such file: --init points needs door.init and " +
                                 "door.2d.txt beside the model" +
                                 (truth.empty() ? "" : " (or give --init groundtruth)"));
      }
    }
    const std::vector<Eigen::Vector3d> points = ReadVispInitFile(init);
    const std::vector<Eigen::Vector2d> pixels = ReadImagePoints(clicks);
    // The clicks describe the first image, so a set no pose fits fails on every frame: say so
    // now, before the run, rather than after it with no pose at all.
    try {
      PoseFromPoints(sequence.camera(), points, pixels);
    } catch (const std::exception& e) {
      throw std::runtime_error(init + " + " + clicks + ": " + e.what());
    }
    pipeline.SetInitialization(InitMode::kPoints, points, pixels);
  } else if (options.init == InitMode::kAuto) {
    try {
      pipeline.SetInitialization(InitMode::kAuto);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
  } else if (truth.empty()) {
    throw std::runtime_error(folder + ": --init groundtruth needs ground truth (groundtruth.txt)");
  }
  // --init groundtruth: the pose at the first frame that was read, once it is known.
  bool initialised = options.init == InitMode::kPoints || options.init == InitMode::kAuto;
  auto initialise_at = [&](int64_t t_ns) {
    const AssociatedPoses first =
        AssociateWithTruth({{t_ns, Pose3(), Matrix6d::Zero()}}, truth, kTruthMatchNs);
    if (first.truth.empty())
      throw std::runtime_error(folder + ": no ground truth at the first frame");
    pipeline.SetInitialization(InitMode::kPose, {}, {}, first.truth[0].T_M_C);
    initialised = true;
  };

  RunOutput out;
  out.truth = truth;
  // Live devices have no length: progress counts up to max_frames, or shows frames so far.
  const int length = sequence.size();
  const int total = options.max_frames > 0
                        ? (length < 0 ? options.max_frames : std::min(options.max_frames, length))
                        : length;
  std::vector<double> odometry_ms, tracker_ms, fuser_ms, frame_ms, read_ms, process_ms;
  int odometry_ahead = 0;
  int frames = 0, skipped = 0, with_pose = 0, lost_events = 0, reacquired_events = 0, closures = 0;
  int tracked = 0, valid = 0;
  std::map<std::string, int> track_statuses, skip_reasons;
  double longest_gap_s = 0.0;
  int64_t last_pose_t = -1, first_t = -1, last_t = -1;
  bool was_valid = false, lost = false;
  std::string first_init_failure;
  int aligned = 0, alignment_accepted = 0, alignment_gated = 0;
  std::map<std::string, int> alignment_ranks, held_by, localization_states;
  std::vector<double> search_ms;
  int max_hypotheses = 0, kidnaps = 0;
  std::optional<PoseEstimate> first_pose;
  nlohmann::json recoveries = nlohmann::json::array();
  // One row per processed frame: what the tracker said, the depth check's agreement, the depth
  // alignment's rank and the fuser's verdict, and which measurement held the estimate.
  nlohmann::json per_frame = nlohmann::json::array();
  // The next result, read before this frame is processed so that its odometry can start early.
  // A recording is always read ahead; a live device only when its next frame has already come
  // (waiting for it would delay this frame's pose by a sensor period).
  std::optional<FrameResult> ahead;
  double ahead_read_ms = 0.0;
  const bool live = length < 0;
  bool interrupted = false;
  for (int i = 0; total < 0 || i < total; ++i) {
    if (options.stop_requested && options.stop_requested()) {
      interrupted = true;
      break;
    }
    const Stopwatch timer;
    FrameResult read;
    double read_time_ms = ahead_read_ms;
    if (ahead) {
      read = std::move(*ahead);
      ahead.reset();
    } else {
      read = sequence.Next();
      read_time_ms = timer.ElapsedMs();
    }
    if (read.status == FrameStatus::kEnd)
      break;
    ++frames;
    if (read.status == FrameStatus::kSkipped) {
      ++skipped;
      ++skip_reasons[read.message];
      if (progress)
        progress(i + 1, total);
      continue;
    }
    if (!initialised)
      initialise_at(read.frame.t_ns);
    const RgbdFrame* next = nullptr;
    if (options.pipeline.concurrent && (total < 0 || i + 1 < total) &&
        (!live || (reader && reader->Ready()))) {
      const Stopwatch ahead_time;
      ahead = sequence.Next();
      ahead_read_ms = ahead_time.ElapsedMs();
      if (ahead->status == FrameStatus::kFrame)
        next = &ahead->frame;
    }
    const Stopwatch process_time;
    const PipelineFrame f = pipeline.Process(read.frame, next);
    process_ms.push_back(process_time.ElapsedMs());
    read_ms.push_back(read_time_ms);
    odometry_ahead += f.odometry_ahead;
    if (options.on_frame)
      options.on_frame(read.frame, f);
    frame_ms.push_back(timer.ElapsedMs());
    odometry_ms.push_back(f.odometry_ms);
    if (f.tracked)
      tracker_ms.push_back(f.tracker_ms);
    fuser_ms.push_back(f.fuser_ms);
    closures += f.loop_closures_accepted;
    if (first_t < 0)
      first_t = f.t_ns;
    last_t = f.t_ns;
    nlohmann::json row = {{"t", f.t_ns * 1e-9}, {"held_by", f.HeldBy()}};
    if (UsesOdometry(options.pipeline.mode))
      row["odometry"] = f.odometry_ok ? "ok" : f.odometry_failure;
    ++held_by[f.HeldBy()];
    row["localization"] = ToString(f.localization);
    ++localization_states[ToString(f.localization)];
    if (f.searched) {
      row["hypotheses"] = f.hypotheses;
      row["search_ms"] = f.localization_ms;
      search_ms.push_back(f.localization_ms);
      max_hypotheses = std::max(max_hypotheses, f.hypotheses);
    }
    if (f.localization == LocalizationStatus::kRelocalised && first_pose) {
      recoveries.push_back({{"t", f.t_ns * 1e-9}, {"kidnap", f.kidnapped}});
      kidnaps += f.kidnapped;
    }
    if (f.estimate && !first_pose)
      first_pose = f.estimate;
    if (f.tracked) {
      row["tracker"] = ToString(f.track.status);
      if (f.track.depth.compared > 0)
        row["depth_agreement"] = f.track.depth.score();
    }
    if (f.alignment) {
      row["alignment_rank"] = f.alignment->rank;
      if (f.alignment_verdict)
        row["alignment"] = ToString(*f.alignment_verdict);
      aligned += f.alignment->ok;
      ++alignment_ranks[std::to_string(f.alignment->rank)];
      alignment_accepted += f.alignment_verdict == Verdict::kAccepted;
      alignment_gated += f.alignment_verdict == Verdict::kGated;
    }
    per_frame.push_back(row);
    if (!f.tracked && !f.track.reason.empty() && first_init_failure.empty()) {
      first_init_failure = f.track.reason;
      if (options.on_problem)
        options.on_problem("frame " + std::to_string(i) + ": " + f.track.reason);
    }
    if (f.tracked) {
      ++tracked;
      ++track_statuses[ToString(f.track.status)];
      valid += f.track.valid();
      if (was_valid && !f.track.valid()) {
        ++lost_events;
        lost = true;
      }
      if (lost && f.track.valid()) {
        ++reacquired_events;
        lost = false;
      }
      was_valid = f.track.valid();
      if (f.track.valid())
        out.tracker_valid_ns.push_back(f.t_ns);
    }
    if (f.estimate) {
      ++with_pose;
      out.online.push_back(ToStamped(*f.estimate));
      const int64_t since = last_pose_t < 0 ? f.t_ns - first_t : f.t_ns - last_pose_t;
      longest_gap_s = std::max(longest_gap_s, since * 1e-9);
      last_pose_t = f.t_ns;
    }
    if (progress)
      progress(i + 1, total);
  }
  if (frames == 0 && !interrupted)
    throw std::runtime_error(folder + ": the sequence has no frames");
  for (const PoseEstimate& e : pipeline.Trajectory()) out.trajectory.push_back(ToStamped(e));
  // A run that ends without a pose has its last gap too.
  if (last_t >= 0)
    longest_gap_s =
        std::max(longest_gap_s, (last_t - (last_pose_t < 0 ? first_t : last_pose_t)) * 1e-9);

  nlohmann::json metrics = {
      {"availability", frames > 0 ? static_cast<double>(with_pose) / frames : 0.0},
      {"longest_gap_s", longest_gap_s}};
  // A run without a pose has no error to report: an ATE of an empty trajectory would read as 0.
  if (!truth.empty() && !out.trajectory.empty()) {
    const AssociatedPoses best_pairs = AssociateWithTruth(out.trajectory, truth, kTruthMatchNs);
    const AssociatedPoses online_pairs = AssociateWithTruth(out.online, truth, kTruthMatchNs);
    const TrajectoryErrors best = CompareTrajectories(best_pairs.estimate, best_pairs.truth);
    const TrajectoryErrors online = CompareTrajectories(online_pairs.estimate, online_pairs.truth);
    metrics.update({{"ate_rmse_m", best.ate_rmse_m},
                    {"ate_max_m", best.ate_max_m},
                    {"rpe_trans_rmse_m", best.rpe_trans_rmse_m},
                    {"rpe_rot_rmse_deg", best.rpe_rot_rmse_deg},
                    {"max_jump_m", best.max_jump_m},
                    {"online_ate_rmse_m", online.ate_rmse_m},
                    {"online_max_jump_m", online.max_jump_m},
                    {"nees_mean", online.nees_mean},
                    {"matched", best.matched}});
  }
  const Diagnostics d = pipeline.diagnostics();
  out.report = {
      {"sequence", opened.name},
      {"source", opened.kind},
      {"mode", ToString(options.pipeline.mode)},
      {"frames", frames},
      {"skipped_frames", skipped},
      {"skip_reasons", skip_reasons},
      {"init",
       options.init == InitMode::kPoints ? "points (model/door.init + door.2d.txt)"
       : options.init == InitMode::kAuto ? "auto (searched from the frames)"
                                         : "first ground-truth pose"},
      {"tracker_every_n_frames", options.pipeline.tracker_every_n_frames},
      {"metrics", metrics},
      {"absolute",
       {{"received", d.absolute_received},
        {"accepted", d.absolute_accepted},
        {"gated", d.absolute_gated},
        {"tracked_frames", tracked},
        {"valid_frames", valid},
        {"statuses", track_statuses}}},
      {"events",
       {{"lost", lost_events},
        {"reacquired", reacquired_events},
        {"loop_closures_accepted", closures},
        {"motion_priors", pipeline.motion_priors()}}},
      {"depth_alignment",
       {{"aligned", aligned},
        {"accepted", alignment_accepted},
        {"gated", alignment_gated},
        {"ranks", alignment_ranks}}},
      {"held_by", held_by},
      {"localization",
       Localization(first_pose,
                    first_t,
                    truth,
                    localization_states,
                    max_hypotheses,
                    recoveries,
                    kidnaps,
                    search_ms)},
      {"per_frame", per_frame},
      {"timing_ms",
       {{"odometry", Timing(odometry_ms)},
        {"tracker", Timing(tracker_ms)},
        {"fuser", Timing(fuser_ms)},
        {"read", Timing(read_ms)},
        {"process", Timing(process_ms)},
        {"frame", Timing(frame_ms)}}},
      {"threads",
       {{"read_ahead_frames", options.read_ahead_frames},
        {"concurrent", options.pipeline.concurrent},
        {"odometry_ahead_frames", odometry_ahead}}},
      {"peak_rss_mb", PeakRssMb()},
      {"frame_ms_median_by_quarter", QuarterMedians(frame_ms)},
  };
  if (interrupted)
    out.report["interrupted"] = true;
  if (out.trajectory.empty()) {
    std::string why = first_init_failure;
    if (why.empty()) {
      for (const auto& [status, count] : track_statuses)
        why += (why.empty() ? "tracker: " : ", ") + status + " x" + std::to_string(count);
    }
    out.report["failure"] = "no frame got a pose" + (why.empty() ? "" : " (" + why + ")");
  }
  return out;
}

}  // namespace mbfuse
