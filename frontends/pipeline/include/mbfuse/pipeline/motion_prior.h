// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <deque>

#include "mbfuse/estimator/types.h"

namespace mbfuse {

struct MotionPriorOptions {
  /// Standard deviation of the velocity the prior holds, per axis: its error grows by this much
  /// per second of the gap.
  double sigma_m_per_s = 0.3;
  double sigma_rad_per_s = 1.0;  ///< A hand-held camera turns fast.
  /// The velocity is the estimate's over this much time before the gap: one frame's odometry is
  /// too noisy to extrapolate (2 cm over 33 ms is 0.6 m/s).
  double baseline_s = 0.5;
};

/// What carries the estimate across frames that odometry could not measure (no texture): the
/// camera's velocity before the gap, held constant in the camera frame through it (zero for a
/// camera that was still). A wrong velocity errs the same way on every step of a gap, so the error
/// grows linearly with its length, not as a random walk: step k of a gap gets (2k - 1) times the
/// one-step variance, and n steps sum to (sigma n dt)^2. k counts from the gap's start or from
/// its latest fix (RestartGap).
class MotionPrior {
 public:
  explicit MotionPrior(const MotionPriorOptions& options = {});

  /// An estimate at a frame that odometry measured: it updates the velocity and ends a gap.
  void Observe(const PoseEstimate& estimate);
  /// The relative pose from `from` (the fuser's latest state) to t_to_ns, the next step of a gap.
  RelativePose Step(const PoseEstimate& from, int64_t t_to_ns);
  /// A fix of the whole pose (a tracker pose, a rank-6 depth fix) was fused at the latest state
  /// inside a gap: the error the held velocity made before it is corrected, so the next step's
  /// variance starts again from one step (the velocity is kept: nothing measured it). Without
  /// this the steps after a fix would carry the whole gap's growth, and a wrong fix there would
  /// pass the fuser's gate. Not after a partial fix: along what that does not observe (a
  /// corridor's axis), the error goes on growing with the gap (measured: restarting there made
  /// the loop's ATE 3 times worse).
  void RestartGap() { gap_steps_ = 0; }
  /// The velocity held: tangent of T_from_to per second (dp in the camera frame, dtheta).
  Vector6d Velocity() const;
  /// Forgets the velocity (the fuser restarted).
  void Reset();

 private:
  MotionPriorOptions options_;
  std::deque<PoseEstimate> recent_;  // Observed estimates, baseline_s long.
  int gap_steps_ = 0;
};

}  // namespace mbfuse
