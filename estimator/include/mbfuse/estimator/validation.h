// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "mbfuse/estimator/types.h"

namespace mbfuse {

/// Checks a measurement and returns it with its quaternion normalised.
/// @throws std::invalid_argument naming the problem: non-finite values, a quaternion whose norm
///   is not 1 (to 1e-3), a covariance that is not symmetric positive definite, t_to <= t_from.
RelativePose ValidatedRelativePose(const RelativePose& odometry);
AbsolutePose ValidatedAbsolutePose(const AbsolutePose& measurement);
/// Throws std::invalid_argument unless `odometry` starts where the previous one ended
/// (`previous_t_to_ns`), the chaining rule every mode applies to the odometry it is given.
void CheckChainsFrom(const RelativePose& odometry, int64_t previous_t_to_ns);
/// Same checks for a pose and its covariance; `what` names them in the message.
Pose3 ValidatedPose(const Pose3& pose, const Matrix6d& covariance, const char* what);

}  // namespace mbfuse
