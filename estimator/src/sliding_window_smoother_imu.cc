// SPDX-License-Identifier: BSD-3-Clause
// The smoother's IMU (docs/estimator.md, "The IMU"): readings, the link from one state to the
// next, states made by the IMU alone, the newest state fused without a solve, motion blocks out.
#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "inertial_link.h"
#include "mbfuse/estimator/sliding_window_smoother.h"
#include "mbfuse/factors/motion_state_factors.h"
#include "smoother_blocks.h"

namespace mbfuse {

using smoother_blocks::BlockOf;
using smoother_blocks::InitialMotionSigmas;
using smoother_blocks::kStateTangentSize;
using smoother_blocks::MotionSqrtInformation;
using smoother_blocks::PoseOf;
using smoother_blocks::VectorOf;

void SlidingWindowSmoother::DoImu(const ImuSample& sample) {
  // Before initialisation, keep what the replayed odometry may need.
  const int64_t keep_from = states_.empty()
                                ? sample.t_ns - static_cast<int64_t>(options().history_s * 1e9)
                                : states_.back().t_ns;
  internal::KeepImuReading(sample, keep_from, &imu_);
}

bool SlidingWindowSmoother::ImuCoversStep(int64_t t_from_ns, int64_t t_to_ns) const {
  return ImuCovers(imu_, t_from_ns, t_to_ns, static_cast<int64_t>(options().imu.max_gap_s * 1e9));
}

SlidingWindowSmoother::Factor SlidingWindowSmoother::InitialMotionPrior(
    int64_t t_ns, const Vector9d& mean) const {
  Factor prior;
  prior.cost = MotionStatePriorFactor::Create(
      mean, MotionSqrtInformation(InitialMotionSigmas(options().imu)));
  prior.motion_stamps = {t_ns};
  return prior;
}

bool SlidingWindowSmoother::DoInertialState(int64_t t_ns) {
  if (!ImuCoversStep(states_.back().t_ns, t_ns)) {
    return false;
  }
  State next;
  std::vector<Factor> factors;
  factors.push_back(MotionLink(states_.back(), t_ns, &next));
  next.t_ns = t_ns;
  // The IMU factor alone joins the new state, at its prediction: nothing in the window moves, so
  // no solve; its covariance propagates (the window's, computed again, where that fails).
  const bool updated = UpdateNewestState(factors, states_.back(), &next);
  next.filtered_covariance = latest_covariance_;
  AppendState(next, std::move(factors), !updated);
  return true;
}

SlidingWindowSmoother::Factor SlidingWindowSmoother::MotionLink(const State& from,
                                                                int64_t t_to_ns,
                                                                State* next) {
  internal::InertialLink inertial = internal::LinkThroughImu(
      imu_, options().imu, from.t_ns, PoseOf(from.x), VectorOf(from.motion), t_to_ns);
  Factor link;
  link.motion_stamps = {from.t_ns, t_to_ns};
  if (inertial.preintegration) {
    ++mutable_diagnostics().imu_steps;
    link.stamps = {from.t_ns, t_to_ns};
  } else {
    ++mutable_diagnostics().imu_gaps;
  }
  link.cost = std::move(inertial.cost);
  next->x = BlockOf(inertial.T_M_C_to);
  next->motion = BlockOf(inertial.motion_to);
  return link;
}

std::optional<Vector9d> SlidingWindowSmoother::Motion(int64_t t_ns) const {
  const int index = StateIndex(t_ns);
  if (!has_imu() || index < 0) {
    return std::nullopt;
  }
  return VectorOf(states_[index].motion);
}

std::optional<MotionEstimate> SlidingWindowSmoother::LatestMotion() const {
  if (!has_imu() || states_.empty()) {
    return std::nullopt;
  }
  const State& newest = states_.back();
  std::optional<Matrix9d> covariance;
  if (latest_state_covariance_) {
    covariance = latest_state_covariance_->bottomRightCorner<kMotionSize, kMotionSize>();
  } else {
    covariance = MotionCovariance(newest.t_ns);
  }
  if (!covariance) {
    return std::nullopt;
  }
  return smoother_blocks::MotionEstimateOf(newest.t_ns, VectorOf(newest.motion), *covariance);
}

std::optional<Matrix9d> SlidingWindowSmoother::MotionCovariance(int64_t t_ns) const {
  const int index = StateIndex(t_ns);
  if (!has_imu() || index < 0) {
    return std::nullopt;
  }
  const std::optional<internal::Linearization> linearization = LinearizeWindow();
  if (!linearization) {
    return std::nullopt;
  }
  const auto first = static_cast<Eigen::Index>(kPoseTangentSize * states_.size() +
                                               kMotionSize * static_cast<std::size_t>(index));
  const std::optional<Eigen::MatrixXd> covariance =
      internal::MarginalCovarianceOfColumns(*linearization, {{first, kMotionSize}});
  if (!covariance) {
    return std::nullopt;
  }
  return Matrix9d(*covariance);
}

bool SlidingWindowSmoother::UpdateNewestState(const std::vector<Factor>& links,
                                              const State& from,
                                              State* next) {
  // The links touch only `from` and the new state: with the older states summarised by the
  // newest one's joint covariance, the new state's estimate and marginal in the linearised window
  // (the older states would move too in a solve; the next solve moves them).
  if (!latest_state_covariance_) {
    return false;
  }
  std::vector<internal::ResidualTerm> terms;
  for (const Factor& link : links) {
    internal::ResidualTerm term{link.cost.get(), nullptr, {}, {}};
    for (const int64_t t_ns : link.stamps) term.poses.push_back(t_ns == from.t_ns ? 0 : 1);
    for (const int64_t t_ns : link.motion_stamps) term.motions.push_back(t_ns == from.t_ns ? 0 : 1);
    terms.push_back(term);
  }
  const std::optional<internal::LinkedState> linked = internal::FuseThroughLinks(
      terms, from.x, from.motion, *latest_state_covariance_, next->x, next->motion, true);
  if (!linked) {
    return false;
  }
  next->x = BlockOf(linked->T_M_C);
  next->motion = BlockOf(linked->motion);
  SetNewestStateCovariance(linked->covariance);
  newest_pair_covariance_ = linked->pair_covariance;
  return true;
}

namespace {

/// P - P A^T (A P A^T + I)^-1 A P: the Kalman update of P by a whitened factor with Jacobian A;
/// nullopt where it cannot be made.
std::optional<Eigen::MatrixXd> FoldedCovariance(const Eigen::MatrixXd& P,
                                                const Eigen::MatrixXd& A) {
  const Eigen::LLT<Eigen::MatrixXd> innovation(A * P * A.transpose() +
                                               Eigen::MatrixXd::Identity(A.rows(), A.rows()));
  if (innovation.info() != Eigen::Success) {
    return std::nullopt;
  }
  const Eigen::MatrixXd PAt = P * A.transpose();
  Eigen::MatrixXd updated = P - PAt * innovation.solve(PAt.transpose());
  updated = 0.5 * (updated + updated.transpose()).eval();
  if (!updated.allFinite()) {
    return std::nullopt;
  }
  return updated;
}

}  // namespace

bool SlidingWindowSmoother::FoldIntoNewestCovariance(const Factor& factor) {
  // A factor on the newest pose alone adds A^T A (A: its whitened Jacobian) to the window's
  // information at that state only, so the newest state's marginal becomes (P^-1 + A^T A)^-1,
  // exactly in the linearised window: a Kalman update of the 15 x 15 P instead of a factorisation
  // of the window. A factor on the two newest poses (a correlated absolute pose) updates their
  // joint marginal, known since the newest was linked to the one before, in the same way. The
  // solve moves the point the window is linearised at, a second-order change that the window's
  // own covariance, taken again every kMaxCovarianceFolds folds, bounds.
  constexpr int kMaxCovarianceFolds = 10;
  if (!has_imu() || !latest_state_covariance_ || !factor.motion_stamps.empty() ||
      covariance_folds_ >= kMaxCovarianceFolds) {
    return false;
  }
  const bool on_newest_pose = factor.stamps.size() == 1 && factor.stamps[0] == states_.back().t_ns;
  const bool on_newest_pair = factor.stamps.size() == 2 && states_.size() >= 2 &&
                              newest_pair_covariance_ &&
                              factor.stamps[0] == states_[states_.size() - 2].t_ns &&
                              factor.stamps[1] == states_.back().t_ns;
  if (!on_newest_pose && !on_newest_pair) {
    return false;
  }
  internal::ResidualTerm term{factor.cost.get(), factor.robust ? loss_.get() : nullptr, {}, {}};
  std::vector<internal::PoseBlock> values;
  for (std::size_t i = 0; i < factor.stamps.size(); ++i) {
    term.poses.push_back(static_cast<int>(i));
    values.push_back(states_[StateIndex(factor.stamps[i])].x);
  }
  const std::optional<internal::Linearization> linearization =
      internal::Linearize({term}, values, {});
  if (!linearization) {
    return false;
  }
  // Columns over the states' tangents (pose, then motion, per state): the factor's are poses'.
  const Eigen::MatrixXd J(linearization->J);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(J.rows(), kStateTangentSize * values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    A.middleCols(kStateTangentSize * i, kPoseTangentSize) =
        J.middleCols(kPoseTangentSize * i, kPoseTangentSize);
  }
  const std::optional<Eigen::MatrixXd> updated =
      FoldedCovariance(on_newest_pose ? *latest_state_covariance_ : *newest_pair_covariance_, A);
  if (!updated) {
    return false;
  }
  SetNewestStateCovariance(updated->bottomRightCorner(kStateTangentSize, kStateTangentSize));
  if (on_newest_pair) {
    newest_pair_covariance_ = *updated;
  }
  states_.back().filtered_covariance = latest_covariance_;
  ++covariance_folds_;
  ++mutable_diagnostics().covariance_folds;
  return true;
}

}  // namespace mbfuse
