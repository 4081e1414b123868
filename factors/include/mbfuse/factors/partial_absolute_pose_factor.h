// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>

#include <ceres/dynamic_autodiff_cost_function.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// The square root of a positive semi-definite information matrix that may be singular: the r x 6
/// matrix S with S^T S = W, one row per observed direction (eigenvalues of W above
/// `relative_threshold` times the largest; r = 0 for W = 0). Used for measurements that constrain
/// only part of the pose, such as depth aligned to the walls of a corridor (nothing along it).
/// Throws std::invalid_argument if W is not finite and symmetric, or has a clearly negative
/// eigenvalue.
Eigen::Matrix<double, Eigen::Dynamic, 6> SqrtOfSingularInformation(
    const Matrix6d& information, double relative_threshold = 1e-9);

/// An absolute pose that observes only some directions of the pose (rank r <= 6 information):
///   e = T_M_C [-] T_M_C_meas = [ t - t_meas ; Log(q_meas^-1 * q) ]   (AbsolutePoseFactor's e)
///   r = S * e      (r x 1, S from SqrtOfSingularInformation: whitened along observed directions)
/// Moving the state along a null direction of W changes no residual: nothing is invented there.
/// Blocks: T_M_C, Pose3 [tx ty tz qx qy qz qw] on Pose3Manifold.
class PartialAbsolutePoseFactor {
 public:
  PartialAbsolutePoseFactor(const Pose3& T_meas, const Eigen::Matrix<double, Eigen::Dynamic, 6>& S)
      : T_meas_(T_meas), S_(S) {}

  template <typename T>
  bool operator()(T const* const* blocks, T* residuals) const {
    const Vector6T<T> e = PoseMinus<T>(Pose3T<T>::Map(blocks[0]), T_meas_.Cast<T>());
    for (Eigen::Index i = 0; i < S_.rows(); ++i) {
      residuals[i] = T(0);
      for (int k = 0; k < 6; ++k) residuals[i] += T(S_(i, k)) * e[k];
    }
    return true;
  }

  /// Throws std::invalid_argument when S has no row (nothing observed).
  static std::unique_ptr<ceres::CostFunction> Create(
      const Pose3& T_meas, const Eigen::Matrix<double, Eigen::Dynamic, 6>& S);

 private:
  Pose3 T_meas_;
  Eigen::Matrix<double, Eigen::Dynamic, 6> S_;
};

}  // namespace mbfuse
