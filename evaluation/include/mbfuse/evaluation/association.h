// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <vector>

#include "mbfuse/common/stamped_pose.h"

namespace mbfuse {

/// Estimates paired with ground truth: estimate[i] and truth[i] belong together, and truth[i] is
/// re-stamped to estimate[i]'s stamp (so CompareTrajectories matches them exactly).
struct AssociatedPoses {
  std::vector<StampedPose> estimate;
  std::vector<StampedPose> truth;
};

/// Pairs each estimate with a ground-truth pose closer in time than max_difference_ns, by
/// AssociateStamps (closest pairs first, each pose used once: TUM's associate.py, what evo
/// does). Exact for synthetic sequences; the nearest mocap sample for real TUM ones. Estimates
/// without a partner are dropped; the pairs come in the estimates' order.
AssociatedPoses AssociateWithTruth(const std::vector<StampedPose>& estimate,
                                   const std::vector<StampedPose>& truth,
                                   int64_t max_difference_ns);

}  // namespace mbfuse
