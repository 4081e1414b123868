// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/inertial_filter_fuser.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "filter_history.h"
#include "inertial_link.h"
#include "mbfuse/factors/relative_pose_factor.h"
#include "mbfuse/factors/sqrt_information.h"
#include "smoother_blocks.h"

namespace mbfuse {

using smoother_blocks::BlockOf;
using smoother_blocks::kStateTangentSize;

namespace {

const FuserOptions& RequireImu(const FuserOptions& options) {
  if (!options.imu.enabled) {
    throw std::invalid_argument("InertialFilterFuser: FuserOptions::imu.enabled is false");
  }
  return options;
}

}  // namespace

InertialFilterFuser::InertialFilterFuser(const FuserOptions& options)
    : FuserBase(RequireImu(options)) {}

PoseEstimate InertialFilterFuser::EstimateOf(const Step& step) const {
  return MakeEstimate(step.t_ns,
                      step.fused.T_M_C,
                      step.fused.P.topLeftCorner<kPoseTangentSize, kPoseTangentSize>());
}

std::optional<PoseEstimate> InertialFilterFuser::Latest() const {
  if (recent_.empty()) {
    return std::nullopt;
  }
  return EstimateOf(recent_.back());
}

std::optional<MotionEstimate> InertialFilterFuser::LatestMotion() const {
  if (recent_.empty()) {
    return std::nullopt;
  }
  const State& newest = recent_.back().fused;
  return smoother_blocks::MotionEstimateOf(
      recent_.back().t_ns, newest.motion, newest.P.bottomRightCorner<kMotionSize, kMotionSize>());
}

std::vector<PoseEstimate> InertialFilterFuser::Trajectory() const {
  if (options().keep_trajectory) {
    return trajectory_;
  }
  return filter_history::Estimates(recent_, [this](const Step& step) { return EstimateOf(step); });
}

void InertialFilterFuser::DoInitialize(int64_t t_ns,
                                       const Pose3& T_M_C,
                                       const Matrix6d& covariance) {
  // Zero velocity and biases, as sure as ImuOptions's initial sigmas (as the smoother starts).
  Step first;
  first.t_ns = t_ns;
  first.linked.T_M_C = T_M_C;
  first.linked.P = smoother_blocks::InitialStateCovariance(covariance, options().imu);
  first.fused = first.linked;
  Append(std::move(first));
}

void InertialFilterFuser::DoImu(const ImuSample& sample) {
  const int64_t keep_from = recent_.empty()
                                ? sample.t_ns - static_cast<int64_t>(options().history_s * 1e9)
                                : recent_.back().t_ns;
  internal::KeepImuReading(sample, keep_from, &imu_);
}

InertialFilterFuser::Step InertialFilterFuser::MakeStep(int64_t t_ns,
                                                        const RelativePose* odometry) {
  const Step& last = recent_.back();
  internal::InertialLink inertial = internal::LinkThroughImu(
      imu_, options().imu, last.t_ns, last.fused.T_M_C, last.fused.motion, t_ns);
  Step step;
  step.t_ns = t_ns;
  step.links.inertial = std::move(inertial.cost);
  step.links.preintegration = inertial.preintegration;
  if (odometry != nullptr) {
    step.links.relative = *odometry;
    step.links.odometry = RelativePoseFactor::Create(
        odometry->T_from_to, SqrtInformationFromCovariance(odometry->covariance));
  }
  return step;
}

bool InertialFilterFuser::Link(const State& from, Step* step) const {
  // The prediction the links are linearised at: the IMU's for the motion block and, where the
  // step has odometry, odometry's for the pose (as the smoother's new states).
  State predicted = from;
  const Links& links = step->links;
  if (links.preintegration) {
    internal::PredictThroughImu(*links.preintegration,
                                options().imu,
                                from.T_M_C,
                                from.motion,
                                &predicted.T_M_C,
                                &predicted.motion);
  }
  std::vector<internal::ResidualTerm> terms;
  terms.push_back({links.inertial.get(), nullptr, {}, {0, 1}});
  if (links.preintegration) {
    terms.back().poses = {0, 1};
  }
  if (links.odometry) {
    predicted.T_M_C = from.T_M_C * links.relative.T_from_to;
    predicted.T_M_C.Normalize();
    terms.push_back({links.odometry.get(), nullptr, {0, 1}, {}});
  }
  const std::optional<internal::LinkedState> linked =
      internal::FuseThroughLinks(terms,
                                 BlockOf(from.T_M_C),
                                 BlockOf(from.motion),
                                 Eigen::MatrixXd(from.P),
                                 BlockOf(predicted.T_M_C),
                                 BlockOf(predicted.motion));
  if (!linked) {
    return false;
  }
  step->linked.T_M_C = linked->T_M_C;
  step->linked.motion = linked->motion;
  step->linked.P = linked->covariance;
  return true;
}

void InertialFilterFuser::Propagate(const Step& from, Step* step) const {
  // Only where the linear solve fails (a non-finite Jacobian): conservative, without cross terms.
  // The pose moves by odometry, the motion block by its random walk.
  const ImuOptions& imu = options().imu;
  const RelativePose& odometry = step->links.relative;
  const double dt = static_cast<double>(step->t_ns - from.t_ns) * 1e-9;
  const Matrix6d F = ComposeJacobianLeft(from.fused.T_M_C, odometry.T_from_to);
  const Matrix6d G = ComposeJacobianRight(from.fused.T_M_C, odometry.T_from_to);
  const Matrix6d P_pose = from.fused.P.topLeftCorner<kPoseTangentSize, kPoseTangentSize>();
  step->linked = from.fused;
  step->linked.T_M_C = from.fused.T_M_C * odometry.T_from_to;
  step->linked.T_M_C.Normalize();
  step->linked.P.setZero();
  step->linked.P.topLeftCorner<kPoseTangentSize, kPoseTangentSize>() =
      F * P_pose * F.transpose() + G * odometry.covariance * G.transpose();
  step->linked.P.bottomRightCorner<kMotionSize, kMotionSize>() =
      from.fused.P.bottomRightCorner<kMotionSize, kMotionSize>() +
      Matrix9d(smoother_blocks::MotionSigmas(imu.velocity_change_sigma_mps,
                                             imu.noise.gyro_random_walk * std::sqrt(dt),
                                             imu.noise.accel_random_walk * std::sqrt(dt))
                   .cwiseAbs2()
                   .asDiagonal());
}

void InertialFilterFuser::DoOdometry(const RelativePose& odometry) {
  Step step = MakeStep(odometry.t_to_ns, &odometry);
  ++(step.links.preintegration ? mutable_diagnostics().imu_steps : mutable_diagnostics().imu_gaps);
  if (!Link(recent_.back().fused, &step)) {
    Propagate(recent_.back(), &step);
  }
  step.fused = step.linked;
  Append(std::move(step));
}

bool InertialFilterFuser::DoInertialState(int64_t t_ns) {
  Step step = MakeStep(t_ns, nullptr);
  if (!step.links.preintegration || !Link(recent_.back().fused, &step)) {
    return false;  // The readings do not cover the step (or the fusion failed).
  }
  ++mutable_diagnostics().imu_steps;
  step.fused = step.linked;
  Append(std::move(step));
  return true;
}

void InertialFilterFuser::Append(Step step) {
  recent_.push_back(std::move(step));
  filter_history::KeepHistory(options().history_s, &recent_);
  RecordTail(recent_.size() - 1);
  mutable_diagnostics().window_size = static_cast<int>(recent_.size());
}

void InertialFilterFuser::Correct(const AbsolutePose& measurement, State* state) const {
  // FilterFuser's kKalman update (filter_fuser.h) over the 15 directions, H = [H_pose, 0]: the
  // pose is observed, the motion block moves through P's cross terms.
  using ObservationMatrix = Eigen::Matrix<double, kPoseTangentSize, kStateTangentSize>;
  const filter_history::AbsoluteInnovation innovation = filter_history::Innovation(
      measurement, state->T_M_C, state->P.topLeftCorner<kPoseTangentSize, kPoseTangentSize>());
  ObservationMatrix H = ObservationMatrix::Zero();
  H.leftCols<kPoseTangentSize>() = innovation.H;
  const Eigen::Matrix<double, kStateTangentSize, kPoseTangentSize> K =
      innovation.S.llt().solve(H * state->P).transpose();
  const Eigen::Matrix<double, kStateTangentSize, 1> delta = -K * innovation.e;
  const StateCovariance I_minus_KH = StateCovariance::Identity() - K * H;
  const StateCovariance P_delta =
      I_minus_KH * state->P * I_minus_KH.transpose() + K * measurement.covariance * K.transpose();
  StateCovariance G = StateCovariance::Identity();
  G.block<3, 3>(3, 3) = RightJacobianSO3(delta.segment<3>(3));
  state->T_M_C = PosePlus(state->T_M_C, Vector6d(delta.head<kPoseTangentSize>()));
  state->T_M_C.Normalize();
  state->motion += delta.tail<kMotionSize>();
  state->P = G * P_delta * G.transpose();
  state->P = 0.5 * (state->P + state->P.transpose()).eval();
}

Verdict InertialFilterFuser::DoAbsolute(const AbsolutePose& measurement_in) {
  if (measurement_in.t_ns < recent_.front().t_ns) {
    return Verdict::kTooOld;
  }
  // The update takes each pose as independent: a correlated one holds less.
  const AbsolutePose measurement = AsIndependent(measurement_in);
  const std::size_t k = filter_history::NearestStep(recent_, measurement.t_ns);
  Step& step = recent_[k];
  const filter_history::AbsoluteInnovation innovation =
      filter_history::Innovation(measurement,
                                 step.fused.T_M_C,
                                 step.fused.P.topLeftCorner<kPoseTangentSize, kPoseTangentSize>());
  const Eigen::LLT<Matrix6d> S_llt(innovation.S);
  const double mahalanobis_sq = innovation.e.dot(S_llt.solve(innovation.e));
  if (S_llt.info() != Eigen::Success || !PassesGate(mahalanobis_sq, kPoseTangentSize)) {
    return Verdict::kGated;
  }
  filter_history::InsertByStamp(measurement, &step.applied);
  Rebuild(k);
  RecordTail(k);
  return Verdict::kAccepted;
}

void InertialFilterFuser::Rebuild(std::size_t k) {
  for (std::size_t i = k; i < recent_.size(); ++i) {
    Step& step = recent_[i];
    // Where linking again fails, the step keeps the link it had (a stale but finite state).
    if (i > k) {
      (void)Link(recent_[i - 1].fused, &step);
    }
    step.fused = step.linked;
    for (const AbsolutePose& measurement : step.applied) {
      Correct(measurement, &step.fused);
    }
  }
}

void InertialFilterFuser::DoClear() {
  // The readings stay: they are measurements, not state, and a new start may need them.
  recent_.clear();
  trajectory_.clear();
}

void InertialFilterFuser::RecordTail(std::size_t first_changed_step) {
  if (options().keep_trajectory) {
    filter_history::RewriteTail(
        recent_,
        first_changed_step,
        [this](const Step& step) { return EstimateOf(step); },
        &trajectory_);
  }
}

}  // namespace mbfuse
