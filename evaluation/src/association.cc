// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/evaluation/association.h"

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

}  // namespace mbfuse
