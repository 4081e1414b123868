// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/model_only_fuser.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "mbfuse/estimator/validation.h"

namespace mbfuse {

ModelOnlyFuser::ModelOnlyFuser(const FuserOptions& options) : options_(options) {
  std::string why;
  if (!options.IsValid(&why))
    throw std::invalid_argument("FuserOptions: " + why);
}

void ModelOnlyFuser::AddOdometry(const RelativePose& odometry_in) {
  // Refused the same way as in every mode, though unused: a caller's bug shows in any mode.
  const RelativePose odometry = ValidatedRelativePose(odometry_in);
  if (last_odometry_t_ns_)
    CheckChainsFrom(odometry, *last_odometry_t_ns_);
  last_odometry_t_ns_ = odometry.t_to_ns;
  ++diagnostics_.odometry_received;
}

Verdict ModelOnlyFuser::AddAbsolute(const AbsolutePose& measurement_in) {
  const AbsolutePose measurement = ValidatedAbsolutePose(measurement_in);
  ++diagnostics_.absolute_received;
  ++diagnostics_.absolute_accepted;
  const bool first = trajectory_.empty();
  Insert(measurement.t_ns, measurement.T_M_C, measurement.covariance);
  return first ? Verdict::kInitialized : Verdict::kAccepted;
}

void ModelOnlyFuser::SetPose(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) {
  const Pose3 pose = ValidatedPose(T_M_C, covariance, "SetPose");
  Reset();
  Insert(t_ns, pose, covariance);
}

void ModelOnlyFuser::Reset() {
  trajectory_.clear();
  last_odometry_t_ns_.reset();
}

std::optional<PoseEstimate> ModelOnlyFuser::Latest() const {
  if (trajectory_.empty())
    return std::nullopt;
  return trajectory_.back();
}

std::vector<PoseEstimate> ModelOnlyFuser::Trajectory() const { return trajectory_; }

void ModelOnlyFuser::Insert(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) {
  const PoseEstimate estimate =
      EstimateWithBody(t_ns, T_M_C, covariance, options_.T_B_C, EstimateStatus::kFused);
  const auto at = std::lower_bound(
      trajectory_.begin(), trajectory_.end(), t_ns, [](const PoseEstimate& e, int64_t t) {
        return e.t_ns < t;
      });
  if (at != trajectory_.end() && at->t_ns == t_ns) {
    *at = estimate;
  } else {
    trajectory_.insert(at, estimate);
  }
}

}  // namespace mbfuse
