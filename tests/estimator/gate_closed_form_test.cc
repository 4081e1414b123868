// SPDX-License-Identifier: BSD-3-Clause
// The chi-squared gates against closed forms where every term matters: an anisotropic, correlated
// state covariance P that is not small against the measurement's R, rotation innovations about
// axes that are not P's, and a late pose between two states whose joint covariance comes from a
// dense batch. A gate that drops J P J^T, or takes J = I, or ignores the correlation of the two
// states, fails these.
#include <random>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "mbfuse/estimator/fuser.h"
#include "mbfuse/estimator/sliding_window_smoother.h"
#include "mbfuse/factors/position_factor.h"
#include "testing/random_poses.h"

namespace mbfuse {
namespace {

// d f(x [+] delta) / d delta at delta = 0, by central differences, for f with 6 outputs.
template <typename F>
Eigen::Matrix<double, 6, Eigen::Dynamic> NumericJacobian(const std::vector<Pose3>& x, F f) {
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, 6 * x.size());
  constexpr double kStep = 1e-7;
  for (std::size_t block = 0; block < x.size(); ++block) {
    for (int i = 0; i < 6; ++i) {
      std::vector<Pose3> plus = x;
      std::vector<Pose3> minus = x;
      plus[block] = PosePlus(x[block], Vector6d(kStep * Vector6d::Unit(i)));
      minus[block] = PosePlus(x[block], Vector6d(-kStep * Vector6d::Unit(i)));
      J.col(6 * block + i) = (f(plus) - f(minus)) / (2 * kStep);
    }
  }
  return J;
}

FuserOptions Ungated() {
  FuserOptions options;
  options.gate_quantile = 1.0;  // Every test is recorded; nothing is refused.
  return options;
}

TEST(GateClosedForm, OneStateWithRotationInnovationMatchesTheClosedForm) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (const FusionMode mode :
       {FusionMode::kSmoothing, FusionMode::kEkf, FusionMode::kResetGated}) {
    for (int trial = 0; trial < 10; ++trial) {
      const Pose3 x(Eigen::Vector3d(n(rng), n(rng), n(rng)), testing::RandomRotation(rng));
      const Matrix6d P = testing::RandomCovariance(rng, 0.04, 0.1);
      const Matrix6d R = testing::RandomCovariance(rng, 0.02, 0.05);
      Vector6d offset;
      offset << 0.03 * Eigen::Vector3d(n(rng), n(rng), n(rng)),
          (0.05 + 0.05 * trial / 3.0) * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
      const Pose3 z = PosePlus(x, offset);
      auto fuser = MakeFuser(mode, Ungated());
      fuser->SetPose(0, x, P);
      fuser->AddAbsolute({0, z, R, 1.0});
      const auto residual = [&z](const std::vector<Pose3>& v) { return PoseMinus(v[0], z); };
      const Vector6d e = residual({x});
      const Matrix6d J = NumericJacobian({x}, residual);
      const double expected = e.dot((J * P * J.transpose() + R).ldlt().solve(e));
      EXPECT_NEAR(fuser->diagnostics().last_mahalanobis_sq, expected, 1e-6 * expected)
          << ToString(mode) << " trial " << trial;
      EXPECT_EQ(fuser->diagnostics().last_gate_dof, 6);
      // The case discriminates: without J P J^T the answer is far off; with J = I it is off by a
      // second-order term (J_r^-1(e) e = e), still 20 times the tolerance above.
      EXPECT_GT(std::abs(e.dot(R.ldlt().solve(e)) - expected), 0.2 * expected);
      EXPECT_GT(std::abs(e.dot((P + R).ldlt().solve(e)) - expected), 2e-5 * expected);
    }
  }
}

// Five states linked by turning odometry with anisotropic covariance, a prior on the first, and a
// late pose at 40 % of the way from state 2 to state 3. Reference: the dense batch information of
// all factors, inverted, its 12 x 12 block of states 2 and 3, pushed through the numeric Jacobian
// of the interpolated residual.
TEST(GateClosedForm, InterpolatedLatePoseMatchesTheJointCovarianceOfADenseBatch) {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  constexpr int64_t kStep = 100'000'000;
  const Pose3 x0(Eigen::Vector3d(1, 2, 0.5), testing::RandomRotation(rng));
  const Matrix6d P0 = testing::RandomCovariance(rng, 0.01, 0.01);
  SlidingWindowSmoother smoother(Ungated(), SmootherOptions());
  smoother.SetPose(0, x0, P0);
  std::vector<RelativePose> odometry;
  for (int k = 0; k < 4; ++k) {
    RelativePose step;
    step.t_from_ns = k * kStep;
    step.t_to_ns = (k + 1) * kStep;
    step.T_from_to = Pose3(Eigen::Vector3d(0.3, 0.05 * n(rng), 0.02),
                           ExpSO3<double>(Eigen::Vector3d(0.02, 0.01, 0.15)));
    step.covariance = testing::RandomCovariance(rng, 0.02, 0.03);
    smoother.AddOdometry(step);
    odometry.push_back(step);
  }
  std::vector<Pose3> x;
  for (const PoseEstimate& estimate : smoother.Trajectory()) {
    x.push_back(estimate.T_M_C);
  }
  ASSERT_EQ(x.size(), 5u);

  // Dense batch: rows of the prior and of each odometry factor, whitened by their covariances.
  Eigen::MatrixXd information = Eigen::MatrixXd::Zero(30, 30);
  const auto prior = [&](const std::vector<Pose3>& v) { return PoseMinus(v[0], x0); };
  const Eigen::MatrixXd J_prior = NumericJacobian({x[0]}, prior);
  information.topLeftCorner(6, 6) += J_prior.transpose() * P0.inverse() * J_prior;
  for (int k = 0; k < 4; ++k) {
    const Pose3 z = odometry[k].T_from_to;
    const auto relative = [&z](const std::vector<Pose3>& v) {
      return PoseMinus(v[0].Inverse() * v[1], z);
    };
    const Eigen::MatrixXd J = NumericJacobian({x[k], x[k + 1]}, relative);
    information.block(6 * k, 6 * k, 12, 12) += J.transpose() * odometry[k].covariance.inverse() * J;
  }
  const Eigen::MatrixXd covariance = information.inverse();
  const Eigen::MatrixXd P23 = covariance.block(12, 12, 12, 12);

  constexpr double kAlpha = 0.4;
  Vector6d offset;
  offset << 0.02, -0.03, 0.01, 0.03, -0.02, 0.04;
  const Pose3 z = PosePlus(PoseInterpolate(x[2], x[3], kAlpha), offset);
  const Matrix6d R = testing::RandomCovariance(rng, 0.01, 0.01);
  const auto interpolated = [&z, kAlpha](const std::vector<Pose3>& v) {
    return PoseMinus(PoseInterpolate(v[0], v[1], kAlpha), z);
  };
  const Vector6d e = interpolated({x[2], x[3]});
  const Eigen::MatrixXd J = NumericJacobian({x[2], x[3]}, interpolated);
  const Matrix6d innovation_covariance = J * P23 * J.transpose() + R;
  const double expected = e.dot(innovation_covariance.ldlt().solve(e));

  const auto t_ns = static_cast<int64_t>((2 + kAlpha) * kStep);
  EXPECT_EQ(smoother.AddAbsolute({t_ns, z, R, 1.0}), Verdict::kAccepted);
  EXPECT_NEAR(smoother.diagnostics().last_mahalanobis_sq, expected, 1e-5 * expected);
  // Ignoring the correlation of the two states gives another answer.
  Eigen::MatrixXd P23_uncorrelated = P23;
  P23_uncorrelated.topRightCorner(6, 6).setZero();
  P23_uncorrelated.bottomLeftCorner(6, 6).setZero();
  const Matrix6d uncorrelated = J * P23_uncorrelated * J.transpose() + R;
  EXPECT_GT(std::abs(e.dot(uncorrelated.ldlt().solve(e)) - expected), 0.05 * expected);
}

// Partial factors are gated with their own degrees of freedom.
TEST(GateClosedForm, PartialFactorsAreGatedWithTheirOwnDegreesOfFreedom) {
  SlidingWindowSmoother smoother{FuserOptions(), SmootherOptions()};
  smoother.SetPose(0, Pose3::Identity(), 1e-4 * Matrix6d::Identity());
  // A position fix 4.1 innovation sigmas away (chi2 16.8) is beyond chi2(3) at 0.999 (16.27), one
  // 3.9 sigmas away (15.2) is not; a 6-DoF gate (22.46) would take both.
  const double sigma = std::sqrt(1e-4 + 1e-4);
  const auto fix = [&](double sigmas) {
    return PositionFactor::Create(Eigen::Vector3d(sigmas * sigma, 0, 0),
                                  Eigen::Matrix3d::Identity() / 0.01);
  };
  EXPECT_EQ(smoother.AddFactor(0, fix(4.1)), Verdict::kGated);
  EXPECT_EQ(smoother.diagnostics().last_gate_dof, 3);
  EXPECT_NEAR(smoother.diagnostics().last_mahalanobis_sq, 4.1 * 4.1, 1e-9);
  EXPECT_EQ(smoother.AddFactor(0, fix(3.9)), Verdict::kAccepted);
  EXPECT_EQ(smoother.diagnostics().factors_gated, 1);
}

}  // namespace
}  // namespace mbfuse
