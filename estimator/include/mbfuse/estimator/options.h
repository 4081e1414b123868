// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include <ceres/solver.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// Options that every fusion mode shares.
struct FuserOptions {
  /// Pose of the camera in the body frame (the fixed camera-to-body extrinsic, p_B = T_B_C p_C).
  /// Estimates carry T_M_B = T_M_C * T_B_C^-1 and its covariance.
  Pose3 T_B_C;
  /// Chi-squared quantile of the 6-DoF Mahalanobis gate on absolute poses, in (0, 1]. 1 disables.
  double gate_quantile = 0.999;
  /// An estimate is kFused while an absolute pose was accepted at most this long ago [s].
  double fused_timeout_s = 1.0;
  /// Absolute poses newer than the latest odometry are held until odometry reaches them; at most
  /// this many (the oldest beyond it is dropped as too old).
  int max_deferred_absolute = 64;
  /// Odometry kept before initialisation, so that a late first absolute pose can be replayed
  /// forward [s]. Filters also replay late absolute poses up to this age.
  double history_s = 5.0;
  /// Keep every estimate for Trajectory(). A long-running navigation stack that only reads
  /// Latest() sets this to false, so memory stays bounded.
  bool keep_trajectory = true;

  [[nodiscard]] bool IsValid(std::string* why) const;
};

/// Solver options the smoother starts from: Levenberg-Marquardt, sparse normal Cholesky, at most
/// 10 iterations, one thread, silent.
ceres::Solver::Options DefaultSmootherSolverOptions();

/// Options of the sliding-window smoother (and of batch, which is the same with no bound).
struct SmootherOptions {
  /// Maximum number of states (poses at odometry stamps) in the window; 0 means no bound.
  /// With both bounds at 0 nothing is marginalised: that is the batch mode. The default, 3 s at
  /// 30 Hz, spans the model-out-of-view gaps of the benchmarks (see benchmarks/README.md for the
  /// accuracy/time trade-off against 10-150 states).
  int window_size = 90;
  /// Maximum time span of the window [s]; 0 means no bound. Both bounds apply when both are set.
  double window_duration_s = 0.0;
  /// Huber threshold on the whitened absolute-pose residual norm [sigma]; <= 0 disables the loss.
  double huber_threshold = 0.0;
  /// Eigenvalues of the marginal information below this fraction of the largest are dropped
  /// (rank-revealing marginalisation).
  double marginalization_rank_tolerance = 1e-12;
  /// Also solve after each odometry (otherwise only after accepted absolute poses; odometry alone
  /// never moves the optimum of the older states, so prediction is exact without a solve).
  bool solve_on_odometry = false;
  /// Two absolute stamps closer than this to a state are attached to it, not interpolated [ns].
  int64_t stamp_tolerance_ns = 1000;
  /// Passed to ceres::Solve unchanged. The defaults bound the work per update by iterations and
  /// use one thread, so results are bit-for-bit repeatable; a time bound
  /// (max_solver_time_in_seconds) bounds the work harder but gives up that repeatability.
  ceres::Solver::Options solver = DefaultSmootherSolverOptions();

  [[nodiscard]] bool IsValid(std::string* why) const;
};

}  // namespace mbfuse
