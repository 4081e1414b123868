// SPDX-License-Identifier: BSD-3-Clause
// The smoother's IMU (docs/estimator.md, "The IMU"): readings, the link from one state to the
// next, states made by the IMU alone, the newest state fused without a solve, motion blocks out.
#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

#include "mbfuse/estimator/sliding_window_smoother.h"
#include "mbfuse/factors/imu_factor.h"
#include "mbfuse/factors/motion_state_factors.h"
#include "smoother_blocks.h"

namespace mbfuse {

using smoother_blocks::BlockOf;
using smoother_blocks::InitialMotionSigmas;
using smoother_blocks::kStateTangentSize;
using smoother_blocks::MotionSigmas;
using smoother_blocks::MotionSqrtInformation;
using smoother_blocks::PoseOf;
using smoother_blocks::VectorOf;

void SlidingWindowSmoother::DoImu(const ImuSample& sample) {
  // Keep the last reading at or before the latest state (a step starts there) and all after it;
  // before initialisation, what the replayed odometry may need.
  const int64_t keep_from = states_.empty()
                                ? sample.t_ns - static_cast<int64_t>(options().history_s * 1e9)
                                : states_.back().t_ns;
  const auto first_after = std::upper_bound(
      imu_.begin(), imu_.end(), keep_from, [](int64_t t, const ImuSample& reading) {
        return t < reading.t_ns;
      });
  if (first_after - imu_.begin() > 1) {
    imu_.erase(imu_.begin(), first_after - 1);
  }
  imu_.push_back(sample);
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
  const ImuOptions& imu = options().imu;
  const Vector9d motion = VectorOf(from.motion);
  const Eigen::Vector3d gravity(0.0, 0.0, -imu.gravity_mps2);
  const double dt = static_cast<double>(t_to_ns - from.t_ns) * 1e-9;
  Factor link;
  link.motion_stamps = {from.t_ns, t_to_ns};
  next->x = from.x;
  next->motion = from.motion;
  Diagnostics& diagnostics = mutable_diagnostics();
  if (!ImuCoversStep(from.t_ns, t_to_ns)) {
    ++diagnostics.imu_gaps;
    link.cost = MotionStateChangeFactor::Create(
        MotionSqrtInformation(MotionSigmas(imu.velocity_change_sigma_mps,
                                           imu.noise.gyro_random_walk * std::sqrt(dt),
                                           imu.noise.accel_random_walk * std::sqrt(dt))));
    return link;
  }
  ++diagnostics.imu_steps;
  const ImuPreintegration preintegration = PreintegrateBetween(
      imu_, from.t_ns, t_to_ns, motion.segment<3>(3), motion.tail<3>(), imu.noise);
  Pose3 T_M_Ij;
  Eigen::Vector3d v_j;
  preintegration.Predict(PoseOf(from.x) * imu.T_C_I, motion.head<3>(), gravity, &T_M_Ij, &v_j);
  Pose3 T_M_Cj = T_M_Ij * imu.T_C_I.Inverse();
  T_M_Cj.Normalize();
  next->x = BlockOf(T_M_Cj);
  Vector9d predicted = motion;
  predicted.head<3>() = v_j;
  next->motion = BlockOf(predicted);
  link.stamps = {from.t_ns, t_to_ns};
  link.cost = ImuFactor::Create(preintegration, imu.T_C_I, gravity);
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
  MotionEstimate motion;
  motion.t_ns = newest.t_ns;
  const Vector9d m = VectorOf(newest.motion);
  motion.velocity_M = m.segment<3>(0);
  motion.gyro_bias = m.segment<3>(3);
  motion.accel_bias = m.segment<3>(6);
  if (latest_state_covariance_) {
    motion.covariance = latest_state_covariance_->bottomRightCorner<kMotionSize, kMotionSize>();
  } else if (const std::optional<Matrix9d> covariance = MotionCovariance(newest.t_ns)) {
    motion.covariance = *covariance;
  } else {
    return std::nullopt;
  }
  return motion;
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
  // The links touch only `from` and the new state, whose Jacobian A_j over them has full rank:
  // with r0 their residual at the prediction and the older states summarised by the newest one's
  // joint covariance P_i, the new state's estimate and marginal in the linearised window are
  //   W = (A_i P_i A_i^T + I)^-1,  P_j = (A_j^T W A_j)^-1,  dx_j = -P_j A_j^T W r0.
  // (The older states would move too in a solve; the next solve moves them.)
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
  const std::optional<internal::Linearization> linearization =
      internal::Linearize(terms, {from.x, next->x}, {from.motion, next->motion});
  if (!linearization) {
    return false;
  }
  const Eigen::MatrixXd J(linearization->J);  // Columns: pose_i, pose_j, motion_i, motion_j.
  Eigen::MatrixXd A_i(J.rows(), kStateTangentSize);
  Eigen::MatrixXd A_j(J.rows(), kStateTangentSize);
  A_i << J.middleCols(0, kPoseTangentSize), J.middleCols(2 * kPoseTangentSize, kMotionSize);
  A_j << J.middleCols(kPoseTangentSize, kPoseTangentSize),
      J.middleCols(2 * kPoseTangentSize + kMotionSize, kMotionSize);
  const Eigen::MatrixXd innovation = A_i * *latest_state_covariance_ * A_i.transpose() +
                                     Eigen::MatrixXd::Identity(J.rows(), J.rows());
  const Eigen::LLT<Eigen::MatrixXd> W(innovation);
  const Eigen::MatrixXd information = A_j.transpose() * W.solve(A_j);
  const Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (information + information.transpose()));
  if (W.info() != Eigen::Success || llt.info() != Eigen::Success) {
    return false;
  }
  Eigen::MatrixXd P = llt.solve(Eigen::MatrixXd::Identity(kStateTangentSize, kStateTangentSize));
  const Eigen::VectorXd dx = -llt.solve(A_j.transpose() * W.solve(linearization->r));
  P = 0.5 * (P + P.transpose()).eval();
  if (!P.allFinite() || !dx.allFinite()) {
    return false;
  }
  Pose3 pose = PosePlus(PoseOf(next->x), Vector6d(dx.head<kPoseTangentSize>()));
  pose.Normalize();
  next->x = BlockOf(pose);
  next->motion = BlockOf(Vector9d(VectorOf(next->motion) + dx.tail<kMotionSize>()));
  SetNewestStateCovariance(P);
  return true;
}

bool SlidingWindowSmoother::FoldIntoNewestCovariance(const Factor& factor) {
  // A factor on the newest pose alone adds A^T A (A: its whitened Jacobian) to the window's
  // information at that state only, so the newest state's marginal becomes (P^-1 + A^T A)^-1,
  // exactly in the linearised window: a Kalman update of the 15 x 15 P instead of a factorisation
  // of the window. The solve moves the point the window is linearised at, a second-order change
  // that the window's own covariance, taken again every kMaxCovarianceFolds folds, bounds.
  constexpr int kMaxCovarianceFolds = 10;
  const bool on_newest_pose = factor.stamps.size() == 1 &&
                              factor.stamps[0] == states_.back().t_ns &&
                              factor.motion_stamps.empty();
  if (!has_imu() || !latest_state_covariance_ || !on_newest_pose ||
      covariance_folds_ >= kMaxCovarianceFolds) {
    return false;
  }
  const internal::ResidualTerm term{
      factor.cost.get(), factor.robust ? loss_.get() : nullptr, {0}, {}};
  const std::optional<internal::Linearization> linearization =
      internal::Linearize({term}, {states_.back().x}, {});
  if (!linearization) {
    return false;
  }
  const Eigen::Index rows = linearization->J.rows();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, kStateTangentSize);
  A.leftCols(kPoseTangentSize) = Eigen::MatrixXd(linearization->J);
  const Eigen::MatrixXd& P = *latest_state_covariance_;
  const Eigen::LLT<Eigen::MatrixXd> innovation(A * P * A.transpose() +
                                               Eigen::MatrixXd::Identity(rows, rows));
  if (innovation.info() != Eigen::Success) {
    return false;
  }
  const Eigen::MatrixXd PAt = P * A.transpose();
  Eigen::MatrixXd updated = P - PAt * innovation.solve(PAt.transpose());
  updated = 0.5 * (updated + updated.transpose()).eval();
  if (!updated.allFinite()) {
    return false;
  }
  SetNewestStateCovariance(updated);
  states_.back().filtered_covariance = latest_covariance_;
  ++covariance_folds_;
  ++mutable_diagnostics().covariance_folds;
  return true;
}

}  // namespace mbfuse
