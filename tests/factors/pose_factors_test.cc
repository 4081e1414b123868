// SPDX-License-Identifier: BSD-3-Clause
// Contract tests of the full-pose factors: absolute, relative, interpolated absolute.
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "mbfuse/factors/absolute_pose_factor.h"
#include "mbfuse/factors/interpolated_absolute_pose_factor.h"
#include "mbfuse/factors/relative_pose_factor.h"
#include "mbfuse/factors/sqrt_information.h"
#include "testing/factor_checks.h"
#include "testing/random_poses.h"

namespace mbfuse {
namespace {

using testing::EdgePoses;
using testing::ExpectJacobiansMatchNumeric;
using testing::RandomCovariance;
using testing::RandomPose;
using testing::Residuals;

constexpr int kNumTrials = 50;

// A measurement up to ~2 rad and ~1 m away from `truth`: far from it, but clear of the
// rotation-error discontinuity at pi where no derivative exists.
Pose3 NearbyMeasurement(std::mt19937& rng, const Pose3& truth) {
  Vector6d d;
  d.head<3>() = testing::RandomVector(rng, 0.5);
  d.tail<3>() = testing::RandomVector(rng, 0.7);
  return PosePlus(truth, d);
}

// A small covariance (mm, mrad) so that first-order whitening checks are tight.
Matrix6d SmallCovariance(std::mt19937& rng) { return 1e-4 * RandomCovariance<6>(rng); }

TEST(AbsolutePoseFactor, ResidualIsZeroAtMeasurement) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const Pose3 z = RandomPose(rng);
    const auto cost =
        AbsolutePoseFactor::Create(z, SqrtInformationFromCovariance(RandomCovariance<6>(rng)));
    EXPECT_LT(Residuals(*cost, {z}).norm(), 1e-12);
  }
}

TEST(AbsolutePoseFactor, WhiteningMatchesCovariance) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const Matrix6d Sigma = SmallCovariance(rng);
    const Pose3 z = RandomPose(rng);
    const auto cost = AbsolutePoseFactor::Create(z, SqrtInformationFromCovariance(Sigma));
    const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(Sigma);
    for (int i = 0; i < 6; ++i) {
      // A one-sigma step along each principal axis gives a unit whitened residual.
      const Vector6d one_sigma = std::sqrt(eigen.eigenvalues()(i)) * eigen.eigenvectors().col(i);
      EXPECT_NEAR(Residuals(*cost, {PosePlus(z, one_sigma)}).norm(), 1.0, 1e-3);
    }
  }
}

TEST(AbsolutePoseFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(2);
  std::vector<Pose3> states = EdgePoses();
  for (int trial = 0; trial < kNumTrials; ++trial) {
    states.push_back(RandomPose(rng));
  }
  for (const Pose3& x : states) {
    for (const Pose3& z : {NearbyMeasurement(rng, x), x, PosePlus(x, Vector6d::Constant(1e-8))}) {
      const auto cost =
          AbsolutePoseFactor::Create(z, SqrtInformationFromCovariance(RandomCovariance<6>(rng)));
      ExpectJacobiansMatchNumeric(*cost, {x});
    }
  }
}

TEST(AbsolutePoseFactor, SolveRecoversPerturbedPose) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose3 z = RandomPose(rng);
    const auto cost =
        AbsolutePoseFactor::Create(z, SqrtInformationFromCovariance(RandomCovariance<6>(rng)));
    Vector6d push;
    push << 0.3, -0.2, 0.5, 0.4, -0.3, 0.2;
    const Pose3 solved = testing::SolveSinglePose({cost.get()}, PosePlus(z, push));
    EXPECT_LT(testing::TranslationError(solved, z), 1e-8);
    EXPECT_LT(testing::RotationError(solved, z), 1e-8);
  }
}

TEST(RelativePoseFactor, ResidualIsZeroAtMeasurement) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const Pose3 a = RandomPose(rng);
    const Pose3 b = RandomPose(rng);
    const auto cost = RelativePoseFactor::Create(
        a.Inverse() * b, SqrtInformationFromCovariance(RandomCovariance<6>(rng)));
    EXPECT_LT(Residuals(*cost, {a, b}).norm(), 1e-9);
  }
}

TEST(RelativePoseFactor, WhiteningMatchesCovariance) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const Matrix6d Sigma = SmallCovariance(rng);
    const Pose3 a = RandomPose(rng);
    const Pose3 z = RandomPose(rng, 0.5);
    const auto cost = RelativePoseFactor::Create(z, SqrtInformationFromCovariance(Sigma));
    const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(Sigma);
    for (int i = 0; i < 6; ++i) {
      // The measurement's noise convention: T_a_b = z [+] n, so b = a * (z [+] n).
      const Vector6d one_sigma = std::sqrt(eigen.eigenvalues()(i)) * eigen.eigenvectors().col(i);
      EXPECT_NEAR(Residuals(*cost, {a, a * PosePlus(z, one_sigma)}).norm(), 1.0, 1e-3);
    }
  }
}

TEST(RelativePoseFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(5);
  std::vector<std::pair<Pose3, Pose3>> cases;
  cases.reserve(kNumTrials + 3 * EdgePoses().size());
  for (int trial = 0; trial < kNumTrials; ++trial) {
    cases.emplace_back(RandomPose(rng), RandomPose(rng));
  }
  for (const Pose3& edge : EdgePoses()) {
    cases.emplace_back(edge, RandomPose(rng));
    cases.emplace_back(RandomPose(rng), edge);
    cases.emplace_back(edge, edge);
  }
  for (const auto& [a, b] : cases) {
    for (const Pose3& z : {NearbyMeasurement(rng, a.Inverse() * b), a.Inverse() * b}) {
      const auto cost =
          RelativePoseFactor::Create(z, SqrtInformationFromCovariance(RandomCovariance<6>(rng)));
      ExpectJacobiansMatchNumeric(*cost, {a, b});
    }
  }
}

TEST(RelativePoseFactor, SolveRecoversPerturbedPose) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose3 a = RandomPose(rng);
    const Pose3 z = RandomPose(rng, 1.0);
    auto relative =
        RelativePoseFactor::Create(z, SqrtInformationFromCovariance(RandomCovariance<6>(rng)));
    // Hold a with a tight absolute factor, solve for b from a perturbed start.
    ceres::Problem problem;
    Pose3Manifold* manifold = new Pose3Manifold;
    Eigen::Matrix<double, 7, 1> xa = a.ToVector();
    Eigen::Matrix<double, 7, 1> xb = PosePlus(a * z, Vector6d::Constant(0.3)).ToVector();
    problem.AddParameterBlock(xa.data(), 7, manifold);
    problem.AddParameterBlock(xb.data(), 7, new Pose3Manifold);
    problem.SetParameterBlockConstant(xa.data());
    problem.AddResidualBlock(relative.release(), nullptr, xa.data(), xb.data());
    ceres::Solver::Options options;
    options.function_tolerance = 1e-14;
    options.parameter_tolerance = 1e-14;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    const Pose3 b = Pose3::Map(xb.data());
    EXPECT_LT(testing::TranslationError(b, a * z), 1e-7);
    EXPECT_LT(testing::RotationError(b, a * z), 1e-7);
  }
}

TEST(InterpolatedAbsolutePoseFactor, ResidualIsZeroAtInterpolatedMeasurement) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const Pose3 a = RandomPose(rng);
    const Pose3 b = a * RandomPose(rng, 0.3);
    const double alpha = (trial % 11) / 10.0;
    const auto cost = InterpolatedAbsolutePoseFactor::Create(
        PoseInterpolate(a, b, alpha),
        SqrtInformationFromCovariance(RandomCovariance<6>(rng)),
        alpha);
    EXPECT_LT(Residuals(*cost, {a, b}).norm(), 1e-8);
  }
}

TEST(InterpolatedAbsolutePoseFactor, WhiteningMatchesCovariance) {
  std::mt19937 rng(8);
  const Matrix6d Sigma = SmallCovariance(rng);
  const Pose3 a = RandomPose(rng);
  const Pose3 b = a * RandomPose(rng, 0.3);
  const Pose3 z = PoseInterpolate(a, b, 0.25);
  const auto cost =
      InterpolatedAbsolutePoseFactor::Create(z, SqrtInformationFromCovariance(Sigma), 0.25);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(Sigma);
  for (int i = 0; i < 6; ++i) {
    const Vector6d one_sigma = std::sqrt(eigen.eigenvalues()(i)) * eigen.eigenvectors().col(i);
    const auto shifted = InterpolatedAbsolutePoseFactor::Create(
        PosePlus(z, one_sigma), SqrtInformationFromCovariance(Sigma), 0.25);
    EXPECT_NEAR(Residuals(*shifted, {a, b}).norm(), 1.0, 1e-3);
  }
  EXPECT_LT(Residuals(*cost, {a, b}).norm(), 1e-8);
}

TEST(InterpolatedAbsolutePoseFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(9);
  std::vector<std::pair<Pose3, Pose3>> cases;
  for (int trial = 0; trial < kNumTrials; ++trial) {
    const Pose3 a = RandomPose(rng);
    cases.emplace_back(a, NearbyMeasurement(rng, a));
  }
  for (const Pose3& edge : EdgePoses()) {
    cases.emplace_back(edge, edge);
    cases.emplace_back(
        edge, edge * Pose3(Eigen::Vector3d(0.1, 0, 0), ExpSO3<double>(Eigen::Vector3d(0, 0, 0.2))));
  }
  for (const auto& [a, b] : cases) {
    for (const double alpha : {0.0, 0.3, 1.0}) {
      const auto cost = InterpolatedAbsolutePoseFactor::Create(
          NearbyMeasurement(rng, PoseInterpolate(a, b, alpha)),
          SqrtInformationFromCovariance(RandomCovariance<6>(rng)),
          alpha);
      ExpectJacobiansMatchNumeric(*cost, {a, b});
    }
  }
}

}  // namespace
}  // namespace mbfuse
