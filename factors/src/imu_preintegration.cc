// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/factors/imu_preintegration.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mbfuse {
namespace {

constexpr double kIntegrationVariance = 1e-8;  // [m^2/s]

bool PositiveFinite(double value) { return std::isfinite(value) && value > 0.0; }

// The reading at the middle of [t_start_ns, t_end_ns], interpolated linearly between
// samples[next - 1] and samples[next] (`next`: the first reading after t_start_ns, or
// samples.size(); held beyond the first and the last). Stamps are taken relative to the earlier
// reading: a double holds an epoch stamp (~1.7e18 ns) to 256 ns only.
ImuSample InterpolateAt(const std::vector<ImuSample>& samples,
                        std::size_t next,
                        int64_t t_start_ns,
                        int64_t t_end_ns) {
  if (next == 0) {
    return samples.front();
  }
  if (next >= samples.size()) {
    return samples.back();
  }
  const ImuSample& a = samples[next - 1];
  const ImuSample& b = samples[next];
  const double since_a =
      static_cast<double>(t_start_ns - a.t_ns) + 0.5 * static_cast<double>(t_end_ns - t_start_ns);
  const double s = since_a / static_cast<double>(b.t_ns - a.t_ns);
  ImuSample out;
  out.t_ns = t_start_ns + (t_end_ns - t_start_ns) / 2;
  out.gyro = (1.0 - s) * a.gyro + s * b.gyro;
  out.accel = (1.0 - s) * a.accel + s * b.accel;
  return out;
}

}  // namespace

bool ImuNoise::IsValid(std::string* why) const {
  const bool valid = PositiveFinite(gyro_noise_density) && PositiveFinite(accel_noise_density) &&
                     PositiveFinite(gyro_random_walk) && PositiveFinite(accel_random_walk);
  if (!valid && why != nullptr) {
    *why = "the IMU's noise densities and random walks must be finite and > 0";
  }
  return valid;
}

ImuPreintegration::ImuPreintegration(const Eigen::Vector3d& gyro_bias,
                                     const Eigen::Vector3d& accel_bias,
                                     const ImuNoise& noise)
    : gyro_bias_(gyro_bias), accel_bias_(accel_bias), noise_(noise) {
  std::string why;
  if (!noise.IsValid(&why) || !gyro_bias.allFinite() || !accel_bias.allFinite()) {
    throw std::invalid_argument("ImuPreintegration: " +
                                (why.empty() ? std::string("the biases must be finite") : why));
  }
}

void ImuPreintegration::Integrate(const Eigen::Vector3d& gyro,
                                  const Eigen::Vector3d& accel,
                                  double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s) || !gyro.allFinite() || !accel.allFinite()) {
    throw std::invalid_argument("ImuPreintegration::Integrate: a reading must be finite, dt > 0");
  }
  const Eigen::Vector3d w = gyro - gyro_bias_;
  const Eigen::Vector3d a = accel - accel_bias_;
  const Eigen::Matrix3d dR = delta_q_.toRotationMatrix();  // Before this step.
  const Eigen::Matrix3d a_hat = Hat<double>(a);
  const Eigen::Vector3d w_dt = w * dt_s;
  const Eigen::Matrix3d step_R = ExpSO3<double>(w_dt).toRotationMatrix();
  const Eigen::Matrix3d half_R = ExpSO3<double>(0.5 * w_dt).toRotationMatrix();
  const Eigen::Matrix3d Jr = RightJacobianSO3(w_dt);
  const Eigen::Matrix3d Jr_half = RightJacobianSO3(0.5 * w_dt);
  // The specific force is rotated by the rotation at the middle of the step, not at its start:
  // Euler's start-of-step rotation errs by g |w| dt / 2 per second (2.5 cm/s per second at 200 Hz
  // and 1 rad/s, three sigma of a BMI055 over a 30 Hz frame); the midpoint's error is second order.
  const Eigen::Matrix3d mid_R = dR * half_R;
  const Eigen::Matrix3d dR_dbg_mid = half_R.transpose() * dR_dbg_ - Jr_half * (0.5 * dt_s);
  const double dt2 = dt_s * dt_s;

  // Noise over [dtheta, dv, dp] (Forster's Eq. 59-63, with the midpoint rotation): the rotation
  // error at the middle of the step is half_R^T dtheta + Jr_half dt/2 n_g, and it turns the
  // specific force: dv gains -mid_R [a]x (that) dt.
  Matrix9d A = Matrix9d::Identity();
  A.block<3, 3>(0, 0) = step_R.transpose();
  A.block<3, 3>(3, 0) = -mid_R * a_hat * half_R.transpose() * dt_s;
  A.block<3, 3>(6, 0) = 0.5 * A.block<3, 3>(3, 0) * dt_s;
  A.block<3, 3>(6, 3) = Eigen::Matrix3d::Identity() * dt_s;
  Eigen::Matrix<double, 9, 3> B_g = Eigen::Matrix<double, 9, 3>::Zero();
  B_g.block<3, 3>(0, 0) = Jr * dt_s;
  B_g.block<3, 3>(3, 0) = -mid_R * a_hat * Jr_half * (0.5 * dt2);
  B_g.block<3, 3>(6, 0) = 0.5 * B_g.block<3, 3>(3, 0) * dt_s;
  Eigen::Matrix<double, 9, 3> B_a = Eigen::Matrix<double, 9, 3>::Zero();
  B_a.block<3, 3>(3, 0) = mid_R * dt_s;
  B_a.block<3, 3>(6, 0) = 0.5 * mid_R * dt2;
  // White noise of density sigma, held over dt, has variance sigma^2 / dt.
  const double var_g = noise_.gyro_noise_density * noise_.gyro_noise_density / dt_s;
  const double var_a = noise_.accel_noise_density * noise_.accel_noise_density / dt_s;
  covariance_ = A * covariance_ * A.transpose() + var_g * B_g * B_g.transpose() +
                var_a * B_a * B_a.transpose();
  // The position takes the same noise as the velocity, a step later: over a few readings their
  // covariance is nearly singular. A small integration noise keeps it invertible (as GTSAM's
  // integrationCovariance does); 1e-4 m/sqrt(s) is 18 um over a 30 Hz frame.
  covariance_.block<3, 3>(6, 6) += kIntegrationVariance * dt_s * Eigen::Matrix3d::Identity();

  // Bias Jacobians (Forster's Appendix B, with the midpoint rotation): the exact derivatives of
  // this step's arithmetic, each from the previous step's values.
  dp_dba_ += dv_dba_ * dt_s - 0.5 * mid_R * dt2;
  dp_dbg_ += dv_dbg_ * dt_s - 0.5 * mid_R * a_hat * dR_dbg_mid * dt2;
  dv_dba_ -= mid_R * dt_s;
  dv_dbg_ -= mid_R * a_hat * dR_dbg_mid * dt_s;
  dR_dbg_ = step_R.transpose() * dR_dbg_ - Jr * dt_s;

  delta_p_ += delta_v_ * dt_s + 0.5 * mid_R * a * dt2;
  delta_v_ += mid_R * a * dt_s;
  delta_q_ = (delta_q_ * ExpSO3<double>(w_dt)).normalized();
  dt_s_ += dt_s;
}

void ImuPreintegration::Predict(const Pose3& T_M_Ii,
                                const Eigen::Vector3d& v_i,
                                const Eigen::Vector3d& gravity_M,
                                Pose3* T_M_Ij,
                                Eigen::Vector3d* v_j) const {
  const Eigen::Quaterniond& q_i = T_M_Ii.rotation();
  const Eigen::Vector3d p_j =
      T_M_Ii.translation() + v_i * dt_s_ + 0.5 * gravity_M * dt_s_ * dt_s_ + q_i * delta_p_;
  *v_j = v_i + gravity_M * dt_s_ + q_i * delta_v_;
  *T_M_Ij = Pose3(p_j, (q_i * delta_q_).normalized());
}

bool ImuCovers(const std::vector<ImuSample>& samples,
               int64_t t_from_ns,
               int64_t t_to_ns,
               int64_t max_gap_ns) {
  const auto first = std::upper_bound(
      samples.begin(), samples.end(), t_from_ns, [](int64_t t, const ImuSample& sample) {
        return t < sample.t_ns;
      });
  // The last reading at or before t_from, then every reading up to the first after t_to.
  if (first == samples.begin() || t_from_ns - (first - 1)->t_ns > max_gap_ns) {
    return false;
  }
  int64_t previous = (first - 1)->t_ns;
  for (auto it = first; it != samples.end(); ++it) {
    if (it->t_ns - previous > max_gap_ns) {
      return false;
    }
    if (it->t_ns >= t_to_ns) {
      return true;
    }
    previous = it->t_ns;
  }
  return t_to_ns - previous <= max_gap_ns;
}

ImuPreintegration PreintegrateBetween(const std::vector<ImuSample>& samples,
                                      int64_t t_from_ns,
                                      int64_t t_to_ns,
                                      const Eigen::Vector3d& gyro_bias,
                                      const Eigen::Vector3d& accel_bias,
                                      const ImuNoise& noise) {
  if (samples.empty() || t_to_ns <= t_from_ns) {
    throw std::invalid_argument("PreintegrateBetween: no readings, or t_to <= t_from");
  }
  ImuPreintegration preintegration(gyro_bias, accel_bias, noise);
  std::size_t next = static_cast<std::size_t>(
      std::upper_bound(samples.begin(),
                       samples.end(),
                       t_from_ns,
                       [](int64_t t, const ImuSample& sample) { return t < sample.t_ns; }) -
      samples.begin());
  int64_t t = t_from_ns;
  while (t < t_to_ns) {
    const int64_t t_end = next < samples.size() ? std::min(samples[next].t_ns, t_to_ns) : t_to_ns;
    const ImuSample mid = InterpolateAt(samples, next, t, t_end);
    preintegration.Integrate(mid.gyro, mid.accel, static_cast<double>(t_end - t) * 1e-9);
    t = t_end;
    while (next < samples.size() && samples[next].t_ns <= t) {
      ++next;
    }
  }
  return preintegration;
}

}  // namespace mbfuse
