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

/// A partial absolute pose whose error is correlated with an earlier partial one's, as
/// CorrelatedAbsolutePoseFactor's (a first-order Gauss-Markov process), seen along the newer
/// measurement's observed directions:
///   r = S_w * (e_now - rho * e_prev),   S_w = S_now / sqrt(1 - rho^2)
/// e_j = T_j [-] T_j_meas. Only meaningful where the earlier measurement observed the directions
/// the newer one does (along the others its T_meas is no measurement): the caller checks that.
/// Depth aligned to the same walls from nearby poses makes the same error again: each fix then
/// adds what the last one's error does not explain. Blocks: T_prev, T_now (Pose3).
class CorrelatedPartialAbsolutePoseFactor {
 public:
  CorrelatedPartialAbsolutePoseFactor(const Pose3& T_prev_meas,
                                      const Pose3& T_now_meas,
                                      double rho,
                                      const Eigen::Matrix<double, Eigen::Dynamic, 6>& S_w)
      : T_prev_meas_(T_prev_meas), T_now_meas_(T_now_meas), rho_(rho), S_w_(S_w) {}

  template <typename T>
  bool operator()(T const* const* blocks, T* residuals) const {
    const Vector6T<T> e_prev = PoseMinus<T>(Pose3T<T>::Map(blocks[0]), T_prev_meas_.Cast<T>());
    const Vector6T<T> e_now = PoseMinus<T>(Pose3T<T>::Map(blocks[1]), T_now_meas_.Cast<T>());
    const Vector6T<T> innovation = e_now - T(rho_) * e_prev;
    for (Eigen::Index i = 0; i < S_w_.rows(); ++i) {
      residuals[i] = T(0);
      for (int k = 0; k < 6; ++k) residuals[i] += T(S_w_(i, k)) * innovation[k];
    }
    return true;
  }

  /// S_now: the newer measurement's own square-root information (SqrtOfSingularInformation);
  /// rho in [0, 1). Throws std::invalid_argument when S_now has no row or rho is out of range.
  static std::unique_ptr<ceres::CostFunction> Create(
      const Pose3& T_prev_meas,
      const Pose3& T_now_meas,
      double rho,
      const Eigen::Matrix<double, Eigen::Dynamic, 6>& S_now);

 private:
  Pose3 T_prev_meas_;
  Pose3 T_now_meas_;
  double rho_;
  Eigen::Matrix<double, Eigen::Dynamic, 6> S_w_;
};

/// Whether every direction that S_now observes is (within `max_sine`, the sine of the angle
/// between a direction and the space) one that S_earlier observed too: both are
/// SqrtOfSingularInformation rows, over the pose tangent (a radian counts as a metre).
bool ObservesWithin(const Eigen::Matrix<double, Eigen::Dynamic, 6>& S_now,
                    const Eigen::Matrix<double, Eigen::Dynamic, 6>& S_earlier,
                    double max_sine);

}  // namespace mbfuse
