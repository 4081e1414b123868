// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mbfuse/factors/pose3.h"

namespace mbfuse {

/// Size of a motion parameter block, the IMU's part of a state: [v (3, m/s, the IMU's velocity in
/// M); b_g (3, rad/s, gyroscope bias); b_a (3, m/s^2, accelerometer bias)]. Euclidean.
constexpr int kMotionSize = 9;

using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;

/// One IMU reading in the IMU's own frame: angular rate [rad/s] and specific force [m/s^2] (an
/// accelerometer at rest with its z axis up reads +9.81 along z).
struct ImuSample {
  int64_t t_ns = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();
};

/// Continuous-time noise of an IMU, in Kalibr's names and units (imu.yaml): white noise
/// densities and bias random walks. The defaults are a BMI055-class MEMS IMU (a RealSense D435i's):
/// its datasheet's noise densities (0.014 deg/s/sqrt(Hz), 150 ug/sqrt(Hz)) and random walks of
/// the order Kalibr finds for such parts.
struct ImuNoise {
  double gyro_noise_density = 2.4e-4;   ///< [rad/s/sqrt(Hz)]
  double accel_noise_density = 1.5e-3;  ///< [m/s^2/sqrt(Hz)]
  double gyro_random_walk = 2.0e-5;     ///< [rad/s^2/sqrt(Hz)]
  double accel_random_walk = 3.0e-4;    ///< [m/s^3/sqrt(Hz)]

  /// Every value finite and > 0.
  [[nodiscard]] bool IsValid(std::string* why) const;
};

/// On-manifold preintegration of IMU readings between two states (Forster et al., "On-Manifold
/// Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017), at fixed linearisation
/// biases, with the first-order Jacobians of the deltas with respect to the biases and the
/// covariance of the deltas' noise.
///
/// With the IMU's orientation R, position p and velocity v in M and gravity g in M:
///   R_j = R_i dR,   v_j = v_i + g dt + R_i dv,   p_j = p_i + v_i dt + g dt^2 / 2 + R_i dp.
/// Each step integrates one reading held over dt, as Forster's Eq. 38 but with the specific force
/// turned by the rotation at the middle of the step, R_mid = dR Exp((w - b_g) dt / 2) (second
/// order; Euler's start-of-step rotation is first order):
///   dp += dv dt + R_mid (a - b_a) dt^2 / 2,   dv += R_mid (a - b_a) dt,   dR = dR Exp((w - b_g)
///   dt).
/// The covariance is over [dtheta, dv, dp] with the rotation noise on the right
/// (dR_measured = dR_true Exp(dtheta)).
class ImuPreintegration {
 public:
  ImuPreintegration(const Eigen::Vector3d& gyro_bias,
                    const Eigen::Vector3d& accel_bias,
                    const ImuNoise& noise);

  /// Integrates one reading held constant over dt_s (> 0).
  void Integrate(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, double dt_s);

  [[nodiscard]] double dt_s() const { return dt_s_; }
  [[nodiscard]] const Eigen::Quaterniond& delta_rotation() const { return delta_q_; }
  [[nodiscard]] const Eigen::Vector3d& delta_velocity() const { return delta_v_; }
  [[nodiscard]] const Eigen::Vector3d& delta_position() const { return delta_p_; }
  [[nodiscard]] const Matrix9d& covariance() const { return covariance_; }
  [[nodiscard]] const Eigen::Vector3d& gyro_bias() const { return gyro_bias_; }
  [[nodiscard]] const Eigen::Vector3d& accel_bias() const { return accel_bias_; }
  [[nodiscard]] const ImuNoise& noise() const { return noise_; }

  /// Bias Jacobians of the deltas (d delta / d bias, at the linearisation biases).
  [[nodiscard]] const Eigen::Matrix3d& dR_dbg() const { return dR_dbg_; }
  [[nodiscard]] const Eigen::Matrix3d& dv_dbg() const { return dv_dbg_; }
  [[nodiscard]] const Eigen::Matrix3d& dv_dba() const { return dv_dba_; }
  [[nodiscard]] const Eigen::Matrix3d& dp_dbg() const { return dp_dbg_; }
  [[nodiscard]] const Eigen::Matrix3d& dp_dba() const { return dp_dba_; }

  /// The IMU's pose and velocity at the end, from those at the start, at the linearisation
  /// biases.
  void Predict(const Pose3& T_M_Ii,
               const Eigen::Vector3d& v_i,
               const Eigen::Vector3d& gravity_M,
               Pose3* T_M_Ij,
               Eigen::Vector3d* v_j) const;

 private:
  Eigen::Vector3d gyro_bias_;
  Eigen::Vector3d accel_bias_;
  ImuNoise noise_;
  double dt_s_ = 0.0;
  Eigen::Quaterniond delta_q_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d delta_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d delta_p_ = Eigen::Vector3d::Zero();
  Matrix9d covariance_ = Matrix9d::Zero();
  Eigen::Matrix3d dR_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dba_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dba_ = Eigen::Matrix3d::Zero();
};

/// Whether `samples` (sorted by stamp) cover [t_from_ns, t_to_ns] with no gap longer than
/// max_gap_ns: a reading at most that far before t_from and after t_to, and between readings.
[[nodiscard]] bool ImuCovers(const std::vector<ImuSample>& samples,
                             int64_t t_from_ns,
                             int64_t t_to_ns,
                             int64_t max_gap_ns);

/// Preintegrates the readings over [t_from_ns, t_to_ns] (t_from < t_to; samples sorted by stamp,
/// at least one). The interval is cut at every reading's stamp, and each piece integrates the
/// readings interpolated linearly to its midpoint (held beyond the first and the last reading).
ImuPreintegration PreintegrateBetween(const std::vector<ImuSample>& samples,
                                      int64_t t_from_ns,
                                      int64_t t_to_ns,
                                      const Eigen::Vector3d& gyro_bias,
                                      const Eigen::Vector3d& accel_bias,
                                      const ImuNoise& noise);

}  // namespace mbfuse
