// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/validation.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "mbfuse/factors/sqrt_information.h"

namespace mbfuse {

Pose3 ValidatedPose(const Pose3& pose, const Matrix6d& covariance, const char* what) {
  if (!pose.ToVector().allFinite()) {
    throw std::invalid_argument(std::string(what) + ": pose has NaN or infinite values");
  }
  const double norm = pose.rotation().norm();
  if (std::abs(norm - 1.0) > 1e-3) {
    throw std::invalid_argument(std::string(what) + ": quaternion norm is " + std::to_string(norm) +
                                ", not 1");
  }
  std::string why;
  if (!IsValidCovariance(covariance, &why)) {
    throw std::invalid_argument(std::string(what) + ": " + why);
  }
  Pose3 normalized = pose;
  normalized.Normalize();
  return normalized;
}

RelativePose ValidatedRelativePose(const RelativePose& odometry) {
  if (odometry.t_to_ns <= odometry.t_from_ns) {
    throw std::invalid_argument("relative pose: t_to_ns (" + std::to_string(odometry.t_to_ns) +
                                ") must be after t_from_ns (" + std::to_string(odometry.t_from_ns) +
                                ")");
  }
  RelativePose valid = odometry;
  valid.T_from_to = ValidatedPose(odometry.T_from_to, odometry.covariance, "relative pose");
  return valid;
}

AbsolutePose ValidatedAbsolutePose(const AbsolutePose& measurement) {
  if (!std::isfinite(measurement.quality)) {
    throw std::invalid_argument("absolute pose: quality is not finite");
  }
  AbsolutePose valid = measurement;
  valid.T_M_C = ValidatedPose(measurement.T_M_C, measurement.covariance, "absolute pose");
  return valid;
}

void CheckChainsFrom(const RelativePose& odometry, int64_t previous_t_to_ns) {
  if (odometry.t_from_ns != previous_t_to_ns) {
    throw std::invalid_argument("odometry from t=" + std::to_string(odometry.t_from_ns) +
                                " ns does not chain from the previous one ending at t=" +
                                std::to_string(previous_t_to_ns) + " ns");
  }
}

}  // namespace mbfuse
