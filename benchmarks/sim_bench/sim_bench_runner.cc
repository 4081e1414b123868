// SPDX-License-Identifier: BSD-3-Clause
#include "sim_bench_runner.h"

#include <chrono>

namespace mbfuse {
namespace {

StampedPose Stamped(const PoseEstimate& estimate) {
  return StampedPose{estimate.t_ns, estimate.T_M_C, estimate.covariance};
}

}  // namespace

ModeRun RunMode(FusionMode mode,
                const SmootherOptions& smoother,
                const SimulatedStreams& sequence,
                bool with_imu) {
  ModeRun run;
  FuserOptions options;
  if (with_imu) {
    options.imu = sequence.imu.value();
  }
  const auto fuser = MakeFuser(mode, options, smoother);
  run.update_ms.reserve(sequence.events.size());
  for (const StreamEvent& event : sequence.events) {
    if (event.kind == StreamEvent::Kind::kImu) {
      // Not timed: a reading is only stored; its cost is in the odometry step that uses it.
      if (with_imu) {
        fuser->AddImu(event.imu);
      }
      continue;
    }
    const auto start = std::chrono::steady_clock::now();
    if (event.kind == StreamEvent::Kind::kOdometry) {
      fuser->AddOdometry(event.odometry);
    } else {
      fuser->AddAbsolute(event.absolute);
    }
    run.update_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    // The online estimate whenever it reaches a new stamp: after each odometry, or, in model
    // mode (no motion model), after each absolute pose.
    const auto latest = fuser->Latest();
    if (latest && (run.online.empty() || latest->t_ns > run.online.back().t_ns))
      run.online.push_back(Stamped(*latest));
  }
  for (const PoseEstimate& estimate : fuser->Trajectory()) {
    run.trajectory.push_back(Stamped(estimate));
  }
  run.diagnostics = fuser->diagnostics();
  return run;
}

std::vector<StampedPose> Groundtruth(const SimulatedStreams& sequence) {
  std::vector<StampedPose> poses;
  for (std::size_t k = 0; k < sequence.stamps_ns.size(); ++k) {
    poses.push_back(StampedPose{sequence.stamps_ns[k], sequence.groundtruth[k], Matrix6d::Zero()});
  }
  return poses;
}

}  // namespace mbfuse
