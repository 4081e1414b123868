// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mbfuse {

/// Size of a pose parameter block: [tx ty tz qx qy qz qw] (Eigen's coefficient order).
constexpr int kPoseSize = 7;
/// Size of the pose tangent: [dp (metres, in the parent frame); dtheta (radians, in the child
/// frame)].
constexpr int kPoseTangentSize = 6;

template <typename T>
using Vector3T = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Vector6T = Eigen::Matrix<T, 6, 1>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// Exp map of SO(3) as a unit quaternion: q = [cos(|w|/2), sin(|w|/2) w/|w|].
/// Uses a Taylor series near zero so that automatic derivatives stay finite at w = 0.
template <typename T>
Eigen::Quaternion<T> ExpSO3(const Vector3T<T>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta_sq = w.squaredNorm();
  T real;
  T imag_factor;  // sin(theta/2) / theta
  if (theta_sq < T(1e-10)) {
    real = T(1.0) - theta_sq / T(8.0);
    imag_factor = T(0.5) - theta_sq / T(48.0);
  } else {
    const T theta = sqrt(theta_sq);
    real = cos(theta / T(2.0));
    imag_factor = sin(theta / T(2.0)) / theta;
  }
  return Eigen::Quaternion<T>(real, imag_factor * w.x(), imag_factor * w.y(), imag_factor * w.z());
}

/// Log map of SO(3): the rotation vector of q, with angle in [0, pi] (q and -q give the same
/// result). The quaternion need not be exactly unit; its norm cancels.
template <typename T>
Vector3T<T> LogSO3(const Eigen::Quaternion<T>& q_in) {
  using std::atan2;
  using std::sqrt;
  // q and -q are the same rotation; choose w >= 0 so the angle is the short way round.
  const T sign = q_in.w() < T(0.0) ? T(-1.0) : T(1.0);
  const T w = sign * q_in.w();
  const Vector3T<T> v = sign * q_in.vec();
  const T n_sq = v.squaredNorm();
  if (n_sq < T(1e-10) * w * w) {
    // theta/sin(theta/2) * v with theta = 2 atan(n/w): series in n/w.
    return (T(2.0) / w) * (T(1.0) - n_sq / (T(3.0) * w * w)) * v;
  }
  const T n = sqrt(n_sq);
  return (T(2.0) * atan2(n, w) / n) * v;
}

/// Skew-symmetric matrix: Hat(a) * b = a x b.
template <typename T>
Eigen::Matrix<T, 3, 3> Hat(const Vector3T<T>& a) {
  Eigen::Matrix<T, 3, 3> m;
  m << T(0), -a.z(), a.y(), a.z(), T(0), -a.x(), -a.y(), a.x(), T(0);
  return m;
}

/// Right Jacobian of SO(3): Exp(w + dw) = Exp(w) * Exp(J_r(w) dw) to first order (Sola et al.
/// 2018, Eq. 143). J_r(w) = I - (1 - cos t)/t^2 [w]x + (t - sin t)/t^3 [w]x^2, t = |w|.
inline Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& w) {
  const double t_sq = w.squaredNorm();
  const Eigen::Matrix3d W = Hat<double>(w);
  if (t_sq < 1e-8) {
    return Eigen::Matrix3d::Identity() - 0.5 * W + (1.0 / 6.0) * W * W;
  }
  const double t = std::sqrt(t_sq);
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(t)) / t_sq * W +
         (t - std::sin(t)) / (t_sq * t) * W * W;
}

/// Inverse of RightJacobianSO3 (Sola et al. 2018, Eq. 144): Log(Exp(w) Exp(dw)) = w + J_r^-1(w) dw
/// to first order. J_r^-1(w) = I + [w]x / 2 + (1/t^2 - (1 + cos t)/(2 t sin t)) [w]x^2; |w| < pi.
inline Eigen::Matrix3d RightJacobianInverseSO3(const Eigen::Vector3d& w) {
  const double t_sq = w.squaredNorm();
  const Eigen::Matrix3d W = Hat<double>(w);
  if (t_sq < 1e-8) {
    return Eigen::Matrix3d::Identity() + 0.5 * W + (1.0 / 12.0) * W * W;
  }
  const double t = std::sqrt(t_sq);
  return Eigen::Matrix3d::Identity() + 0.5 * W +
         (1.0 / t_sq - (1.0 + std::cos(t)) / (2.0 * t * std::sin(t))) * W * W;
}

/// A rigid transform T_a_b (maps points from frame b to frame a), stored as translation and unit
/// quaternion. Templated so that the same code runs on doubles and on Ceres Jets.
template <typename T>
class Pose3T {
 public:
  Pose3T() : t_(Vector3T<T>::Zero()), q_(Eigen::Quaternion<T>::Identity()) {}
  Pose3T(const Vector3T<T>& translation, const Eigen::Quaternion<T>& rotation)
      : t_(translation), q_(rotation) {}

  static Pose3T Identity() { return Pose3T(); }

  /// Reads a parameter block [tx ty tz qx qy qz qw].
  static Pose3T Map(const T* block) {
    return Pose3T(Vector3T<T>(block[0], block[1], block[2]),
                  Eigen::Quaternion<T>(block[6], block[3], block[4], block[5]));
  }
  /// Writes a parameter block [tx ty tz qx qy qz qw].
  void Write(T* block) const {
    block[0] = t_.x();
    block[1] = t_.y();
    block[2] = t_.z();
    block[3] = q_.x();
    block[4] = q_.y();
    block[5] = q_.z();
    block[6] = q_.w();
  }
  Eigen::Matrix<T, kPoseSize, 1> ToVector() const {
    Eigen::Matrix<T, kPoseSize, 1> v;
    Write(v.data());
    return v;
  }

  const Vector3T<T>& translation() const { return t_; }
  const Eigen::Quaternion<T>& rotation() const { return q_; }
  Eigen::Matrix<T, 3, 3> RotationMatrix() const { return q_.toRotationMatrix(); }

  Pose3T Inverse() const {
    const Eigen::Quaternion<T> q_inv = q_.conjugate();
    return Pose3T(-(q_inv * t_), q_inv);
  }
  Pose3T operator*(const Pose3T& other) const { return Pose3T(t_ + q_ * other.t_, q_ * other.q_); }
  Vector3T<T> operator*(const Vector3T<T>& p) const { return t_ + q_ * p; }

  template <typename U>
  Pose3T<U> Cast() const {
    return Pose3T<U>(t_.template cast<U>(), q_.template cast<U>());
  }

  /// Re-normalises the quaternion (after arithmetic that may let its norm drift).
  void Normalize() { q_.normalize(); }

 private:
  Vector3T<T> t_;
  Eigen::Quaternion<T> q_;
};

using Pose3 = Pose3T<double>;

/// The manifold's plus: T [+] d = (t + dp, q * Exp(dtheta)). dp is in the parent frame, dtheta in
/// the child frame (right perturbation), as in docs/conventions.md.
template <typename T>
Pose3T<T> PosePlus(const Pose3T<T>& x, const Vector6T<T>& delta) {
  return Pose3T<T>(x.translation() + delta.template head<3>(),
                   x.rotation() * ExpSO3<T>(delta.template tail<3>()));
}

/// Non-template overload for doubles, so that Eigen expressions convert without deduction.
inline Pose3T<double> PosePlus(const Pose3T<double>& x, const Vector6d& delta) {
  return PosePlus<double>(x, delta);
}

/// The manifold's minus: y [-] x = [t_y - t_x; Log(q_x^-1 q_y)]. Inverse of PosePlus for rotations
/// shorter than pi: PosePlus(x, PoseMinus(y, x)) == y up to the sign of the quaternion.
template <typename T>
Vector6T<T> PoseMinus(const Pose3T<T>& y, const Pose3T<T>& x) {
  Vector6T<T> d;
  d.template head<3>() = y.translation() - x.translation();
  d.template tail<3>() = LogSO3<T>(x.rotation().conjugate() * y.rotation());
  return d;
}

/// Geodesic interpolation on the manifold: x_a [+] alpha * (x_b [-] x_a). alpha in [0, 1].
template <typename T>
Pose3T<T> PoseInterpolate(const Pose3T<T>& x_a, const Pose3T<T>& x_b, const T& alpha) {
  return PosePlus<T>(x_a, Vector6T<T>(alpha * PoseMinus<T>(x_b, x_a)));
}

/// Jacobians of the composition C = A * B in the manifold's tangent (first order, exact at the
/// linearisation point):  dC = J_C_A * dA + J_C_B * dB.
///   J_C_A = [[I, -R_A Hat(t_B)], [0, R_B^T]],   J_C_B = [[R_A, 0], [0, I]].
/// Used to propagate covariance through odometry and extrinsics.
inline Matrix6d ComposeJacobianLeft(const Pose3& A, const Pose3& B) {
  Matrix6d J = Matrix6d::Zero();
  J.topLeftCorner<3, 3>().setIdentity();
  J.topRightCorner<3, 3>() = -A.RotationMatrix() * Hat<double>(B.translation());
  J.bottomRightCorner<3, 3>() = B.RotationMatrix().transpose();
  return J;
}
inline Matrix6d ComposeJacobianRight(const Pose3& A, const Pose3& /*B*/) {
  Matrix6d J = Matrix6d::Zero();
  J.topLeftCorner<3, 3>() = A.RotationMatrix();
  J.bottomRightCorner<3, 3>().setIdentity();
  return J;
}

}  // namespace mbfuse
