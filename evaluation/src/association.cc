// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/evaluation/association.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "mbfuse/common/stamp_association.h"

namespace mbfuse {
namespace {

std::vector<int64_t> Stamps(const std::vector<StampedPose>& poses) {
  std::vector<int64_t> stamps;
  stamps.reserve(poses.size());
  for (const StampedPose& pose : poses) stamps.push_back(pose.t_ns);
  return stamps;
}

}  // namespace

AssociatedPoses AssociateWithTruth(const std::vector<StampedPose>& estimate,
                                   const std::vector<StampedPose>& truth,
                                   int64_t max_difference_ns) {
  AssociatedPoses pairs;
  for (const auto& [i, j] : AssociateStamps(Stamps(estimate), Stamps(truth), max_difference_ns)) {
    pairs.estimate.push_back(estimate[i]);
    StampedPose restamped = truth[j];
    restamped.t_ns = estimate[i].t_ns;
    pairs.truth.push_back(restamped);
  }
  return pairs;
}

std::optional<PoseError> ErrorAgainstTruth(const StampedPose& estimate,
                                           const std::vector<StampedPose>& truth,
                                           int64_t max_difference_ns) {
  const AssociatedPoses pair = AssociateWithTruth({estimate}, truth, max_difference_ns);
  if (pair.truth.empty())
    return std::nullopt;
  const Pose3& true_pose = pair.truth[0].T_M_C;
  PoseError error;
  error.position_m = (estimate.T_M_C.translation() - true_pose.translation()).norm();
  error.rotation_deg =
      estimate.T_M_C.rotation().angularDistance(true_pose.rotation()) * 180.0 / M_PI;
  error.tangent = PoseMinus(true_pose, estimate.T_M_C);
  return error;
}

TrajectoryChange ChangeBetween(const std::vector<StampedPose>& a,
                               const std::vector<StampedPose>& b,
                               int64_t before_ns) {
  std::map<int64_t, const StampedPose*> by_stamp;
  for (const StampedPose& pose : b) by_stamp[pose.t_ns] = &pose;
  TrajectoryChange change;
  for (const StampedPose& pose : a) {
    const auto other = by_stamp.find(pose.t_ns);
    if (pose.t_ns >= before_ns || other == by_stamp.end())
      continue;
    ++change.compared;
    change.max_position_m =
        std::max(change.max_position_m,
                 (pose.T_M_C.translation() - other->second->T_M_C.translation()).norm());
  }
  return change;
}

}  // namespace mbfuse
