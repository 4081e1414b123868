// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include <ceres/cost_function.h>

#include "mbfuse/estimator/fuser_base.h"
#include "mbfuse/factors/imu_preintegration.h"

namespace mbfuse {

/// The ekf mode with an IMU (FuserOptions::imu.enabled): an error-state Kalman filter over the
/// camera pose and the motion block [v; b_g; b_a], 15 tangent directions (docs/estimator.md,
/// "The ekf with an IMU").
///
/// Each new state is joined to the previous one by the smoother's own factors: the ImuFactor over
/// the step's preintegrated readings (a MotionStateChangeFactor where they do not cover it) and,
/// for odometry, a RelativePoseFactor. The new state is fused with them alone, the past summarised
/// by the previous state's 15 x 15 covariance P_i:
///   W = (A_i P_i A_i^T + I)^-1,  P_j = (A_j^T W A_j)^-1,  dx_j = -P_j A_j^T W r0
/// (A_i, A_j: the whitened Jacobians, r0: the residual at the IMU's prediction), which is the
/// filter's propagation and its update by the relative pose (a stochastic clone of the previous
/// pose, marginalised at once) in one linear solve.
/// Absolute poses correct the state as FilterFuser's kKalman does, with H = [H_pose, 0]: the
/// motion block moves through its correlation with the pose. They are gated alike, and a late one
/// rebuilds the history from its step (the links kept, the readings not needed again).
/// Without an IMU, ekf is FilterFuser, unchanged.
class InertialFilterFuser final : public FuserBase {
 public:
  /// @throws std::invalid_argument if the options are not valid or have no IMU.
  explicit InertialFilterFuser(const FuserOptions& options);

  [[nodiscard]] std::optional<PoseEstimate> Latest() const override;
  [[nodiscard]] std::optional<MotionEstimate> LatestMotion() const override;
  [[nodiscard]] std::vector<PoseEstimate> Trajectory() const override;

  using StateCovariance =
      Eigen::Matrix<double, kPoseTangentSize + kMotionSize, kPoseTangentSize + kMotionSize>;

 private:
  struct State {
    Pose3 T_M_C;
    Vector9d motion = Vector9d::Zero();
    StateCovariance P = StateCovariance::Zero();
  };
  /// How a step joins the one before it (empty for the first).
  struct Links {
    std::shared_ptr<ceres::CostFunction> inertial;    ///< ImuFactor or MotionStateChangeFactor.
    std::optional<ImuPreintegration> preintegration;  ///< With the ImuFactor.
    std::shared_ptr<ceres::CostFunction> odometry;    ///< nullptr for a state by the IMU alone.
    RelativePose relative;                            ///< The odometry, if any.
  };
  struct Step {
    int64_t t_ns = 0;
    State linked;  ///< After its links, before its absolute poses.
    State fused;   ///< After them.
    Links links;
    std::vector<AbsolutePose> applied;  ///< Accepted absolute poses at this step, by stamp.
  };

  void DoInitialize(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) override;
  void DoOdometry(const RelativePose& odometry) override;
  Verdict DoAbsolute(const AbsolutePose& measurement) override;
  void DoClear() override;
  void DoImu(const ImuSample& sample) override;
  bool DoInertialState(int64_t t_ns) override;

  /// A new step at t_ns after the latest, joined by the IMU and, if given, odometry.
  [[nodiscard]] Step MakeStep(int64_t t_ns, const RelativePose* odometry);
  /// Sets step.linked from the step before; false where the fusion fails (it stays as it was).
  bool Link(const State& from, Step* step) const;
  /// Where Link fails for new odometry: the pose propagated by it, the motion block by its random
  /// walk.
  void Propagate(const Step& from, Step* step) const;
  void Correct(const AbsolutePose& measurement, State* state) const;
  void Append(Step step);
  void Rebuild(std::size_t k);
  void RecordTail(std::size_t first_changed_step);
  [[nodiscard]] PoseEstimate EstimateOf(const Step& step) const;

  std::deque<Step> recent_;  ///< Steps within history_s of the latest, oldest first.
  std::vector<PoseEstimate> trajectory_;
  std::vector<ImuSample> imu_;  ///< On the camera's clock, from before the latest state.
};

}  // namespace mbfuse
