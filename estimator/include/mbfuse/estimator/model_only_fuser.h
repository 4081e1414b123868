// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <optional>
#include <vector>

#include "mbfuse/estimator/fuser.h"

namespace mbfuse {

/// Mode `model`: no fusion. The estimate at a stamp is the absolute pose given there, with its own
/// covariance; odometry, loop closures and partial poses are counted and ignored. This is the model
/// tracker alone, the baseline every fusion mode is compared with, behind the same interface so
/// that callers need no special case for it. Input is validated as in every mode (odometry must
/// chain), but unlike the others, Latest() does not move to an odometry's stamp.
class ModelOnlyFuser final : public Fuser {
 public:
  /// @throws std::invalid_argument if the options are not valid.
  explicit ModelOnlyFuser(const FuserOptions& options);

  void AddOdometry(const RelativePose& odometry) override;
  /// kInitialized for the first pose (and the first after Reset), then kAccepted. A pose at a
  /// stamp that already has one replaces it; a late one is inserted in stamp order.
  Verdict AddAbsolute(const AbsolutePose& measurement) override;
  void SetPose(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance) override;
  void Reset() override;

  /// The newest absolute pose (not extrapolated: there is no motion model).
  [[nodiscard]] std::optional<PoseEstimate> Latest() const override;
  /// One estimate per absolute pose, in stamp order.
  [[nodiscard]] std::vector<PoseEstimate> Trajectory() const override;
  [[nodiscard]] Diagnostics diagnostics() const override { return diagnostics_; }

 private:
  void Insert(int64_t t_ns, const Pose3& T_M_C, const Matrix6d& covariance);

  FuserOptions options_;
  Diagnostics diagnostics_;
  std::vector<PoseEstimate> trajectory_;       ///< Sorted by stamp.
  std::optional<int64_t> last_odometry_t_ns_;  ///< Where the next odometry must start.
};

}  // namespace mbfuse
