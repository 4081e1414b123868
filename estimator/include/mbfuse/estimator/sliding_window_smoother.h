// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <deque>
#include <memory>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include "mbfuse/estimator/fuser_base.h"
#include "mbfuse/estimator/internal/linearization.h"

namespace mbfuse {

/// Fixed-lag smoother (mode `smoothing`; with no window bound, mode `batch`).
///
/// States are camera poses at odometry stamps. Factors: one RelativePoseFactor per odometry, one
/// AbsolutePoseFactor per accepted absolute pose (an InterpolatedAbsolutePoseFactor when its stamp
/// falls between states), loop closures, user factors from AddFactor, and one
/// MarginalizationPriorFactor that holds what the states that left the window knew.
///
/// Per odometry: the new state is predicted by composition and its covariance propagated; odometry
/// alone never moves the optimum of the older states, so no solve is needed. States beyond the
/// window bounds are marginalised (square-root, rank-revealing; the prior's linearisation point is
/// stored and never moves). A leaving factor that cannot be linearised is dropped (counted in
/// Diagnostics::marginalization_dropped_factors) and the others are marginalised, so what the
/// earlier prior knew stays in the window, counted once.
/// Every other factor (absolute pose, loop closure, user factor) passes one chi-squared gate before
/// it is added: with r its whitened residual and J its Jacobian at the current estimate, and P the
/// joint marginal covariance of the states it touches,
///   r^T (J P J^T + I)^-1 r  <=  chi2(dof, gate_quantile),  dof = dimension of r
/// (6 for a pose or a closure, 3 for a position, 2 for gravity, 1 for yaw), which for an absolute
/// pose is e^T (J_e P J_e^T + Sigma)^-1 e. Then one Ceres solve, then the latest covariance from
/// the window's information matrix. A failed solve restores the window as it was before.
///
/// With an IMU (FuserOptions::imu.enabled) every state also has a motion block [v; b_g; b_a]:
/// the first gets a MotionStatePriorFactor, each step an ImuFactor over the readings between its
/// states (a MotionStateChangeFactor where they do not cover it), the new state's velocity is
/// predicted by the IMU, and every step is solved. AddInertialState makes a state from the IMU
/// alone. Motion blocks are marginalised with their poses.
class SlidingWindowSmoother final : public FuserBase {
 public:
  /// @throws std::invalid_argument if either options struct is not valid.
  SlidingWindowSmoother(const FuserOptions& options, const SmootherOptions& smoother);

  [[nodiscard]] std::optional<PoseEstimate> Latest() const override;
  /// The newest state's motion block with its marginal covariance (the one the newest state
  /// carries: no factorisation of the window).
  [[nodiscard]] std::optional<MotionEstimate> LatestMotion() const override;
  /// States that left the window keep the estimate they had then; covariances are those each
  /// state had when it was the newest (filtered), use Covariance() for the smoothed one.
  [[nodiscard]] std::vector<PoseEstimate> Trajectory() const override;

  /// Smoothed marginal covariance of the window state at t_ns; nullopt if there is none.
  [[nodiscard]] std::optional<Matrix6d> Covariance(int64_t t_ns) const;
  /// With an IMU: the motion block [v (IMU's, in M); b_g; b_a] of the window state at t_ns and
  /// its smoothed marginal covariance; nullopt without an IMU or such a state.
  [[nodiscard]] std::optional<Vector9d> Motion(int64_t t_ns) const;
  [[nodiscard]] std::optional<Matrix9d> MotionCovariance(int64_t t_ns) const;
  /// Adds a whitened user factor on the window state at t_ns (a PositionFactor, a
  /// GravityDirectionFactor, a YawFactor, ...: one Pose3 block), gated with as many degrees of
  /// freedom as it has residuals, and solves. kAccepted, kGated, or kSolveFailed (the factor cannot
  /// be evaluated, or the solve failed), keeping the window as it was unless accepted.
  /// @throws std::invalid_argument if no state has that stamp or the factor's blocks do not fit.
  Verdict AddFactor(int64_t t_ns, std::unique_ptr<ceres::CostFunction> cost);
  /// A RelativePoseFactor between two window states, gated with chi2(6) against their predicted
  /// relative marginal, then a solve. Huber-robust only when SmootherOptions::huber_threshold > 0
  /// (off by default). kTooOld if either stamp is not a window state, kGated, kSolveFailed if the
  /// solve fails.
  Verdict AddLoopClosure(const RelativePose& closure) override;
  /// A frame's closures: each gated as AddLoopClosure gates it, against the window before any of
  /// them (one joint covariance), then one solve for all that pass (kSolveFailed for all of them
  /// if it fails) and one newest covariance. One closure is AddLoopClosure.
  std::vector<Verdict> AddLoopClosures(const std::vector<RelativePose>& closures) override;
  /// A PartialAbsolutePoseFactor on the state at the measurement's stamp, gated as AddFactor
  /// gates it. With FuserOptions::partial_correlation_time_s, fused with what the last accepted
  /// partial pose's error does not explain (CorrelatedPartialAbsolutePoseFactor) where that one is
  /// on a window state and observed the directions this one does.
  Verdict AddPartialAbsolute(const PartialAbsolutePose& measurement) override;
  /// Stamps of the states in the window, oldest first.
  [[nodiscard]] std::vector<int64_t> WindowStamps() const;

 private:
  struct State {
    int64_t t_ns = 0;
    internal::PoseBlock x{};
    internal::MotionBlock motion{};  ///< Only with an IMU.
    Matrix6d filtered_covariance = Matrix6d::Zero();
  };
  /// A cost over the poses at `stamps`, then the motion blocks at `motion_stamps`.
  struct Factor {
    std::unique_ptr<ceres::CostFunction> cost;
    std::vector<int64_t> stamps;
    std::vector<int64_t> motion_stamps;
    bool robust = false;
  };

  void DoInitialize(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) override;
  void DoOdometry(const RelativePose& odometry) override;
  Verdict DoAbsolute(const AbsolutePose& measurement) override;
  void DoClear() override;
  void DoImu(const ImuSample& sample) override;
  bool DoInertialState(int64_t t_ns) override;

  [[nodiscard]] bool has_imu() const { return options().imu.enabled; }
  /// The factor joining `from` to a new state at t_to_ns through the IMU (an ImuFactor, or a
  /// MotionStateChangeFactor where the readings do not cover the step), with the new state's
  /// pose and motion as the IMU predicts them (`from`'s where it cannot).
  Factor MotionLink(const State& from, int64_t t_to_ns, State* next);
  /// Whether the IMU's readings cover [t_from_ns, t_to_ns] (no gap over ImuOptions::max_gap_s).
  [[nodiscard]] bool ImuCoversStep(int64_t t_from_ns, int64_t t_to_ns) const;
  /// A prior on the motion block at t_ns about `mean`, with ImuOptions's initial sigmas.
  [[nodiscard]] Factor InitialMotionPrior(int64_t t_ns, const Vector9d& mean) const;
  /// Appends a state and the factors that make it, solves where needed, bounds the window.
  void AppendState(State next, std::vector<Factor> factors, bool solve);

  [[nodiscard]] int StateIndex(int64_t t_ns) const;  ///< -1 if no state has this stamp.
  [[nodiscard]] bool OverWindowBounds() const;
  /// The terms of the given factors over the poses at `order` (sorted stamps; pose i is order[i])
  /// and the motion blocks at `motion_order` (likewise).
  [[nodiscard]] std::vector<internal::ResidualTerm> Terms(
      const std::vector<const Factor*>& factors,
      const std::vector<int64_t>& order,
      const std::vector<int64_t>& motion_order) const;
  [[nodiscard]] std::vector<internal::MotionBlock> MotionValues(
      const std::vector<int64_t>& stamps) const;
  [[nodiscard]] std::optional<Eigen::MatrixXd> JointCovariance(
      const std::vector<int64_t>& stamps) const;
  /// The whole window linearised at its current values (poses, then motion blocks).
  [[nodiscard]] std::optional<internal::Linearization> LinearizeWindow() const;
  /// Solves the window; on failure restores the states and returns false.
  bool Solve();
  void UpdateLatestCovariance();
  /// With an IMU: the newest state's joint [pose; motion] covariance, and its pose block as the
  /// newest covariance.
  void SetNewestStateCovariance(const Eigen::MatrixXd& covariance);
  /// With an IMU: fuses the new state `next` with the `links` that join it to `from` (the newest),
  /// without a solve, and sets the newest covariance; false, changing nothing, where it cannot.
  bool UpdateNewestState(const std::vector<Factor>& links, const State& from, State* next);
  /// With an IMU, after a solve that added `factor`: where it is on the newest pose alone, or on
  /// the two newest poses with their joint covariance known, folds it into the newest state's
  /// covariance without the window (see the definition); false, changing nothing, where it is
  /// not or the covariance is due to be taken from the window.
  bool FoldIntoNewestCovariance(const Factor& factor);
  void MarginalizeOldest();
  /// The factor alone, unrobustified, at the current estimate of its states; nullopt if it cannot
  /// be evaluated there.
  [[nodiscard]] std::optional<internal::Linearization> LinearizeAlone(const Factor& factor) const;
  /// The chi-squared gate of the class comment. kAccepted if it passes, kGated if not, kSolveFailed
  /// if the factor or the window's covariance cannot be evaluated.
  Verdict Gate(const Factor& factor);
  /// Gate against a given covariance P of the factor's states (6 per state, in its order).
  Verdict GateWith(const Factor& factor, const Eigen::MatrixXd& P);
  /// A RelativePoseFactor for a validated closure, robust as SmootherOptions says.
  [[nodiscard]] Factor ClosureFactor(const RelativePose& closure) const;
  /// Gates a factor, adds it and solves; on failure removes it again.
  Verdict GateAddAndSolve(Factor factor);
  /// Gates `gated`, then adds `fused` in its place and solves (a correlated pose is gated by its
  /// own error, and fused with what the previous pose's error does not explain).
  Verdict GateByAddAndSolve(const Factor& gated, Factor fused);
  /// Adds a gated factor and solves; on failure removes it again.
  Verdict AddAndSolve(Factor factor);
  /// With correlated absolute errors (FuserOptions::absolute_correlation_time_s): the factor of
  /// a pose at the state at its stamp given the last accepted absolute pose, where that is on a
  /// state of the window; nullopt where the pose stands alone.
  [[nodiscard]] std::optional<Factor> CorrelatedFactor(const AbsolutePose& measurement,
                                                       const Matrix6d& S) const;
  /// The same for a partial absolute pose (FuserOptions::partial_correlation_time_s).
  [[nodiscard]] std::optional<Factor> CorrelatedPartialFactor(
      const PartialAbsolutePose& measurement,
      const Eigen::Matrix<double, Eigen::Dynamic, 6>& S) const;
  /// The prior that the factors `touching` the oldest state leave on the states they link it to
  /// (none where they name it alone or say nothing of the others); nullopt if they cannot be
  /// linearised.
  std::optional<std::vector<Factor>> MarginalPriors(const std::vector<const Factor*>& touching);

  SmootherOptions smoother_;
  std::unique_ptr<ceres::LossFunction> loss_;
  std::deque<State> states_;
  std::vector<Factor> factors_;
  std::vector<PoseEstimate> history_;  ///< Final estimates of marginalised states.
  std::vector<ImuSample> imu_;         ///< On the camera's clock, from before the latest state.
  Matrix6d latest_covariance_ = Matrix6d::Zero();
  /// With an IMU: the newest state's joint covariance over [pose; motion] (15 x 15), when known.
  std::optional<Eigen::MatrixXd> latest_state_covariance_;
  /// With an IMU: the joint covariance of the two newest states (30 x 30), when known (from
  /// linking the newest to the one before, until anything else sets the newest covariance).
  std::optional<Eigen::MatrixXd> newest_pair_covariance_;
  int covariance_folds_ = 0;  ///< Solves folded into it since it was last taken from the window.
  /// The last accepted absolute pose that fell on a state (for correlated errors).
  std::optional<AbsolutePose> last_absolute_;
  /// The last accepted partial absolute pose, with its square-root information (likewise).
  struct AcceptedPartial {
    int64_t t_ns = 0;
    Pose3 T_M_C;
    Eigen::Matrix<double, Eigen::Dynamic, 6> S;
  };
  std::optional<AcceptedPartial> last_partial_;
};

}  // namespace mbfuse
