// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <vector>

#include "mbfuse/estimator/fuser.h"
#include "mbfuse/measurement_streams/measurement_streams.h"

namespace mbfuse::testing {

/// Feeds a simulated sequence (with its IMU readings, if it has any) to a fuser; returns Latest()
/// after every odometry (the online estimate a navigation stack sees) and the verdicts of the
/// absolute poses, in event order.
struct RunResult {
  std::vector<PoseEstimate> online;
  std::vector<Verdict> verdicts;
  std::vector<bool> outlier;  ///< Ground truth for each verdict.
};

inline RunResult RunFuser(Fuser& fuser, const SimulatedStreams& sequence) {
  RunResult result;
  for (const StreamEvent& event : sequence.events) {
    if (event.kind == StreamEvent::Kind::kImu) {
      fuser.AddImu(event.imu);
    } else if (event.kind == StreamEvent::Kind::kOdometry) {
      fuser.AddOdometry(event.odometry);
      if (const auto latest = fuser.Latest()) {
        result.online.push_back(*latest);
      }
    } else {
      result.verdicts.push_back(fuser.AddAbsolute(event.absolute));
      result.outlier.push_back(event.outlier);
    }
  }
  return result;
}

/// Simulation options with no unmodelled error: no drift, no outliers, no dropouts.
inline StreamOptions ConsistentOptions() {
  StreamOptions options;
  options.odometry_yaw_bias_rad_per_s = 0.0;
  options.odometry_scale_error = 0.0;
  options.outlier_probability = 0.0;
  options.dropout_probability = 0.0;
  return options;
}

/// Index of the ground-truth pose at a stamp (stamps are k / rate).
inline std::size_t FrameAt(const SimulatedStreams& sequence, int64_t t_ns) {
  for (std::size_t k = 0; k < sequence.stamps_ns.size(); ++k) {
    if (sequence.stamps_ns[k] == t_ns) {
      return k;
    }
  }
  return sequence.stamps_ns.size();
}

}  // namespace mbfuse::testing
