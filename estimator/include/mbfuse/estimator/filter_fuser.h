// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <deque>
#include <vector>

#include "mbfuse/estimator/fuser_base.h"

namespace mbfuse {

/// The recursive modes: one pose and its 6x6 covariance, propagated through odometry
///   x_k = x_{k-1} * z,   P_k = F P_{k-1} F^T + G Sigma_z G^T   (F, G: ComposeJacobian*)
/// and corrected by absolute poses z in one of three ways:
///  - kNone (mode `odometry`): dead reckoning from the first absolute pose; later ones are ignored.
///  - kHardReset (modes `reset`, the paper, and `reset_gated`): x = z, P = Sigma_z.
///  - kKalman (mode `ekf`): error-state Kalman update on the manifold tangent (docs/estimator.md):
///      e = x [-] z,  H = de/d(delta) = blockdiag(I, J_r^-1(e_theta)),  S = H P H^T + Sigma_z,
///      K = P H^T S^-1,  delta = -K e,  x+ = x [+] delta,
///      P+ = G [(I - K H) P (I - K H)^T + K Sigma_z K^T] G^T,  G = blockdiag(I, J_r(delta_theta))
///    where G moves the covariance from the tangent at x to the tangent at x+ (the error-state
///    reset).
/// With gating on (ekf, reset_gated) a pose is first tested with the chi-squared gate on
/// e^T S^-1 e; the paper's reset takes every pose.
///
/// Every accepted absolute pose is stored with the step nearest its stamp. A late one (up to
/// FuserOptions::history_s old) rebuilds the history from that step: each step is predicted from
/// the one before and corrected by all of its stored poses in stamp order, so the result is the
/// same as if the poses had arrived in stamp order (robot_localization's approach).
class FilterFuser final : public FuserBase {
 public:
  enum class Update { kNone, kHardReset, kKalman };
  enum class Gate { kChiSquared, kNone };

  FilterFuser(Update update, const FuserOptions& options, Gate gate = Gate::kChiSquared);

  [[nodiscard]] std::optional<PoseEstimate> Latest() const override;
  [[nodiscard]] std::vector<PoseEstimate> Trajectory() const override;

 private:
  struct Step {
    int64_t t_ns = 0;
    Pose3 predicted_x;  ///< Before this step's absolute poses.
    Matrix6d predicted_P = Matrix6d::Zero();
    Pose3 x;  ///< After them.
    Matrix6d P = Matrix6d::Zero();
    RelativePose odometry;  ///< The odometry that led into this step (unused for the first).
    std::vector<AbsolutePose> applied;  ///< Accepted absolute poses at this step, by stamp.
  };

  void DoInitialize(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) override;
  void DoOdometry(const RelativePose& odometry) override;
  Verdict DoAbsolute(const AbsolutePose& measurement) override;
  void DoClear() override;

  static void Predict(const Step& from, Step* to);
  /// Corrects (x, P) by one absolute pose.
  void Correct(const AbsolutePose& measurement, Pose3* x, Matrix6d* P) const;
  /// Sets step k from its prediction and stored poses, and propagates to the end.
  void Rebuild(std::size_t k);
  void RecordTail(std::size_t first_changed_step);
  [[nodiscard]] PoseEstimate EstimateOf(const Step& step) const;

  Update update_;
  Gate gate_;
  std::deque<Step> recent_;  ///< Steps within history_s of the latest, oldest first.
  std::vector<PoseEstimate> trajectory_;
};

}  // namespace mbfuse
