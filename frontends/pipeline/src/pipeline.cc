// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/pipeline/pipeline.h"

#include <cmath>
#include <stdexcept>

#include "mbfuse/evaluation/stopwatch.h"

namespace mbfuse {
Pipeline::Pipeline(const std::string& model_path,
                   const PinholeCamera& camera,
                   const PipelineOptions& options)
    : options_(options), camera_(camera) {
  if (options.mode != "model") {
    const std::optional<FusionMode> mode = ParseFusionMode(options.mode);
    if (!mode) {
      throw std::invalid_argument("unknown mode '" + options.mode + "' (model, " +
                                  FusionModeNames() + ")");
    }
    fuser_ = MakeFuser(*mode, options.fuser, options.smoother);
    odometry_ = MakeFeatureOdometry(camera, options.odometry);
  }
  if (options.tracker_every_n_frames < 1)
    throw std::invalid_argument("tracker_every_n_frames must be >= 1");
  if (!(options.absolute_covariance_scale >= 1.0) ||
      !std::isfinite(options.absolute_covariance_scale))
    throw std::invalid_argument("absolute_covariance_scale must be finite and >= 1");
  tracker_ = std::make_unique<ModelTracker>(model_path, camera, options.tracker);
}

Pipeline::~Pipeline() = default;

void Pipeline::SetInitialization(InitMode mode,
                                 const std::vector<Eigen::Vector3d>& points_M,
                                 const std::vector<Eigen::Vector2d>& pixels,
                                 const std::optional<Pose3>& pose) {
  init_mode_ = mode;
  init_points_ = points_M;
  init_pixels_ = pixels;
  init_pose_ = pose;
}

void Pipeline::Bridge(int64_t t_ns) {
  // Odometry that does not start at the fuser's latest state (the chain restarted after repeated
  // failures, or a step was refused): bridge the gap with a motion-less, very uncertain step so
  // fusion goes on instead of stopping.
  const std::optional<PoseEstimate> latest = fuser_->Latest();
  if (!latest || latest->t_ns >= t_ns)
    return;
  RelativePose bridge;
  bridge.t_from_ns = latest->t_ns;
  bridge.t_to_ns = t_ns;
  bridge.covariance = Matrix6d::Zero();
  const double frames = std::max(1.0, (t_ns - latest->t_ns) / 33.3e6);
  const double p = options_.bridge_sigma_m * options_.bridge_sigma_m * frames;
  const double r = options_.bridge_sigma_rad * options_.bridge_sigma_rad * frames;
  bridge.covariance.diagonal() << p, p, p, r, r, r;
  fuser_->AddOdometry(bridge);
  ++bridges_;
}

void Pipeline::Initialize(const RgbdFrame& frame) {
  if (init_mode_ == InitMode::kPoints) {
    tracker_->InitFromPoints(frame, init_points_, init_pixels_);
  } else {
    if (!init_pose_)
      throw std::invalid_argument("initialisation needs a pose");
    tracker_->InitFromPose(frame, *init_pose_);
  }
}

PipelineFrame Pipeline::Process(const RgbdFrame& frame) {
  PipelineFrame out;
  out.t_ns = frame.t_ns;
  const int index = frames_++;
  try {
    if (!tracker_->initialized())
      Initialize(frame);
  } catch (const std::exception& e) {
    out.track.reason = std::string("initialisation failed: ") + e.what();
    return out;
  }
  // 1. Odometry (the fuser buffers it until the first absolute pose initialises it).
  if (fuser_) {
    const Stopwatch odometry_time;
    const OdometryResult odometry = odometry_->Process(frame);
    out.odometry_ms = odometry_time.ElapsedMs();
    out.odometry_failure = odometry.failure;
    const Stopwatch fuse_time;
    try {
      if (odometry.odometry) {
        Bridge(odometry.odometry->t_from_ns);
        fuser_->AddOdometry(*odometry.odometry);
        out.odometry_ok = true;
        for (const RelativePose& closure : odometry.loop_closures) {
          out.loop_closures_accepted += fuser_->AddLoopClosure(closure) == Verdict::kAccepted;
        }
      }
    } catch (const std::invalid_argument& e) {
      out.odometry_ok = false;
      out.odometry_failure = std::string("fuser refused odometry: ") + e.what();
    }
    out.fuser_ms += fuse_time.ElapsedMs();
  }
  // 2. Model tracker, started from the fuser's prediction for this frame (the paper's hint).
  const bool odometry_only = options_.mode == "odometry" && fuser_ && fuser_->Latest();
  if (!odometry_only && index % options_.tracker_every_n_frames == 0) {
    std::optional<Pose3> hint;
    if (fuser_) {
      const std::optional<PoseEstimate> latest = fuser_->Latest();
      if (latest && latest->t_ns == frame.t_ns)
        hint = latest->T_M_C;
    }
    out.track = tracker_->Track(frame, hint);
    out.tracked = true;
    out.tracker_ms = out.track.time_ms;
    if (out.track.valid()) {
      if (fuser_) {
        const Stopwatch absolute_time;
        try {
          AbsolutePose pose = *out.track.pose;
          pose.covariance *= options_.absolute_covariance_scale;
          out.verdict = fuser_->AddAbsolute(pose);
        } catch (const std::invalid_argument& e) {
          out.track.status = TrackStatus::kBadInput;
          out.track.reason = std::string("fuser refused the pose: ") + e.what();
        }
        out.fuser_ms += absolute_time.ElapsedMs();
      } else {
        PoseEstimate estimate;
        estimate.t_ns = frame.t_ns;
        estimate.T_M_C = out.track.pose->T_M_C;
        estimate.covariance = out.track.pose->covariance;
        estimate.status = EstimateStatus::kFused;
        model_only_.push_back(estimate);
      }
    }
  }
  // 3. The estimate at this frame.
  if (fuser_) {
    const std::optional<PoseEstimate> latest = fuser_->Latest();
    if (latest && latest->t_ns == frame.t_ns)
      out.estimate = latest;
  } else if (!model_only_.empty() && model_only_.back().t_ns == frame.t_ns) {
    out.estimate = model_only_.back();
  }
  return out;
}

std::vector<PoseEstimate> Pipeline::Trajectory() const {
  return fuser_ ? fuser_->Trajectory() : model_only_;
}

Diagnostics Pipeline::diagnostics() const { return fuser_ ? fuser_->diagnostics() : Diagnostics{}; }

}  // namespace mbfuse
