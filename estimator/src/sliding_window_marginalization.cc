// SPDX-License-Identifier: BSD-3-Clause
// The smoother's marginalisation (docs/estimator.md, "Marginalisation"): the oldest state and its
// motion block out of the window into a square-root prior on their blanket.
#include <algorithm>

#include "mbfuse/estimator/sliding_window_smoother.h"
#include "mbfuse/factors/marginalization_prior_factor.h"
#include "smoother_blocks.h"

namespace mbfuse {

using smoother_blocks::PoseOf;
using smoother_blocks::VectorOf;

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

std::optional<std::vector<SlidingWindowSmoother::Factor>> SlidingWindowSmoother::MarginalPriors(
    const std::vector<const Factor*>& touching) {
  const int64_t oldest = states_.front().t_ns;
  std::vector<const std::vector<int64_t>*> pose_lists;
  std::vector<const std::vector<int64_t>*> motion_lists;
  for (const Factor* factor : touching) {
    pose_lists.push_back(&factor->stamps);
    motion_lists.push_back(&factor->motion_stamps);
  }
  std::vector<int64_t> order = EliminationOrder(oldest, pose_lists);
  if (order.empty()) {
    order = {oldest};
  }
  const std::vector<int64_t> motion_order =
      has_imu() ? EliminationOrder(oldest, motion_lists) : std::vector<int64_t>();
  std::vector<Factor> priors;
  if (order.size() + motion_order.size() <= (has_imu() ? 2U : 1U)) {
    return priors;  // The factors name the leaving state only: nothing to pass on.
  }
  std::vector<internal::PoseBlock> values;
  values.reserve(order.size());
  for (const int64_t t_ns : order) {
    values.push_back(states_[StateIndex(t_ns)].x);
  }
  const std::vector<internal::MotionBlock> motion_values = MotionValues(motion_order);
  const std::optional<internal::Linearization> linearization =
      internal::Linearize(Terms(touching, order, motion_order), values, motion_values);
  if (!linearization) {
    return std::nullopt;
  }
  const auto pose_columns = static_cast<Eigen::Index>(kPoseTangentSize * order.size());
  const internal::SquareRootPrior marginal = internal::MarginalizeLinearSystem(
      OldestColumnsFirst(Eigen::MatrixXd(linearization->J), pose_columns),
      linearization->r,
      kPoseTangentSize + (motion_order.empty() ? 0 : kMotionSize),
      smoother_.marginalization_rank_tolerance);
  mutable_diagnostics().marginalization_prior_rank = marginal.rank;
  if (marginal.rank == 0) {
    return priors;
  }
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
  return priors;
}

void SlidingWindowSmoother::MarginalizeOldest() {
  const State oldest = states_.front();
  std::vector<const Factor*> touching;
  for (const Factor& factor : factors_) {
    if (Touches(factor.stamps, oldest.t_ns) || Touches(factor.motion_stamps, oldest.t_ns)) {
      touching.push_back(&factor);
    }
  }
  std::optional<std::vector<Factor>> priors = MarginalPriors(touching);
  if (!priors) {
    // A factor that cannot be evaluated here says nothing: marginalise the others, so that what
    // they knew (the earlier prior among them) is passed on, and counted once. (Keeping the next
    // state's filtered covariance instead would drop the earlier prior and count twice what the
    // window still holds.)
    std::vector<const Factor*> evaluable;
    for (const Factor* factor : touching) {
      if (LinearizeAlone(*factor)) {
        evaluable.push_back(factor);
      } else {
        ++mutable_diagnostics().marginalization_dropped_factors;
      }
    }
    priors = MarginalPriors(evaluable);
  }
  std::vector<Factor> kept;
  for (Factor& factor : factors_) {
    if (std::find(touching.begin(), touching.end(), &factor) == touching.end()) {
      kept.push_back(std::move(factor));
    }
  }
  if (priors) {
    for (Factor& prior : *priors) {
      kept.push_back(std::move(prior));
    }
  }
  factors_ = std::move(kept);
  if (options().keep_trajectory) {
    history_.push_back(MakeEstimate(oldest.t_ns, PoseOf(oldest.x), oldest.filtered_covariance));
  }
  states_.pop_front();
}

}  // namespace mbfuse
