// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "mbfuse/factors/pose3.h"

namespace mbfuse::testing {

inline Eigen::Vector3d RandomVector(std::mt19937& rng, double scale) {
  std::normal_distribution<double> n(0.0, scale);
  return {n(rng), n(rng), n(rng)};
}

/// The next error of a first-order Gauss-Markov process, e_k = rho e_{k-1} + sqrt(1 - rho^2) w_k
/// with w_k ~ N(0, diag(sigma^2)), so that each error alone is N(0, diag(sigma^2)); the first
/// (`first`) is w_k itself. `unit` is the caller's N(0, 1), so that a run draws one stream.
inline Eigen::Matrix<double, 6, 1> NextGaussMarkovError(const Eigen::Matrix<double, 6, 1>& previous,
                                                        const Eigen::Matrix<double, 6, 1>& sigma,
                                                        double rho,
                                                        bool first,
                                                        std::mt19937& rng,
                                                        std::normal_distribution<double>& unit) {
  Eigen::Matrix<double, 6, 1> w;
  for (int i = 0; i < 6; ++i) w[i] = unit(rng);
  w = w.cwiseProduct(sigma);
  return first ? w : Eigen::Matrix<double, 6, 1>(rho * previous + std::sqrt(1.0 - rho * rho) * w);
}

inline Eigen::Quaterniond RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q;
}

inline Pose3 RandomPose(std::mt19937& rng, double translation_scale = 3.0) {
  return Pose3(RandomVector(rng, translation_scale), RandomRotation(rng));
}

/// Poses that break careless rotation code: identity, 1e-8 rotations, rotations within 1e-6 of pi
/// about several axes, and a large translation.
inline std::vector<Pose3> EdgePoses() {
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  std::vector<Pose3> poses = {
      Pose3::Identity(),
      Pose3(Eigen::Vector3d::Zero(), ExpSO3<double>(1e-8 * axis)),
      Pose3(Eigen::Vector3d(1e-9, 0, 0), ExpSO3<double>(Eigen::Vector3d(0, 1e-8, 0))),
      Pose3(Eigen::Vector3d(0.1, 0.2, 0.3), ExpSO3<double>((M_PI - 1e-6) * axis)),
      Pose3(Eigen::Vector3d::Zero(), ExpSO3<double>((M_PI - 1e-6) * Eigen::Vector3d::UnitZ())),
      Pose3(Eigen::Vector3d(1e4, -2e4, 5e3), ExpSO3<double>(Eigen::Vector3d(0.3, -0.2, 0.1))),
  };
  return poses;
}

/// A matrix of independent standard normal entries.
inline Eigen::MatrixXd RandomMatrix(std::mt19937& rng, int rows, int cols) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::MatrixXd m(rows, cols);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      m(i, j) = n(rng);
    }
  }
  return m;
}

/// Random SPD covariance with standard deviations between 1e-3 and 0.3 and random correlations.
template <int N>
Eigen::Matrix<double, N, N> RandomCovariance(std::mt19937& rng) {
  std::uniform_real_distribution<double> log_sigma(std::log(1e-3), std::log(0.3));
  Eigen::Matrix<double, N, N> A;
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) {
      A(i, j) = n(rng);
    }
  }
  const Eigen::HouseholderQR<Eigen::Matrix<double, N, N>> qr(A);
  const Eigen::Matrix<double, N, N> Q = qr.householderQ();
  Eigen::Matrix<double, N, 1> sigma;
  for (int i = 0; i < N; ++i) {
    sigma(i) = std::exp(log_sigma(rng));
  }
  const Eigen::Matrix<double, N, N> C = Q * sigma.cwiseAbs2().asDiagonal() * Q.transpose();
  return 0.5 * (C + C.transpose());
}

/// A sample of N(0, covariance).
template <int N>
Eigen::Matrix<double, N, 1> SampleGaussian(std::mt19937& rng,
                                           const Eigen::Matrix<double, N, N>& covariance) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, N, 1> z;
  for (int i = 0; i < N; ++i) {
    z(i) = n(rng);
  }
  return covariance.llt().matrixL() * z;
}

/// A random SPD 6x6 covariance over the pose tangent: anisotropic and correlated, with standard
/// deviations of about sigma_m (position) and sigma_rad (rotation).
inline Eigen::Matrix<double, 6, 6> RandomCovariance(std::mt19937& rng,
                                                    double sigma_m,
                                                    double sigma_rad) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix<double, 6, 6> A;
  for (int i = 0; i < 36; ++i) {
    A.data()[i] = n(rng);
  }
  Eigen::Matrix<double, 6, 1> scale;
  scale << Eigen::Vector3d::Constant(sigma_m), Eigen::Vector3d::Constant(sigma_rad);
  const Eigen::Matrix<double, 6, 6> C =
      scale.asDiagonal() *
      (A * A.transpose() / 6.0 + 0.2 * Eigen::Matrix<double, 6, 6>::Identity()) *
      scale.asDiagonal();
  return 0.5 * (C + C.transpose());
}

}  // namespace mbfuse::testing
