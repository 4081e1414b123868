// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/evaluation/trajectory_metrics.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>

#include "mbfuse/common/statistics.h"

namespace mbfuse {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double Rms(double sum_sq, int n) { return n > 0 ? std::sqrt(sum_sq / n) : 0.0; }

}  // namespace

double Nees(const Vector6d& error, const Matrix6d& covariance) {
  const Eigen::LLT<Matrix6d> llt(covariance);
  if (llt.info() != Eigen::Success) {
    return -1.0;
  }
  return error.dot(llt.solve(error));
}

double Nees(const Pose3& truth, const Pose3& estimate, const Matrix6d& covariance) {
  return Nees(PoseMinus(truth, estimate), covariance);
}

TrajectoryErrors CompareTrajectories(const std::vector<StampedPose>& estimate,
                                     const std::vector<StampedPose>& groundtruth) {
  TrajectoryErrors errors;
  double ate_sq = 0.0;
  double rot_sq = 0.0;
  double rpe_t_sq = 0.0;
  double rpe_r_sq = 0.0;
  double nees_sum = 0.0;
  int rpe_count = 0;
  std::vector<double> position_errors;
  const StampedPose* previous_estimate = nullptr;
  const StampedPose* previous_truth = nullptr;
  for (const StampedPose& est : estimate) {
    const auto it = std::lower_bound(
        groundtruth.begin(), groundtruth.end(), est.t_ns, [](const StampedPose& gt, int64_t t) {
          return gt.t_ns < t;
        });
    if (it == groundtruth.end() || it->t_ns != est.t_ns) {
      continue;
    }
    const StampedPose& gt = *it;
    ++errors.matched;
    const double position_error = (est.T_M_C.translation() - gt.T_M_C.translation()).norm();
    ate_sq += position_error * position_error;
    position_errors.push_back(position_error);
    errors.ate_max_m = std::max(errors.ate_max_m, position_error);
    const double rotation_error =
        LogSO3<double>(gt.T_M_C.rotation().conjugate() * est.T_M_C.rotation()).norm();
    rot_sq += rotation_error * rotation_error;
    const double nees = Nees(gt.T_M_C, est.T_M_C, est.covariance);
    if (nees >= 0.0) {
      nees_sum += nees;
      ++errors.nees_count;
    }
    errors.confidently_wrong +=
        position_error > kConfidentlyWrongM && (nees < 0.0 || nees > kChiSquared6Quantile999);
    if (previous_estimate != nullptr) {
      const Pose3 rel_est = previous_estimate->T_M_C.Inverse() * est.T_M_C;
      const Pose3 rel_gt = previous_truth->T_M_C.Inverse() * gt.T_M_C;
      const Pose3 rel_error = rel_gt.Inverse() * rel_est;
      rpe_t_sq += rel_error.translation().squaredNorm();
      rpe_r_sq += std::pow(LogSO3<double>(rel_error.rotation()).norm(), 2);
      ++rpe_count;
      const Eigen::Vector3d step_est =
          est.T_M_C.translation() - previous_estimate->T_M_C.translation();
      const Eigen::Vector3d step_gt = gt.T_M_C.translation() - previous_truth->T_M_C.translation();
      errors.max_jump_m = std::max(errors.max_jump_m, (step_est - step_gt).norm());
    }
    previous_estimate = &est;
    previous_truth = &gt;
  }
  errors.ate_rmse_m = Rms(ate_sq, errors.matched);
  errors.ate_median_m = Percentile(position_errors, 50.0);  // The middle two's mean if even.
  errors.rotation_rmse_deg = Rms(rot_sq, errors.matched) * kRadToDeg;
  errors.rpe_trans_rmse_m = Rms(rpe_t_sq, rpe_count);
  errors.rpe_rot_rmse_deg = Rms(rpe_r_sq, rpe_count) * kRadToDeg;
  errors.nees_mean = errors.nees_count > 0 ? nees_sum / errors.nees_count : 0.0;
  return errors;
}

}  // namespace mbfuse
