// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <deque>
#include <vector>

#include "mbfuse/estimator/fuser_base.h"

namespace mbfuse {

/// The recursive modes: one pose and its 6x6 covariance, propagated through odometry
///   x_k = x_{k-1} * z,   P_k = F P_{k-1} F^T + G Sigma_z G^T   (F, G: ComposeJacobian*)
/// and corrected by absolute poses in one of three ways:
///  - kNone (mode `odometry`): dead reckoning from the first absolute pose; later ones are ignored.
///  - kHardReset (mode `reset`, the paper): x = z_abs, P = Sigma_abs.
///  - kKalman (mode `ekf`): error-state Kalman update with H = I on the manifold tangent,
///    innovation nu = z_abs [-] x, K = P (P + R)^-1, x = x [+] K nu, Joseph-form covariance.
/// reset and ekf gate with the same 6-DoF chi-squared test as the smoother. A late absolute pose
/// (up to FuserOptions::history_s old) is applied at the stored step nearest its stamp and the
/// odometry since is replayed (robot_localization's approach).
class FilterFuser final : public FuserBase {
 public:
  enum class Update { kNone, kHardReset, kKalman };

  FilterFuser(Update update, const FuserOptions& options);

  [[nodiscard]] std::optional<PoseEstimate> Latest() const override;
  [[nodiscard]] std::vector<PoseEstimate> Trajectory() const override;

 private:
  struct Step {
    int64_t t_ns = 0;
    Pose3 x;
    Matrix6d P = Matrix6d::Zero();
    RelativePose odometry;  ///< The odometry that led into this step (unused for the first).
  };

  void DoInitialize(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) override;
  void DoOdometry(const RelativePose& odometry) override;
  Verdict DoAbsolute(const AbsolutePose& measurement) override;
  void DoClear() override;

  static void Propagate(const Step& from, Step* to);
  void RecordTail(std::size_t first_changed_step);

  Update update_;
  std::deque<Step> recent_;  ///< Steps within history_s of the latest, oldest first.
  std::vector<PoseEstimate> trajectory_;
};

}  // namespace mbfuse
