// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/fuser_base.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "mbfuse/estimator/chi_squared.h"
#include "mbfuse/estimator/validation.h"

namespace mbfuse {
namespace {

constexpr double kNsPerS = 1e9;

// The part of an odometry step after t_cut (t_from < t_cut < t_to), assuming constant velocity
// over the step; the covariance of a random walk shrinks with the fraction kept.
RelativePose CutRelativePose(const RelativePose& odometry, int64_t t_cut_ns) {
  const double alpha = static_cast<double>(t_cut_ns - odometry.t_from_ns) /
                       static_cast<double>(odometry.t_to_ns - odometry.t_from_ns);
  const Pose3 T_from_cut = PoseInterpolate(Pose3::Identity(), odometry.T_from_to, alpha);
  RelativePose cut = odometry;
  cut.t_from_ns = t_cut_ns;
  cut.T_from_to = T_from_cut.Inverse() * odometry.T_from_to;
  cut.T_from_to.Normalize();
  cut.covariance = (1.0 - alpha) * odometry.covariance;
  return cut;
}

double GateThreshold(int dof, double quantile) {
  return quantile >= 1.0 ? std::numeric_limits<double>::infinity()
                         : ChiSquaredQuantile(dof, quantile);
}

}  // namespace

FuserBase::FuserBase(const FuserOptions& options) : options_(options) {
  std::string why;
  if (!options.IsValid(&why)) {
    throw std::invalid_argument("FuserOptions: " + why);
  }
  for (int dof = 1; dof <= kPoseTangentSize; ++dof) {
    gate_thresholds_[dof] = GateThreshold(dof, options.gate_quantile);
  }
}

void FuserBase::AddOdometry(const RelativePose& odometry_in) {
  const RelativePose odometry = ValidatedRelativePose(odometry_in);
  if (!initialized()) {
    if (!preinit_odometry_.empty())
      CheckChainsFrom(odometry, last_odometry_t_ns_);
    ++diagnostics_.odometry_received;
    last_odometry_t_ns_ = odometry.t_to_ns;
    preinit_odometry_.push_back(odometry);
    const auto history_ns = static_cast<int64_t>(options_.history_s * kNsPerS);
    while (preinit_odometry_.front().t_to_ns < odometry.t_to_ns - history_ns) {
      preinit_odometry_.pop_front();
    }
    return;
  }
  if (!ApplyOdometry(odometry)) {
    const int64_t t_expected = awaiting_first_odometry_.value_or(*latest_t_ns_);
    throw std::invalid_argument("odometry from t=" + std::to_string(odometry.t_from_ns) +
                                " ns to t=" + std::to_string(odometry.t_to_ns) +
                                " ns does not chain from the " +
                                (awaiting_first_odometry_ ? "initial pose" : "latest state") +
                                " at t=" + std::to_string(t_expected) +
                                " ns (time going backwards, a duplicate, or a gap)");
  }
  ++diagnostics_.odometry_received;
}

bool FuserBase::ApplyOdometry(RelativePose odometry) {
  if (awaiting_first_odometry_) {
    const int64_t t0 = *awaiting_first_odometry_;
    if (odometry.t_to_ns <= t0) {
      ++diagnostics_.odometry_dropped;  // Stale: it ends before the (re)initialisation.
      return true;
    }
    if (odometry.t_from_ns > t0) {
      return false;
    }
    if (odometry.t_from_ns < t0) {
      odometry = CutRelativePose(odometry, t0);
    }
    awaiting_first_odometry_.reset();
  } else if (odometry.t_from_ns != *latest_t_ns_) {
    return false;
  }
  DoOdometry(odometry);
  latest_t_ns_ = odometry.t_to_ns;
  ProcessDeferred();
  return true;
}

Verdict FuserBase::AddAbsolute(const AbsolutePose& measurement_in) {
  const AbsolutePose measurement = ValidatedAbsolutePose(measurement_in);
  ++diagnostics_.absolute_received;
  if (!initialized()) {
    Initialize(measurement.t_ns, measurement.T_M_C, measurement.covariance);
    ++diagnostics_.absolute_accepted;
    return Verdict::kInitialized;
  }
  if (measurement.t_ns > *latest_t_ns_) {
    ++diagnostics_.absolute_deferred;
    const auto position =
        std::upper_bound(deferred_.begin(),
                         deferred_.end(),
                         measurement.t_ns,
                         [](int64_t t, const AbsolutePose& other) { return t < other.t_ns; });
    deferred_.insert(position, measurement);
    while (static_cast<int>(deferred_.size()) > options_.max_deferred_absolute) {
      ++diagnostics_.absolute_too_old;
      deferred_.pop_front();
    }
    return Verdict::kDeferred;
  }
  return Count(DoAbsolute(measurement), measurement.t_ns);
}

void FuserBase::AddImu(const ImuSample& sample) {
  if (!sample.gyro.allFinite() || !sample.accel.allFinite()) {
    throw std::invalid_argument("AddImu: the reading at t=" + std::to_string(sample.t_ns) +
                                " ns is not finite");
  }
  if (last_imu_t_ns_ && sample.t_ns <= *last_imu_t_ns_) {
    throw std::invalid_argument(
        "AddImu: the reading at t=" + std::to_string(sample.t_ns) +
        " ns is not after the previous one at t=" + std::to_string(*last_imu_t_ns_) + " ns");
  }
  last_imu_t_ns_ = sample.t_ns;
  if (!options_.imu.enabled) {
    return;
  }
  ImuSample on_camera_clock = sample;
  on_camera_clock.t_ns -= static_cast<int64_t>(std::llround(options_.imu.time_shift_s * kNsPerS));
  DoImu(on_camera_clock);
}

bool FuserBase::AddInertialState(int64_t t_ns) {
  if (!initialized() || !options_.imu.enabled) {
    return false;
  }
  if (t_ns <= *latest_t_ns_) {
    throw std::invalid_argument(
        "AddInertialState: t=" + std::to_string(t_ns) +
        " ns is not after the latest state at t=" + std::to_string(*latest_t_ns_) + " ns");
  }
  if (!DoInertialState(t_ns)) {
    return false;
  }
  latest_t_ns_ = t_ns;
  awaiting_first_odometry_.reset();
  ProcessDeferred();
  return true;
}

void FuserBase::SetPose(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) {
  const Pose3 pose = ValidatedPose(T_M_C, covariance, "SetPose");
  Initialize(t_ns, pose, covariance);
}

void FuserBase::Reset() {
  DoClear();
  latest_t_ns_.reset();
  awaiting_first_odometry_.reset();
  last_accepted_t_ns_.reset();
  last_absolute_t_ns_.reset();
  preinit_odometry_.clear();
  deferred_.clear();
}

void FuserBase::Initialize(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) {
  std::deque<RelativePose> buffered;
  buffered.swap(preinit_odometry_);
  Reset();
  DoInitialize(t_ns, T_M_C, covariance);
  latest_t_ns_ = t_ns;
  awaiting_first_odometry_ = t_ns;
  last_accepted_t_ns_ = t_ns;
  // Replay what odometry arrived before the first absolute pose (counted when it was buffered):
  // the part after t_ns is kept; what does not chain from it is dropped.
  for (const RelativePose& odometry : buffered) {
    if (!ApplyOdometry(odometry)) {
      ++diagnostics_.odometry_dropped;
    }
  }
}

Verdict FuserBase::Count(Verdict verdict, int64_t t_ns) {
  switch (verdict) {
    case Verdict::kAccepted:
      last_absolute_t_ns_ = std::max(last_absolute_t_ns_.value_or(t_ns), t_ns);
      [[fallthrough]];
    case Verdict::kInitialized:
      ++diagnostics_.absolute_accepted;
      last_accepted_t_ns_ = std::max(last_accepted_t_ns_.value_or(t_ns), t_ns);
      break;
    case Verdict::kGated:
      ++diagnostics_.absolute_gated;
      break;
    case Verdict::kTooOld:
      ++diagnostics_.absolute_too_old;
      break;
    case Verdict::kIgnored:
      ++diagnostics_.absolute_ignored;
      break;
    case Verdict::kSolveFailed:
    case Verdict::kDeferred:
      break;
  }
  return verdict;
}

void FuserBase::ProcessDeferred() {
  while (!deferred_.empty() && deferred_.front().t_ns <= *latest_t_ns_) {
    const AbsolutePose measurement = deferred_.front();
    deferred_.pop_front();
    Count(DoAbsolute(measurement), measurement.t_ns);
  }
}

namespace {

// A first-order Gauss-Markov process's correlation over |t - from| for the correlation time tau_s
// (0: independent).
double GaussMarkovCorrelation(int64_t from_ns, int64_t t_ns, double tau_s) {
  constexpr double kIndependent = 1e-3;
  if (tau_s <= 0.0) {
    return 0.0;
  }
  const double rho = std::exp(-std::abs(static_cast<double>(t_ns - from_ns)) * 1e-9 / tau_s);
  // Two poses at one stamp would be one error twice: the second then holds almost nothing.
  constexpr double kAlmostTheSame = 0.99;
  return rho < kIndependent ? 0.0 : std::min(rho, kAlmostTheSame);
}

}  // namespace

double FuserBase::AbsoluteErrorCorrelation(int64_t from_ns, int64_t t_ns) const {
  return GaussMarkovCorrelation(from_ns, t_ns, options_.absolute_correlation_time_s);
}

double FuserBase::PartialErrorCorrelation(int64_t from_ns, int64_t t_ns) const {
  return GaussMarkovCorrelation(from_ns, t_ns, options_.partial_correlation_time_s);
}

AbsolutePose FuserBase::AsIndependent(const AbsolutePose& measurement) const {
  AbsolutePose independent = measurement;
  if (last_absolute_t_ns_ && *last_absolute_t_ns_ < measurement.t_ns) {
    const double rho = AbsoluteErrorCorrelation(*last_absolute_t_ns_, measurement.t_ns);
    independent.covariance *= (1.0 + rho) / (1.0 - rho);
  }
  return independent;
}

bool FuserBase::PassesGate(double mahalanobis_sq, int dof) {
  if (dof < 1) {
    throw std::logic_error("PassesGate: dof must be >= 1");
  }
  diagnostics_.last_mahalanobis_sq = mahalanobis_sq;
  diagnostics_.last_gate_dof = dof;
  const double threshold =
      dof <= kPoseTangentSize ? gate_thresholds_[dof] : GateThreshold(dof, options_.gate_quantile);
  return std::isfinite(mahalanobis_sq) && mahalanobis_sq <= threshold;
}

PoseEstimate FuserBase::MakeEstimate(int64_t t_ns,
                                     const Pose3& T_M_C,
                                     const Matrix6d& covariance) const {
  const auto timeout_ns = static_cast<int64_t>(options_.fused_timeout_s * kNsPerS);
  const EstimateStatus status = last_accepted_t_ns_ && t_ns - *last_accepted_t_ns_ <= timeout_ns
                                    ? EstimateStatus::kFused
                                    : EstimateStatus::kDeadReckoning;
  return EstimateWithBody(t_ns, T_M_C, covariance, options_.T_B_C, status);
}

}  // namespace mbfuse
