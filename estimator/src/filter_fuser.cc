// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/filter_fuser.h"

#include <algorithm>
#include <cstdlib>

#include <Eigen/Cholesky>

#include "filter_history.h"

namespace mbfuse {
using filter_history::AbsoluteInnovation;
using filter_history::Innovation;

FilterFuser::FilterFuser(Update update, const FuserOptions& options, Gate gate)
    : FuserBase(options), update_(update), gate_(gate) {}

std::optional<PoseEstimate> FilterFuser::Latest() const {
  if (recent_.empty()) {
    return std::nullopt;
  }
  return EstimateOf(recent_.back());
}

PoseEstimate FilterFuser::EstimateOf(const Step& step) const {
  return MakeEstimate(step.t_ns, step.x, step.P);
}

std::vector<PoseEstimate> FilterFuser::Trajectory() const {
  if (options().keep_trajectory) {
    return trajectory_;
  }
  return filter_history::Estimates(recent_, [this](const Step& step) { return EstimateOf(step); });
}

void FilterFuser::DoInitialize(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) {
  Step first;
  first.t_ns = t_ns;
  first.predicted_x = first.x = T_M_C;
  first.predicted_P = first.P = covariance;
  recent_.push_back(first);
  RecordTail(0);
  mutable_diagnostics().window_size = static_cast<int>(recent_.size());
}

void FilterFuser::Predict(const Step& from, Step* to) {
  const Pose3& z = to->odometry.T_from_to;
  const Matrix6d F = ComposeJacobianLeft(from.x, z);
  const Matrix6d G = ComposeJacobianRight(from.x, z);
  to->predicted_x = from.x * z;
  to->predicted_x.Normalize();
  to->predicted_P = F * from.P * F.transpose() + G * to->odometry.covariance * G.transpose();
  to->predicted_P = 0.5 * (to->predicted_P + to->predicted_P.transpose()).eval();
}

void FilterFuser::DoOdometry(const RelativePose& odometry) {
  Step next;
  next.t_ns = odometry.t_to_ns;
  next.odometry = odometry;
  Predict(recent_.back(), &next);
  next.x = next.predicted_x;
  next.P = next.predicted_P;
  recent_.push_back(next);
  filter_history::KeepHistory(options().history_s, &recent_);
  RecordTail(recent_.size() - 1);
  mutable_diagnostics().window_size = static_cast<int>(recent_.size());
}

void FilterFuser::Correct(const AbsolutePose& measurement, Pose3* x, Matrix6d* P) const {
  if (update_ == Update::kHardReset) {
    *x = measurement.T_M_C;
    *P = measurement.covariance;
    return;
  }
  const AbsoluteInnovation innovation = Innovation(measurement, *x, *P);
  // K = P H^T S^-1, via S K^T = H P (S and P symmetric).
  const Matrix6d K = innovation.S.llt().solve(innovation.H * *P).transpose();
  const Vector6d delta = -K * innovation.e;
  const Matrix6d I_minus_KH = Matrix6d::Identity() - K * innovation.H;
  const Matrix6d P_delta =
      I_minus_KH * *P * I_minus_KH.transpose() + K * measurement.covariance * K.transpose();
  Matrix6d G = Matrix6d::Identity();
  G.bottomRightCorner<3, 3>() = RightJacobianSO3(delta.tail<3>());
  *x = PosePlus(*x, delta);
  x->Normalize();
  *P = G * P_delta * G.transpose();
  *P = 0.5 * (*P + P->transpose()).eval();
}

Verdict FilterFuser::DoAbsolute(const AbsolutePose& measurement_in) {
  if (update_ == Update::kNone) {
    return Verdict::kIgnored;
  }
  if (measurement_in.t_ns < recent_.front().t_ns) {
    return Verdict::kTooOld;
  }
  // The Kalman update takes each pose as independent: a correlated one holds less. A reset
  // takes each pose as it comes.
  const AbsolutePose measurement =
      update_ == Update::kKalman ? AsIndependent(measurement_in) : measurement_in;
  const std::size_t k = filter_history::NearestStep(recent_, measurement.t_ns);
  Step& step = recent_[k];
  if (gate_ == Gate::kChiSquared) {
    const AbsoluteInnovation innovation = Innovation(measurement, step.x, step.P);
    const Eigen::LLT<Matrix6d> S_llt(innovation.S);
    const double mahalanobis_sq = innovation.e.dot(S_llt.solve(innovation.e));
    if (S_llt.info() != Eigen::Success || !PassesGate(mahalanobis_sq, kPoseTangentSize)) {
      return Verdict::kGated;
    }
  }
  filter_history::InsertByStamp(measurement, &step.applied);
  Rebuild(k);
  RecordTail(k);
  return Verdict::kAccepted;
}

void FilterFuser::Rebuild(std::size_t k) {
  for (std::size_t i = k; i < recent_.size(); ++i) {
    Step& step = recent_[i];
    if (i > k) {
      Predict(recent_[i - 1], &step);
    }
    step.x = step.predicted_x;
    step.P = step.predicted_P;
    for (const AbsolutePose& measurement : step.applied) {
      Correct(measurement, &step.x, &step.P);
    }
  }
}

void FilterFuser::DoClear() {
  recent_.clear();
  trajectory_.clear();
}

void FilterFuser::RecordTail(std::size_t first_changed_step) {
  if (options().keep_trajectory) {
    filter_history::RewriteTail(
        recent_,
        first_changed_step,
        [this](const Step& step) { return EstimateOf(step); },
        &trajectory_);
  }
}

}  // namespace mbfuse
