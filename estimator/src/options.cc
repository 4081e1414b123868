// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/options.h"

#include <cmath>

namespace mbfuse {
namespace {

bool Fail(std::string* why, const std::string& reason) {
  if (why != nullptr) {
    *why = reason;
  }
  return false;
}

}  // namespace

bool FuserOptions::IsValid(std::string* why) const {
  const Eigen::Matrix<double, kPoseSize, 1> extrinsic = T_B_C.ToVector();
  if (!extrinsic.allFinite() || std::abs(T_B_C.rotation().norm() - 1.0) > 1e-6) {
    return Fail(why, "T_B_C must be finite with a unit quaternion");
  }
  if (!(gate_quantile > 0.0 && gate_quantile <= 1.0)) {
    return Fail(why, "gate_quantile must be in (0, 1]");
  }
  if (!(fused_timeout_s >= 0.0)) {
    return Fail(why, "fused_timeout_s must be >= 0");
  }
  if (max_deferred_absolute < 0) {
    return Fail(why, "max_deferred_absolute must be >= 0");
  }
  if (!(history_s >= 0.0)) {
    return Fail(why, "history_s must be >= 0");
  }
  if (!(absolute_correlation_time_s >= 0.0) || !std::isfinite(absolute_correlation_time_s)) {
    return Fail(why, "absolute_correlation_time_s must be finite and >= 0");
  }
  if (!(partial_correlation_time_s >= 0.0) || !std::isfinite(partial_correlation_time_s)) {
    return Fail(why, "partial_correlation_time_s must be finite and >= 0");
  }
  std::string imu_why;
  if (!imu.IsValid(&imu_why)) {
    return Fail(why, "imu: " + imu_why);
  }
  return true;
}

bool ImuOptions::IsValid(std::string* why) const {
  if (!enabled) {
    return true;
  }
  std::string noise_why;
  if (!noise.IsValid(&noise_why)) {
    return Fail(why, noise_why);
  }
  const Eigen::Matrix<double, kPoseSize, 1> extrinsic = T_C_I.ToVector();
  if (!extrinsic.allFinite() || std::abs(T_C_I.rotation().norm() - 1.0) > 1e-6) {
    return Fail(why, "T_C_I must be finite with a unit quaternion");
  }
  if (!std::isfinite(time_shift_s) || !(gravity_mps2 > 0.0) || !std::isfinite(gravity_mps2)) {
    return Fail(why, "time_shift_s must be finite and gravity_mps2 finite and > 0");
  }
  for (const double value : {initial_velocity_sigma_mps,
                             initial_gyro_bias_sigma,
                             initial_accel_bias_sigma,
                             max_gap_s,
                             velocity_change_sigma_mps,
                             initial_trust_region_radius,
                             min_cost_change}) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      return Fail(why,
                  "the initial sigmas, max_gap_s, velocity_change_sigma_mps, "
                  "initial_trust_region_radius and min_cost_change "
                  "must be > 0");
    }
  }
  return true;
}

ceres::Solver::Options DefaultSmootherSolverOptions() {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = 10;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  return options;
}

bool SmootherOptions::IsValid(std::string* why) const {
  if (window_size < 0 || window_size == 1) {
    return Fail(why, "window_size must be 0 (no bound) or >= 2");
  }
  if (!(window_duration_s >= 0.0)) {
    return Fail(why, "window_duration_s must be >= 0 (0: no bound)");
  }
  if (!std::isfinite(huber_threshold)) {
    return Fail(why, "huber_threshold must be finite");
  }
  if (!(marginalization_rank_tolerance >= 0.0 && marginalization_rank_tolerance < 1.0)) {
    return Fail(why, "marginalization_rank_tolerance must be in [0, 1)");
  }
  if (stamp_tolerance_ns < 0) {
    return Fail(why, "stamp_tolerance_ns must be >= 0");
  }
  std::string solver_why;
  if (!solver.IsValid(&solver_why)) {
    if (why != nullptr) {
      *why = "solver options: " + solver_why;
    }
    return false;
  }
  return true;
}

}  // namespace mbfuse
