// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/common/imu_simulator.h"

#include <cmath>
#include <stdexcept>

#include "mbfuse/common/random.h"

namespace mbfuse {
namespace {

constexpr double kDerivativeStepS = 1e-3;

Eigen::Vector3d GaussianVector(SplitMix64& rng, double sigma) {
  const double x = rng.Gaussian();
  const double y = rng.Gaussian();
  const double z = rng.Gaussian();
  return sigma * Eigen::Vector3d(x, y, z);
}

}  // namespace

std::optional<ImuModel> ImuModelNamed(std::string_view name) {
  if (name == "bmi055") {
    ImuModel model;
    model.name = "bmi055";
    model.initial_gyro_bias_sigma = 0.3 * M_PI / 180.0;
    model.initial_accel_bias_sigma = 0.05;
    return model;
  }
  if (name == "ideal") {
    ImuModel model;
    model.name = "ideal";
    // The smallest noise the estimator accepts (it needs a positive covariance), far below any
    // real IMU's; SimulateImu draws none for this model.
    model.noise.gyro_noise_density = 1e-9;
    model.noise.accel_noise_density = 1e-9;
    model.noise.gyro_random_walk = 1e-9;
    model.noise.accel_random_walk = 1e-9;
    model.noisy = false;
    return model;
  }
  return std::nullopt;
}

std::string ImuModelNames() { return "bmi055, ideal"; }

SimulatedImu SimulateImu(const std::function<Pose3(double t_s)>& T_M_I,
                         double t0_s,
                         double t1_s,
                         double rate_hz,
                         const ImuModel& model,
                         uint64_t seed,
                         double gravity_mps2) {
  if (!(rate_hz > 0.0) || !(t1_s >= t0_s)) {
    throw std::invalid_argument("SimulateImu: the rate must be > 0 and t1 >= t0");
  }
  const bool noisy = model.noisy;
  SplitMix64 rng(MixBits(seed * 0x9E3779B97F4A7C15ULL + 0x494D55ULL));
  const double dt = 1.0 / rate_hz;
  const Eigen::Vector3d gravity(0.0, 0.0, -gravity_mps2);
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  if (noisy) {
    bg = GaussianVector(rng, model.initial_gyro_bias_sigma);
    ba = GaussianVector(rng, model.initial_accel_bias_sigma);
  }
  SimulatedImu imu;
  const auto n = static_cast<int64_t>(std::floor((t1_s - t0_s) * rate_hz + 1e-9));
  const double h = kDerivativeStepS;
  for (int64_t k = 0; k <= n; ++k) {
    const double t = t0_s + static_cast<double>(k) * dt;
    const Pose3 before = T_M_I(t - h);
    const Pose3 now = T_M_I(t);
    const Pose3 after = T_M_I(t + h);
    const Eigen::Vector3d rate =
        LogSO3<double>(before.rotation().conjugate() * after.rotation()) / (2.0 * h);
    const Eigen::Vector3d acceleration =
        (after.translation() - 2.0 * now.translation() + before.translation()) / (h * h);
    ImuSample sample;
    sample.t_ns = std::llround(t * 1e9);
    sample.gyro = rate + bg;
    sample.accel = now.rotation().conjugate() * (acceleration - gravity) + ba;
    if (noisy) {
      sample.gyro += GaussianVector(rng, model.noise.gyro_noise_density / std::sqrt(dt));
      sample.accel += GaussianVector(rng, model.noise.accel_noise_density / std::sqrt(dt));
    }
    imu.samples.push_back(sample);
    imu.gyro_bias.push_back(bg);
    imu.accel_bias.push_back(ba);
    if (noisy) {
      bg += GaussianVector(rng, model.noise.gyro_random_walk * std::sqrt(dt));
      ba += GaussianVector(rng, model.noise.accel_random_walk * std::sqrt(dt));
    }
  }
  return imu;
}

}  // namespace mbfuse
