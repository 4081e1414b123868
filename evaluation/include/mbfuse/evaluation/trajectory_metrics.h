// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <vector>

#include "mbfuse/common/stamped_pose.h"

namespace mbfuse {

/// Errors of an estimated trajectory against ground truth, matched by exact stamp (no alignment:
/// both are in the model frame). Estimates with no ground truth at their stamp are skipped.
struct TrajectoryErrors {
  int matched = 0;
  double ate_rmse_m = 0.0;         ///< RMS of position errors.
  double ate_max_m = 0.0;          ///< Largest position error.
  double ate_median_m = 0.0;       ///< Median position error (the middle two's mean if even).
  double rotation_rmse_deg = 0.0;  ///< RMS of rotation errors.
  /// Relative pose error between consecutive matched estimates: translation RMS and rotation RMS.
  double rpe_trans_rmse_m = 0.0;
  double rpe_rot_rmse_deg = 0.0;
  /// Largest spurious step: max over consecutive estimates of |dp_est - dp_truth| (what the
  /// estimate moved that the camera did not), metres.
  double max_jump_m = 0.0;
  /// Mean normalised estimation error squared, e^T P^-1 e with e = truth [-] estimate (6-DoF;
  /// consistent estimates give 6). 0 when no estimate has a positive definite covariance.
  double nees_mean = 0.0;
  int nees_count = 0;
  /// Estimates more than kConfidentlyWrongM off and outside their own 99.9 % ellipsoid (NEES
  /// above chi-squared(6)'s 99.9 % point): what a navigation stack would trust and be misled by.
  int confidently_wrong = 0;
};

inline constexpr double kConfidentlyWrongM = 0.10;
inline constexpr double kChiSquared6Quantile999 = 22.4577;

/// A tracker pose called valid that is wrong: more than 10 cm or 5 degrees from the truth (the
/// tracker benchmark's and report.json's false-valid frames).
inline bool IsFalseValid(double position_error_m, double rotation_error_deg) {
  return position_error_m > 0.10 || rotation_error_deg > 5.0;
}

TrajectoryErrors CompareTrajectories(const std::vector<StampedPose>& estimate,
                                     const std::vector<StampedPose>& groundtruth);

/// e^T P^-1 e for e = truth [-] estimate; negative if P is not positive definite.
double Nees(const Pose3& truth, const Pose3& estimate, const Matrix6d& covariance);
/// e^T P^-1 e for an error already in the estimate's tangent space; negative if P is not
/// positive definite.
double Nees(const Vector6d& error, const Matrix6d& covariance);

}  // namespace mbfuse
