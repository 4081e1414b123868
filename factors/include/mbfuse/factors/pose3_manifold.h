// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <ceres/autodiff_manifold.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// Plus and Minus of R^3 x SO(3) with right perturbation (docs/conventions.md), for
/// ceres::AutoDiffManifold.
///   x [+] d = (t + dp, q * Exp(dtheta)),   y [-] x = (t_y - t_x, Log(q_x^-1 * q_y)).
/// Full-angle tangent, so covariances are in metres and radians. Minus returns the short rotation,
/// so Plus(x, Minus(y, x)) equals y up to the quaternion's sign.
struct Pose3PlusMinus {
  template <typename T>
  bool Plus(const T* x, const T* delta, T* x_plus_delta) const {
    const Vector6T<T> d = Eigen::Map<const Vector6T<T>>(delta);
    PosePlus<T>(Pose3T<T>::Map(x), d).Write(x_plus_delta);
    return true;
  }
  template <typename T>
  bool Minus(const T* y, const T* x, T* y_minus_x) const {
    Eigen::Map<Vector6T<T>> y_minus_x_map(y_minus_x);
    y_minus_x_map = PoseMinus<T>(Pose3T<T>::Map(y), Pose3T<T>::Map(x));
    return true;
  }
};

/// The one pose manifold of mbfuse, for every Pose3 parameter block.
using Pose3Manifold = ceres::AutoDiffManifold<Pose3PlusMinus, kPoseSize, kPoseTangentSize>;

}  // namespace mbfuse
