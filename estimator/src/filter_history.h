// SPDX-License-Identifier: BSD-3-Clause
#pragma once

// What the recursive filters (FilterFuser, InertialFilterFuser) do alike: an absolute pose's
// innovation, and their history of steps (the window of history_s, a late pose's step, each step's
// poses in stamp order, the trajectory's tail rewritten).
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "mbfuse/estimator/types.h"
#include "mbfuse/factors/pose3.h"

namespace mbfuse::filter_history {

/// The residual of an absolute pose and its Jacobian with respect to the pose's tangent:
/// e = x [-] z = [t - t_z; Log(R_z^T R)], and with R = R Exp(d_theta) the rotation part moves by
/// J_r^-1(e_theta) d_theta (RightJacobianInverseSO3).
struct AbsoluteInnovation {
  Vector6d e;
  Matrix6d H;
  Matrix6d S;  ///< H P H^T + Sigma_z.
};

/// `P`: the pose's covariance.
inline AbsoluteInnovation Innovation(const AbsolutePose& measurement,
                                     const Pose3& x,
                                     const Matrix6d& P) {
  AbsoluteInnovation innovation;
  innovation.e = PoseMinus(x, measurement.T_M_C);
  innovation.H.setIdentity();
  innovation.H.bottomRightCorner<3, 3>() = RightJacobianInverseSO3(innovation.e.tail<3>());
  innovation.S = innovation.H * P * innovation.H.transpose() + measurement.covariance;
  innovation.S = 0.5 * (innovation.S + innovation.S.transpose()).eval();
  return innovation;
}

/// Drops the oldest steps while they are more than history_s older than the newest.
template <typename Steps>
void KeepHistory(double history_s, Steps* steps) {
  const auto history_ns = static_cast<int64_t>(history_s * 1e9);
  while (steps->size() > 1 && steps->front().t_ns < steps->back().t_ns - history_ns) {
    steps->pop_front();
  }
}

/// The estimate of every step, oldest first.
template <typename Steps, typename EstimateOf>
std::vector<PoseEstimate> Estimates(const Steps& steps, const EstimateOf& estimate_of) {
  std::vector<PoseEstimate> estimates;
  estimates.reserve(steps.size());
  for (const auto& step : steps) {
    estimates.push_back(estimate_of(step));
  }
  return estimates;
}

/// `trajectory` ends with the stored steps: rewrites those from first_changed_step on.
template <typename Steps, typename EstimateOf>
void RewriteTail(const Steps& steps,
                 std::size_t first_changed_step,
                 const EstimateOf& estimate_of,
                 std::vector<PoseEstimate>* trajectory) {
  const int64_t first_changed_t_ns = steps[first_changed_step].t_ns;
  while (!trajectory->empty() && trajectory->back().t_ns >= first_changed_t_ns) {
    trajectory->pop_back();
  }
  for (std::size_t i = first_changed_step; i < steps.size(); ++i) {
    trajectory->push_back(estimate_of(steps[i]));
  }
}

/// The index of the step nearest t_ns (steps sorted by time, at least one; the earlier on a tie).
template <typename Steps>
std::size_t NearestStep(const Steps& steps, int64_t t_ns) {
  std::size_t k = 0;
  for (std::size_t i = 1; i < steps.size(); ++i) {
    if (std::abs(steps[i].t_ns - t_ns) < std::abs(steps[k].t_ns - t_ns)) {
      k = i;
    }
  }
  return k;
}

/// Inserts a pose in stamp order; among equal stamps, in arrival order.
inline void InsertByStamp(const AbsolutePose& measurement, std::vector<AbsolutePose>* applied) {
  const auto position =
      std::upper_bound(applied->begin(),
                       applied->end(),
                       measurement.t_ns,
                       [](int64_t t_ns, const AbsolutePose& other) { return t_ns < other.t_ns; });
  applied->insert(position, measurement);
}

}  // namespace mbfuse::filter_history
