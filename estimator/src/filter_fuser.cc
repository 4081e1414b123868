// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/filter_fuser.h"

#include <cstdlib>

#include <Eigen/Cholesky>

namespace mbfuse {

FilterFuser::FilterFuser(Update update, const FuserOptions& options)
    : FuserBase(options), update_(update) {}

std::optional<PoseEstimate> FilterFuser::Latest() const {
  if (recent_.empty()) {
    return std::nullopt;
  }
  return MakeEstimate(recent_.back().t_ns, recent_.back().x, recent_.back().P);
}

std::vector<PoseEstimate> FilterFuser::Trajectory() const {
  if (options().keep_trajectory) {
    return trajectory_;
  }
  std::vector<PoseEstimate> tail;
  for (const Step& step : recent_) {
    tail.push_back(MakeEstimate(step.t_ns, step.x, step.P));
  }
  return tail;
}

void FilterFuser::DoInitialize(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) {
  Step first;
  first.t_ns = t_ns;
  first.x = T_M_C;
  first.P = covariance;
  recent_.push_back(first);
  RecordTail(0);
  mutable_diagnostics().window_size = static_cast<int>(recent_.size());
}

void FilterFuser::Propagate(const Step& from, Step* to) {
  const Pose3& z = to->odometry.T_from_to;
  const Matrix6d F = ComposeJacobianLeft(from.x, z);
  const Matrix6d G = ComposeJacobianRight(from.x, z);
  to->x = from.x * z;
  to->x.Normalize();
  to->P = F * from.P * F.transpose() + G * to->odometry.covariance * G.transpose();
  to->P = 0.5 * (to->P + to->P.transpose()).eval();
}

void FilterFuser::DoOdometry(const RelativePose& odometry) {
  Step next;
  next.t_ns = odometry.t_to_ns;
  next.odometry = odometry;
  Propagate(recent_.back(), &next);
  recent_.push_back(next);
  const auto history_ns = static_cast<int64_t>(options().history_s * 1e9);
  while (recent_.size() > 1 && recent_.front().t_ns < next.t_ns - history_ns) {
    recent_.pop_front();
  }
  RecordTail(recent_.size() - 1);
  mutable_diagnostics().window_size = static_cast<int>(recent_.size());
}

Verdict FilterFuser::DoAbsolute(const AbsolutePose& measurement) {
  if (update_ == Update::kNone) {
    return Verdict::kIgnored;
  }
  if (measurement.t_ns < recent_.front().t_ns) {
    return Verdict::kTooOld;
  }
  // The stored step nearest the measurement's stamp (steps are sorted by time).
  std::size_t k = 0;
  for (std::size_t i = 1; i < recent_.size(); ++i) {
    if (std::abs(recent_[i].t_ns - measurement.t_ns) <
        std::abs(recent_[k].t_ns - measurement.t_ns)) {
      k = i;
    }
  }
  Step& step = recent_[k];
  const Vector6d innovation = PoseMinus(measurement.T_M_C, step.x);
  const Matrix6d S = step.P + measurement.covariance;
  const Eigen::LLT<Matrix6d> S_llt(S);
  const double mahalanobis_sq = innovation.dot(S_llt.solve(innovation));
  if (S_llt.info() != Eigen::Success || !PassesGate(mahalanobis_sq)) {
    return Verdict::kGated;
  }
  if (update_ == Update::kHardReset) {
    step.x = measurement.T_M_C;
    step.P = measurement.covariance;
  } else {
    // K = P S^-1, via S^T K^T = P^T (S and P symmetric).
    const Matrix6d K = S_llt.solve(step.P).transpose();
    step.x = PosePlus<double>(step.x, K * innovation);
    step.x.Normalize();
    const Matrix6d I_minus_K = Matrix6d::Identity() - K;
    step.P =
        I_minus_K * step.P * I_minus_K.transpose() + K * measurement.covariance * K.transpose();
    step.P = 0.5 * (step.P + step.P.transpose()).eval();
  }
  for (std::size_t i = k + 1; i < recent_.size(); ++i) {
    Propagate(recent_[i - 1], &recent_[i]);
  }
  RecordTail(k);
  return Verdict::kAccepted;
}

void FilterFuser::DoClear() {
  recent_.clear();
  trajectory_.clear();
}

void FilterFuser::RecordTail(std::size_t first_changed_step) {
  if (!options().keep_trajectory) {
    return;
  }
  // trajectory_ ends with the stored steps: rewrite those from first_changed_step on.
  const int64_t first_changed_t_ns = recent_[first_changed_step].t_ns;
  while (!trajectory_.empty() && trajectory_.back().t_ns >= first_changed_t_ns) {
    trajectory_.pop_back();
  }
  for (std::size_t i = first_changed_step; i < recent_.size(); ++i) {
    trajectory_.push_back(MakeEstimate(recent_[i].t_ns, recent_[i].x, recent_[i].P));
  }
}

}  // namespace mbfuse
