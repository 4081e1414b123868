// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>
#include <vector>

#include "mbfuse/estimator/fuser.h"
#include "mbfuse/evaluation/trajectory_metrics.h"
#include "mbfuse/measurement_streams/measurement_streams.h"

namespace mbfuse {

/// One mode's run on one simulated sequence.
struct ModeRun {
  std::vector<StampedPose> online;      ///< Latest() after every odometry (what a user sees).
  std::vector<StampedPose> trajectory;  ///< Trajectory() at the end (the mode's best estimate).
  std::vector<double> update_ms;        ///< Wall time of every AddOdometry / AddAbsolute.
  Diagnostics diagnostics;
};

/// `with_imu`: the sequence's IMU readings too, with its ImuOptions (it must have an IMU).
ModeRun RunMode(FusionMode mode,
                const SmootherOptions& smoother,
                const SimulatedStreams& sequence,
                bool with_imu = false);

/// Per-mode metrics, averaged over seeds (maxima: the largest over seeds).
struct ModeSummary {
  double ate_rmse_m = 0.0;  ///< Of the mode's best estimate of every frame.
  double ate_max_m = 0.0;
  double online_ate_rmse_m = 0.0;  ///< Of the online estimate.
  double rpe_trans_rmse_m = 0.0;   ///< Frame to frame, best estimate.
  double rpe_rot_rmse_deg = 0.0;
  double max_jump_m = 0.0;         ///< Best estimate: largest spurious step between frames.
  double online_max_jump_m = 0.0;  ///< The same for the online estimate.
  double nees_mean = 0.0;          ///< Online estimate against its own covariance.
  double update_ms_median = 0.0;
  double update_ms_p95 = 0.0;
  double update_ms_max = 0.0;
  double accepted = 0.0;  ///< Absolute poses per run.
  double gated = 0.0;
};

std::vector<StampedPose> Groundtruth(const SimulatedStreams& sequence);

}  // namespace mbfuse
