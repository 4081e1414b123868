// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/factors/imu_factor.h"

#include <cmath>

namespace mbfuse {
namespace {

using Matrix3 = Eigen::Matrix3d;
using RowMajor15x7 = Eigen::Matrix<double, 15, kPoseSize, Eigen::RowMajor>;
using RowMajor15x9 = Eigen::Matrix<double, 15, kMotionSize, Eigen::RowMajor>;

// d(q * Exp(dtheta)) / d(dtheta) at 0, in the block's [qx qy qz qw] order, times 4: the rotation
// part of the pseudo-inverse of the manifold's plus Jacobian (P^T P = diag(I, I/4) for a unit q).
// Tangent Jacobians times it are ambient Jacobians that Ceres maps back to the same tangent ones.
Eigen::Matrix<double, 3, 4> TangentToQuaternion(const Eigen::Quaterniond& q) {
  Eigen::Matrix<double, 3, 4> m;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
    const Eigen::Vector3d xyz = q.w() * e + q.vec().cross(e);
    m.row(k) << 2.0 * xyz.transpose(), -2.0 * q.vec()(k);
  }
  return m;
}

// Unwhitened 15 x 6 tangent Jacobian (w.r.t. [dp; dtheta] of the camera) into the whitened
// ambient 15 x 7 one.
void WritePoseJacobian(const Eigen::Matrix<double, 15, 6>& tangent,
                       const Eigen::Quaterniond& q_M_C,
                       double* out) {
  Eigen::Map<RowMajor15x7> J(out);
  J.leftCols<3>() = tangent.leftCols<3>();
  J.rightCols<4>() = tangent.rightCols<3>() * TangentToQuaternion(q_M_C);
}

}  // namespace

ImuFactor::ImuFactor(const ImuPreintegration& preintegration,
                     const Pose3& T_C_I,
                     const Eigen::Vector3d& gravity_M)
    : pre_(preintegration),
      T_C_I_(T_C_I),
      gravity_M_(gravity_M),
      S_(SqrtInformationFromCovariance(preintegration.covariance())),
      inverse_sigma_gw_(
          1.0 / (preintegration.noise().gyro_random_walk * std::sqrt(preintegration.dt_s()))),
      inverse_sigma_aw_(
          1.0 / (preintegration.noise().accel_random_walk * std::sqrt(preintegration.dt_s()))) {}

bool ImuFactor::Evaluate(double const* const* parameters,
                         double* residuals,
                         double** jacobians) const {
  // Normalised, so that the residual is a smooth function of the quaternions off the unit sphere
  // too (numeric differentiation steps off it).
  Pose3 T_M_Ci = Pose3::Map(parameters[0]);
  Pose3 T_M_Cj = Pose3::Map(parameters[1]);
  T_M_Ci.Normalize();
  T_M_Cj.Normalize();
  const Eigen::Map<const Vector9d> m_i(parameters[2]);
  const Eigen::Map<const Vector9d> m_j(parameters[3]);
  const Pose3 T_M_Ii = T_M_Ci * T_C_I_;
  const Pose3 T_M_Ij = T_M_Cj * T_C_I_;
  const Matrix3 R_i = T_M_Ii.rotation().toRotationMatrix();
  const Matrix3 R_j = T_M_Ij.rotation().toRotationMatrix();
  const Eigen::Vector3d v_i = m_i.head<3>();
  const Eigen::Vector3d v_j = m_j.head<3>();
  const Eigen::Vector3d dbg = m_i.segment<3>(3) - pre_.gyro_bias();
  const Eigen::Vector3d dba = m_i.tail<3>() - pre_.accel_bias();
  const double dt = pre_.dt_s();

  const Eigen::Vector3d bias_turn = pre_.dR_dbg() * dbg;
  const Eigen::Quaterniond dq = pre_.delta_rotation() * ExpSO3<double>(bias_turn);
  const Eigen::Vector3d dv = pre_.delta_velocity() + pre_.dv_dbg() * dbg + pre_.dv_dba() * dba;
  const Eigen::Vector3d dp = pre_.delta_position() + pre_.dp_dbg() * dbg + pre_.dp_dba() * dba;
  const Eigen::Quaterniond q_E = dq.conjugate() * T_M_Ii.rotation().conjugate() * T_M_Ij.rotation();
  const Eigen::Vector3d e_R = LogSO3<double>(q_E);
  const Matrix3 E = q_E.toRotationMatrix();
  const Eigen::Vector3d velocity_change = R_i.transpose() * (v_j - v_i - gravity_M_ * dt);
  const Eigen::Vector3d position_change =
      R_i.transpose() *
      (T_M_Ij.translation() - T_M_Ii.translation() - v_i * dt - 0.5 * gravity_M_ * dt * dt);
  Vector9d e;
  e << e_R, velocity_change - dv, position_change - dp;
  Eigen::Map<Eigen::Matrix<double, 15, 1>> r(residuals);
  r.head<9>() = S_ * e;
  r.segment<3>(9) = inverse_sigma_gw_ * (m_j.segment<3>(3) - m_i.segment<3>(3));
  r.tail<3>() = inverse_sigma_aw_ * (m_j.tail<3>() - m_i.tail<3>());
  if (jacobians == nullptr) {
    return true;
  }

  // Unwhitened Jacobians of e over the IMU's perturbations: phi (R Exp(phi)), dp (p + dp, in M),
  // the velocity and the biases (docs/estimator.md).
  const Matrix3 Jr_inv = RightJacobianInverseSO3(e_R);
  Eigen::Matrix<double, 9, 3> d_phi_i = Eigen::Matrix<double, 9, 3>::Zero();
  d_phi_i.topRows<3>() = -Jr_inv * R_j.transpose() * R_i;
  d_phi_i.middleRows<3>(3) = Hat<double>(velocity_change);
  d_phi_i.bottomRows<3>() = Hat<double>(position_change);
  Eigen::Matrix<double, 9, 3> d_phi_j = Eigen::Matrix<double, 9, 3>::Zero();
  d_phi_j.topRows<3>() = Jr_inv;
  Eigen::Matrix<double, 9, 3> d_p_i = Eigen::Matrix<double, 9, 3>::Zero();
  d_p_i.bottomRows<3>() = -R_i.transpose();
  const Eigen::Matrix<double, 9, 3> d_p_j = -d_p_i;

  // The camera's perturbation moves the IMU: phi = R_CI^T dtheta, dp_I = dp - R_MC [t_CI]x dtheta.
  const Matrix3 R_CI = T_C_I_.rotation().toRotationMatrix();
  const auto camera_tangent = [&](const Eigen::Matrix<double, 9, 3>& d_phi,
                                  const Eigen::Matrix<double, 9, 3>& d_p,
                                  const Pose3& T_M_C) {
    Eigen::Matrix<double, 15, 6> J = Eigen::Matrix<double, 15, 6>::Zero();
    J.topLeftCorner<9, 3>() = S_ * d_p;
    J.topRightCorner<9, 3>() =
        S_ * (d_phi * R_CI.transpose() -
              d_p * T_M_C.rotation().toRotationMatrix() * Hat<double>(T_C_I_.translation()));
    return J;
  };
  if (jacobians[0] != nullptr) {
    WritePoseJacobian(camera_tangent(d_phi_i, d_p_i, T_M_Ci), T_M_Ci.rotation(), jacobians[0]);
  }
  if (jacobians[1] != nullptr) {
    WritePoseJacobian(camera_tangent(d_phi_j, d_p_j, T_M_Cj), T_M_Cj.rotation(), jacobians[1]);
  }
  if (jacobians[2] != nullptr) {
    Eigen::Matrix<double, 9, 9> d_m = Eigen::Matrix<double, 9, 9>::Zero();
    d_m.block<3, 3>(3, 0) = -R_i.transpose();
    d_m.block<3, 3>(6, 0) = -R_i.transpose() * dt;
    d_m.block<3, 3>(0, 3) = -Jr_inv * E.transpose() * RightJacobianSO3(bias_turn) * pre_.dR_dbg();
    d_m.block<3, 3>(3, 3) = -pre_.dv_dbg();
    d_m.block<3, 3>(6, 3) = -pre_.dp_dbg();
    d_m.block<3, 3>(3, 6) = -pre_.dv_dba();
    d_m.block<3, 3>(6, 6) = -pre_.dp_dba();
    Eigen::Map<RowMajor15x9> J(jacobians[2]);
    J.setZero();
    J.topRows<9>() = S_ * d_m;
    J.block<3, 3>(9, 3) = -inverse_sigma_gw_ * Matrix3::Identity();
    J.block<3, 3>(12, 6) = -inverse_sigma_aw_ * Matrix3::Identity();
  }
  if (jacobians[3] != nullptr) {
    Eigen::Map<RowMajor15x9> J(jacobians[3]);
    J.setZero();
    J.block<9, 3>(0, 0) = S_.middleCols<3>(3) * R_i.transpose();
    J.block<3, 3>(9, 3) = inverse_sigma_gw_ * Matrix3::Identity();
    J.block<3, 3>(12, 6) = inverse_sigma_aw_ * Matrix3::Identity();
  }
  return true;
}

}  // namespace mbfuse
