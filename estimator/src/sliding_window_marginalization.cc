// SPDX-License-Identifier: BSD-3-Clause
// The smoother's marginalisation (docs/estimator.md, "Marginalisation"): the oldest state and its
// motion block out of the window into a square-root prior on their blanket.
#include <algorithm>

#include "mbfuse/estimator/sliding_window_smoother.h"
#include "mbfuse/factors/absolute_pose_factor.h"
#include "mbfuse/factors/marginalization_prior_factor.h"
#include "mbfuse/factors/sqrt_information.h"
#include "smoother_blocks.h"

namespace mbfuse {

using smoother_blocks::PoseOf;
using smoother_blocks::VectorOf;

std::vector<SlidingWindowSmoother::Factor> SlidingWindowSmoother::FallbackPriors() const {
  const State& next = states_[1];
  std::vector<Factor> priors(1);
  priors[0].cost = AbsolutePoseFactor::Create(
      PoseOf(next.x), SqrtInformationFromCovariance(next.filtered_covariance));
  priors[0].stamps = {next.t_ns};
  if (has_imu()) {
    priors.push_back(InitialMotionPrior(next.t_ns, VectorOf(next.motion)));
  }
  return priors;
}

namespace {

bool Touches(const std::vector<int64_t>& stamps, int64_t t_ns) {
  return std::find(stamps.begin(), stamps.end(), t_ns) != stamps.end();
}

// The oldest stamp first (its columns are eliminated), then every other stamp the factors name,
// sorted (the oldest stamp is the smallest); empty if none names any.
std::vector<int64_t> EliminationOrder(int64_t oldest,
                                      const std::vector<const std::vector<int64_t>*>& stamp_lists) {
  std::vector<int64_t> order;
  for (const std::vector<int64_t>* stamps : stamp_lists) {
    order.insert(order.end(), stamps->begin(), stamps->end());
  }
  if (order.empty()) {
    return order;
  }
  order.push_back(oldest);
  std::sort(order.begin(), order.end());
  order.erase(std::unique(order.begin(), order.end()), order.end());
  return order;
}

// Columns [pose 0, motion 0, other poses, other motions] of a system over [poses | motions].
Eigen::MatrixXd OldestColumnsFirst(const Eigen::MatrixXd& J, Eigen::Index pose_columns) {
  const Eigen::Index motion_columns = J.cols() - pose_columns;
  if (motion_columns == 0) {
    return J;
  }
  Eigen::MatrixXd reordered(J.rows(), J.cols());
  reordered << J.leftCols(kPoseTangentSize), J.middleCols(pose_columns, kMotionSize),
      J.middleCols(kPoseTangentSize, pose_columns - kPoseTangentSize),
      J.rightCols(motion_columns - kMotionSize);
  return reordered;
}

}  // namespace

void SlidingWindowSmoother::MarginalizeOldest() {
  const State oldest = states_.front();
  std::vector<const Factor*> touching;
  std::vector<const std::vector<int64_t>*> pose_lists;
  std::vector<const std::vector<int64_t>*> motion_lists;
  for (const Factor& factor : factors_) {
    if (Touches(factor.stamps, oldest.t_ns) || Touches(factor.motion_stamps, oldest.t_ns)) {
      touching.push_back(&factor);
      pose_lists.push_back(&factor.stamps);
      motion_lists.push_back(&factor.motion_stamps);
    }
  }
  std::vector<int64_t> order = EliminationOrder(oldest.t_ns, pose_lists);
  if (order.empty()) {
    order = {oldest.t_ns};
  }
  const std::vector<int64_t> motion_order =
      has_imu() ? EliminationOrder(oldest.t_ns, motion_lists) : std::vector<int64_t>();
  std::vector<internal::PoseBlock> values;
  values.reserve(order.size());
  for (const int64_t t_ns : order) {
    values.push_back(states_[StateIndex(t_ns)].x);
  }
  const std::vector<internal::MotionBlock> motion_values = MotionValues(motion_order);
  std::vector<Factor> priors;
  if (order.size() + motion_order.size() > (has_imu() ? 2U : 1U)) {
    const std::optional<internal::Linearization> linearization =
        internal::Linearize(Terms(touching, order, motion_order), values, motion_values);
    if (!linearization) {
      // Dropping the factors without a prior would leave the window without an anchor: keep what
      // the next state knew when it was the newest instead (it ignores what the leaving factors
      // said since, so it errs on the cautious side).
      ++mutable_diagnostics().marginalization_fallbacks;
      priors = FallbackPriors();
    } else {
      const auto pose_columns = static_cast<Eigen::Index>(kPoseTangentSize * order.size());
      const internal::SquareRootPrior marginal = internal::MarginalizeLinearSystem(
          OldestColumnsFirst(Eigen::MatrixXd(linearization->J), pose_columns),
          linearization->r,
          kPoseTangentSize + (motion_order.empty() ? 0 : kMotionSize),
          smoother_.marginalization_rank_tolerance);
      mutable_diagnostics().marginalization_prior_rank = marginal.rank;
      if (marginal.rank > 0) {
        std::vector<Pose3> linearization_points;
        for (std::size_t i = 1; i < order.size(); ++i) {
          linearization_points.push_back(PoseOf(values[i]));
        }
        std::vector<Vector9d> motion_points;
        for (std::size_t i = 1; i < motion_order.size(); ++i) {
          motion_points.push_back(VectorOf(motion_values[i]));
        }
        Factor prior;
        prior.cost = MarginalizationPriorFactor::Create(
            std::move(linearization_points), marginal.S, marginal.b, std::move(motion_points));
        prior.stamps.assign(order.begin() + 1, order.end());
        if (!motion_order.empty()) {
          prior.motion_stamps.assign(motion_order.begin() + 1, motion_order.end());
        }
        priors.push_back(std::move(prior));
      }
    }
  }
  std::vector<Factor> kept;
  for (Factor& factor : factors_) {
    if (std::find(touching.begin(), touching.end(), &factor) == touching.end()) {
      kept.push_back(std::move(factor));
    }
  }
  for (Factor& prior : priors) {
    kept.push_back(std::move(prior));
  }
  factors_ = std::move(kept);
  if (options().keep_trajectory) {
    history_.push_back(MakeEstimate(oldest.t_ns, PoseOf(oldest.x), oldest.filtered_covariance));
  }
  states_.pop_front();
}

}  // namespace mbfuse
