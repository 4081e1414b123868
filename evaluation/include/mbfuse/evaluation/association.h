// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <optional>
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

/// How far one estimate is from the ground truth at its stamp.
struct PoseError {
  double position_m = 0.0;
  double rotation_deg = 0.0;
  Vector6d tangent = Vector6d::Zero();  ///< PoseMinus(truth, estimate): for a NEES.
};

/// The estimate's error against the truth AssociateWithTruth pairs with it; nullopt when no
/// truth is within max_difference_ns.
std::optional<PoseError> ErrorAgainstTruth(const StampedPose& estimate,
                                           const std::vector<StampedPose>& truth,
                                           int64_t max_difference_ns);

/// How much two runs' estimates of the same frames differ: over the stamps before `before_ns`
/// that both trajectories hold, the largest distance between their positions.
struct TrajectoryChange {
  double max_position_m = 0.0;
  int compared = 0;  ///< Stamps held by both.
};
TrajectoryChange ChangeBetween(const std::vector<StampedPose>& a,
                               const std::vector<StampedPose>& b,
                               int64_t before_ns);

}  // namespace mbfuse
