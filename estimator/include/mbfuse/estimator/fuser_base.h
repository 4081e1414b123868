// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <algorithm>
#include <array>
#include <deque>
#include <optional>

#include "mbfuse/estimator/fuser.h"

namespace mbfuse {

/// What every mode does the same way: input validation, initialisation (with odometry buffered
/// before it), chaining checks, deferral of early absolute poses, counters and the body frame.
/// Modes implement the Do* hooks, which see only validated, chained input.
class FuserBase : public Fuser {
 public:
  /// @throws std::invalid_argument if the options are not valid.
  explicit FuserBase(const FuserOptions& options);

  void AddOdometry(const RelativePose& odometry) final;
  Verdict AddAbsolute(const AbsolutePose& measurement) final;
  void AddImu(const ImuSample& sample) final;
  bool AddInertialState(int64_t t_ns) final;
  void SetPose(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) final;
  void Reset() final;
  [[nodiscard]] Diagnostics diagnostics() const override { return diagnostics_; }

  [[nodiscard]] bool initialized() const { return latest_t_ns_.has_value(); }
  [[nodiscard]] const FuserOptions& options() const { return options_; }

 protected:
  /// Starts from this pose (the fuser has been cleared before).
  virtual void DoInitialize(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) = 0;
  /// odometry.t_from_ns is the latest state's stamp.
  virtual void DoOdometry(const RelativePose& odometry) = 0;
  /// measurement.t_ns <= the latest state's stamp. Returns kAccepted, kGated, kTooOld, kIgnored
  /// or kSolveFailed.
  virtual Verdict DoAbsolute(const AbsolutePose& measurement) = 0;
  /// Forgets all states.
  virtual void DoClear() = 0;
  /// A checked reading, on the camera's clock; only with FuserOptions::imu.enabled.
  virtual void DoImu(const ImuSample& sample) { (void)sample; }
  /// A state at t_ns > the latest state's stamp from the IMU alone; false if it cannot be made.
  virtual bool DoInertialState(int64_t t_ns) {
    (void)t_ns;
    return false;
  }

  /// Builds an estimate with the body pose, its covariance and the status filled in.
  [[nodiscard]] PoseEstimate MakeEstimate(int64_t t_ns,
                                          const Pose3& T_M_C,
                                          const Matrix6d& covariance) const;
  /// Records the squared Mahalanobis distance of a gate test with `dof` degrees of freedom (the
  /// dimension of what the measurement observes: 6 for a pose, 3 for a position, ...) and says
  /// whether it passes the chi-squared gate.
  bool PassesGate(double mahalanobis_sq, int dof);
  Diagnostics& mutable_diagnostics() { return diagnostics_; }
  /// How much the error of an absolute pose at t_ns is correlated with that of one at from_ns:
  /// exp(-|t - from| / absolute_correlation_time_s), 0 for independent errors. Below 1e-3 it is 0
  /// (the poses are independent for all a fuser can tell), and at most 0.99.
  [[nodiscard]] double AbsoluteErrorCorrelation(int64_t from_ns, int64_t t_ns) const;
  /// The same for partial absolute poses, with partial_correlation_time_s.
  [[nodiscard]] double PartialErrorCorrelation(int64_t from_ns, int64_t t_ns) const;
  /// For fusers that keep no past state: `measurement` as an independent pose, given the newest
  /// absolute pose accepted so far (if older): its covariance times (1 + rho) / (1 - rho), what a
  /// run of poses correlated at rho holds per pose.
  [[nodiscard]] AbsolutePose AsIndependent(const AbsolutePose& measurement) const;
  /// A measurement other than an absolute pose (a partial fix) was accepted at t_ns: estimates
  /// stay kFused for fused_timeout_s after it, as after an absolute pose.
  void NoteAccepted(int64_t t_ns) {
    last_accepted_t_ns_ = std::max(last_accepted_t_ns_.value_or(t_ns), t_ns);
  }

 private:
  void Initialize(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance);
  /// Applies validated odometry after initialisation: cuts it at the initial stamp or drops it as
  /// stale right after (re)initialisation. Returns false, changing nothing, if it does not chain.
  bool ApplyOdometry(RelativePose odometry);
  Verdict Count(Verdict verdict, int64_t t_ns);
  void ProcessDeferred();

  FuserOptions options_;
  /// Squared Mahalanobis distance gated above, by degrees of freedom 1-6 (inf: disabled).
  std::array<double, kPoseTangentSize + 1> gate_thresholds_{};
  Diagnostics diagnostics_;
  std::optional<int64_t> latest_t_ns_;
  /// Stamp of the last (re)initialisation while no odometry has chained from it yet.
  std::optional<int64_t> awaiting_first_odometry_;
  std::optional<int64_t> last_accepted_t_ns_;
  std::optional<int64_t> last_absolute_t_ns_;  ///< The newest absolute pose kAccepted (not init).
  int64_t last_odometry_t_ns_ = 0;        ///< t_to of the last odometry seen before initialisation.
  std::optional<int64_t> last_imu_t_ns_;  ///< On the IMU's clock.
  std::deque<RelativePose> preinit_odometry_;
  std::deque<AbsolutePose> deferred_;  ///< Sorted by stamp.
};

}  // namespace mbfuse
