// SPDX-License-Identifier: BSD-3-Clause
// The smoother's absolute and partial absolute poses: which states they join, and with which
// factor (docs/estimator.md, "Smoother").
#include <cmath>

#include "mbfuse/estimator/sliding_window_smoother.h"
#include "mbfuse/factors/absolute_pose_factor.h"
#include "mbfuse/factors/correlated_absolute_pose_factor.h"
#include "mbfuse/factors/interpolated_absolute_pose_factor.h"
#include "mbfuse/factors/partial_absolute_pose_factor.h"
#include "mbfuse/factors/sqrt_information.h"

namespace mbfuse {

Verdict SlidingWindowSmoother::AddPartialAbsolute(const PartialAbsolutePose& measurement) {
  const Eigen::Matrix<double, Eigen::Dynamic, 6> S =
      SqrtOfSingularInformation(measurement.information);  // Throws for malformed information.
  if (!measurement.T_M_C.translation().allFinite() ||
      !measurement.T_M_C.rotation().coeffs().allFinite())
    throw std::invalid_argument("AddPartialAbsolute: the pose is not finite");
  if (S.rows() == 0 || !initialized())
    return Verdict::kIgnored;
  if (StateIndex(measurement.t_ns) < 0)
    return Verdict::kTooOld;
  Factor own;
  own.cost = PartialAbsolutePoseFactor::Create(measurement.T_M_C, S);
  own.stamps = {measurement.t_ns};
  // A correlated fix is gated by its own error, and fused with what the last one's does not
  // explain.
  std::optional<Factor> correlated = CorrelatedPartialFactor(measurement, S);
  const Verdict verdict =
      correlated ? GateByAddAndSolve(own, std::move(*correlated)) : GateAddAndSolve(std::move(own));
  mutable_diagnostics().factors_gated += verdict == Verdict::kGated ? 1 : 0;
  if (verdict == Verdict::kAccepted) {
    ++mutable_diagnostics().partial_accepted;
    NoteAccepted(measurement.t_ns);
    if (!last_partial_ || last_partial_->t_ns < measurement.t_ns)
      last_partial_ = AcceptedPartial{measurement.t_ns, measurement.T_M_C, S};
  }
  return verdict;
}

std::optional<SlidingWindowSmoother::Factor> SlidingWindowSmoother::CorrelatedPartialFactor(
    const PartialAbsolutePose& measurement,
    const Eigen::Matrix<double, Eigen::Dynamic, 6>& S) const {
  // Along a direction the last fix did not observe, its pose is the prediction, not a
  // measurement: its error there says nothing of this one's. About 10 degrees of the pose
  // tangent's directions.
  constexpr double kMaxSine = 0.17;
  if (!last_partial_ || last_partial_->t_ns >= measurement.t_ns ||
      StateIndex(last_partial_->t_ns) < 0) {
    return std::nullopt;
  }
  const double rho = PartialErrorCorrelation(last_partial_->t_ns, measurement.t_ns);
  if (rho <= 0.0 || !ObservesWithin(S, last_partial_->S, kMaxSine)) {
    return std::nullopt;
  }
  Factor factor;
  factor.stamps = {last_partial_->t_ns, measurement.t_ns};
  factor.cost =
      CorrelatedPartialAbsolutePoseFactor::Create(last_partial_->T_M_C, measurement.T_M_C, rho, S);
  return factor;
}

Verdict SlidingWindowSmoother::DoAbsolute(const AbsolutePose& measurement) {
  const int64_t tolerance = smoother_.stamp_tolerance_ns;
  if (measurement.t_ns < states_.front().t_ns - tolerance) {
    return Verdict::kTooOld;
  }
  // First state not earlier than the measurement (less the tolerance).
  const auto after = std::lower_bound(states_.begin(),
                                      states_.end(),
                                      measurement.t_ns - tolerance,
                                      [](const State& state, int64_t t) { return state.t_ns < t; });
  const Matrix6d S = SqrtInformationFromCovariance(measurement.covariance);
  Factor factor;
  factor.robust = loss_ != nullptr;
  if (after == states_.end() || std::abs(after->t_ns - measurement.t_ns) > tolerance) {
    // Between two states (the base class guarantees t <= the latest stamp).
    const State& a = *(after - 1);
    const State& b = *after;
    const double alpha =
        static_cast<double>(measurement.t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
    factor.stamps = {a.t_ns, b.t_ns};
    factor.cost = InterpolatedAbsolutePoseFactor::Create(measurement.T_M_C, S, alpha);
    return GateAddAndSolve(std::move(factor));
  }
  AbsolutePose on_state = measurement;
  on_state.t_ns = after->t_ns;
  factor.stamps = {on_state.t_ns};
  factor.cost = AbsolutePoseFactor::Create(on_state.T_M_C, S);
  // A correlated pose is gated by its own error, and fused with what the last one's error does
  // not explain.
  std::optional<Factor> correlated = CorrelatedFactor(on_state, S);
  const Verdict verdict = correlated ? GateByAddAndSolve(factor, std::move(*correlated))
                                     : GateAddAndSolve(std::move(factor));
  if (verdict == Verdict::kAccepted && (!last_absolute_ || last_absolute_->t_ns < on_state.t_ns)) {
    last_absolute_ = on_state;
  }
  return verdict;
}

std::optional<SlidingWindowSmoother::Factor> SlidingWindowSmoother::CorrelatedFactor(
    const AbsolutePose& measurement, const Matrix6d& S) const {
  if (!last_absolute_ || last_absolute_->t_ns >= measurement.t_ns ||
      StateIndex(last_absolute_->t_ns) < 0) {
    return std::nullopt;
  }
  const double rho = AbsoluteErrorCorrelation(last_absolute_->t_ns, measurement.t_ns);
  if (rho <= 0.0) {
    return std::nullopt;
  }
  Factor factor;
  factor.stamps = {last_absolute_->t_ns, measurement.t_ns};
  factor.cost =
      CorrelatedAbsolutePoseFactor::Create(last_absolute_->T_M_C, measurement.T_M_C, rho, S);
  factor.robust = loss_ != nullptr;
  return factor;
}

}  // namespace mbfuse
