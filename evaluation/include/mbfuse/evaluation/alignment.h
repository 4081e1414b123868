// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <vector>

#include "mbfuse/common/stamped_pose.h"

namespace mbfuse {

/// The rigid motion T (no scale) that best maps the estimate's positions onto the truth's, in the
/// least-squares sense (Horn / Umeyama): T * estimate[i] ~ truth[i], pairs by index (as
/// AssociateWithTruth gives them). For odometry, whose frame is arbitrary, and evo's `--align`.
/// @throws std::invalid_argument if the lists differ in length or hold fewer than 3 pairs.
Pose3 AlignRigid(const std::vector<StampedPose>& estimate, const std::vector<StampedPose>& truth);

/// T applied to every pose of `poses` (covariances moved with the rotation).
std::vector<StampedPose> Transformed(const Pose3& T, std::vector<StampedPose> poses);

}  // namespace mbfuse
