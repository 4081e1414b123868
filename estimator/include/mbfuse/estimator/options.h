// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include <ceres/solver.h>

#include "mbfuse/factors/imu_preintegration.h"
#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// An IMU rigidly on the camera (docs/estimator.md, "The IMU"): its noise, where it is, its clock.
/// Off by default; without it every mode is exactly as without this struct.
struct ImuOptions {
  bool enabled = false;
  ImuNoise noise;
  /// Kalibr's T_cam_imu: maps points in the IMU's frame into the camera's (p_C = T_C_I p_I).
  Pose3 T_C_I;
  /// Kalibr's timeshift_cam_imu [s]: t_imu = t_cam + time_shift_s. AddImu takes the IMU's stamps.
  double time_shift_s = 0.0;
  /// Gravity along -z of the model frame (z up) [m/s^2].
  double gravity_mps2 = 9.81;
  /// The first state's prior: velocity [m/s], gyroscope [rad/s] and accelerometer [m/s^2] biases,
  /// each about zero, per axis.
  double initial_velocity_sigma_mps = 1.0;
  double initial_gyro_bias_sigma = 0.01;
  double initial_accel_bias_sigma = 0.2;
  /// Readings further apart than this (or missing at a step's ends) join no states [s]: such a
  /// step gets MotionStateChangeFactor's loose link (velocity_change_sigma_mps) instead.
  double max_gap_s = 0.05;
  double velocity_change_sigma_mps = 2.0;
  /// The smoother's solves with an IMU start Levenberg-Marquardt from this trust region, i.e.
  /// almost Gauss-Newton. Ceres's default (1e4) damps each direction by 1e-4 of its diagonal of
  /// J^T J, and the velocity and bias directions are weak against their diagonal (they are
  /// strongly correlated): from 1e4 each iteration went half the rest of the way along them, five
  /// iterations for what one Gauss-Newton step does (hallway: 5.0 iterations per solve, 2.0 here,
  /// and a lower final cost). LM still shrinks the region when a step fails.
  double initial_trust_region_radius = 1e8;
  /// ...and stop once an iteration lowers the cost (half the whitened chi-squared) by less than
  /// this: 1e-3 is a step of 1/20 sigma along one direction (a criterion relative to the cost
  /// would loosen with a large window's cost: batch stopped 2 mm short).
  double min_cost_change = 1e-3;

  [[nodiscard]] bool IsValid(std::string* why) const;
};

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
  /// Absolute poses whose errors are correlated in time, as a first-order Gauss-Markov process:
  /// the errors of two accepted poses dt apart correlate at rho = exp(-dt / this) [s]. 0: the
  /// errors are independent. A model-based tracker started from the last estimate makes similar
  /// errors on similar views (the pipeline sets its measured value, pipeline.h). The smoother
  /// (and batch) fuses each pose with the previous one's error (CorrelatedAbsolutePoseFactor);
  /// the ekf, which keeps no past state, as an independent pose of (1 + rho) / (1 - rho) times
  /// the variance (what a run of them holds); reset takes each pose as it comes.
  double absolute_correlation_time_s = 0.0;
  /// Partial absolute poses (depth aligned to the model's walls) whose errors are correlated in
  /// time alike: rho = exp(-dt / this) between two accepted ones [s], 0: independent. The walls
  /// that one fix aligns to are off the model (or the depth is biased) the same way at the next
  /// frame. The smoother (and batch) fuses a fix with what the last one's error does not explain
  /// (CorrelatedPartialAbsolutePoseFactor) where the last one observed its directions; the other
  /// fusers take no partial poses.
  double partial_correlation_time_s = 0.0;
  /// Keep every estimate for Trajectory(). A long-running navigation stack that only reads
  /// Latest() sets this to false, so memory stays bounded.
  bool keep_trajectory = true;
  /// An IMU: the smoother (and batch) add velocity and bias states and preintegrated IMU factors.
  /// The filters and reset do not use it (yet).
  ImuOptions imu;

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
