// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/factors/pose3.h"

#include <random>

#include <gtest/gtest.h>

#include "testing/random_poses.h"

namespace mbfuse {
namespace {

using testing::EdgePoses;
using testing::RandomPose;
using testing::RandomVector;

TEST(Pose3, ExpLogRoundTripsForAnglesBelowPi) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 1000; ++trial) {
    Eigen::Vector3d w = RandomVector(rng, 1.0);
    if (w.norm() > M_PI - 1e-3) {
      w *= (M_PI - 1e-3) / w.norm();
    }
    EXPECT_LT((LogSO3<double>(ExpSO3<double>(w)) - w).norm(), 1e-12 * (1.0 + w.norm()));
  }
  for (const double tiny : {0.0, 1e-12, 1e-8, 1e-5}) {
    const Eigen::Vector3d w(tiny, -2 * tiny, 0.5 * tiny);
    EXPECT_LT((LogSO3<double>(ExpSO3<double>(w)) - w).norm(), 1e-15 + 1e-10 * tiny);
  }
}

TEST(Pose3, LogTakesTheShortWayAndIgnoresQuaternionSign) {
  const Eigen::Vector3d w(0.0, 0.0, M_PI - 1e-6);
  const Eigen::Quaterniond q = ExpSO3<double>(w);
  const Eigen::Quaterniond minus_q(-q.w(), -q.x(), -q.y(), -q.z());
  EXPECT_LT((LogSO3<double>(q) - w).norm(), 1e-9);
  EXPECT_LT((LogSO3<double>(minus_q) - w).norm(), 1e-9);
  // Slightly more than pi one way is slightly less than pi the other way.
  const Eigen::Quaterniond past_pi = ExpSO3<double>(Eigen::Vector3d(0, 0, M_PI + 0.1));
  EXPECT_NEAR(LogSO3<double>(past_pi).z(), -(M_PI - 0.1), 1e-12);
}

TEST(Pose3, InverseAndCompositionAreConsistent) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 100; ++trial) {
    const Pose3 a = RandomPose(rng);
    const Pose3 b = RandomPose(rng);
    const Eigen::Vector3d p = RandomVector(rng, 2.0);
    EXPECT_LT(((a * b) * p - a * (b * p)).norm(), 1e-12);
    EXPECT_LT((a.Inverse() * (a * p) - p).norm(), 1e-12);
  }
}

TEST(Pose3, MapAndWriteUseEigenOrder) {
  const double block[kPoseSize] = {1, 2, 3, 0, 0, std::sqrt(0.5), std::sqrt(0.5)};
  const Pose3 pose = Pose3::Map(block);
  EXPECT_EQ(pose.translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_DOUBLE_EQ(pose.rotation().w(), std::sqrt(0.5));
  EXPECT_DOUBLE_EQ(pose.rotation().z(), std::sqrt(0.5));
  double out[kPoseSize];
  pose.Write(out);
  for (int i = 0; i < kPoseSize; ++i) {
    EXPECT_EQ(out[i], block[i]);
  }
}

TEST(Pose3, InterpolationHitsEndpointsAndMidpoint) {
  const Pose3 a(Eigen::Vector3d(0, 0, 0), Eigen::Quaterniond::Identity());
  const Pose3 b(Eigen::Vector3d(2, 0, 0), ExpSO3<double>(Eigen::Vector3d(0, 0, 1.0)));
  EXPECT_LT(PoseMinus(PoseInterpolate(a, b, 0.0), a).norm(), 1e-15);
  EXPECT_LT(PoseMinus(PoseInterpolate(a, b, 1.0), b).norm(), 1e-12);
  const Pose3 mid = PoseInterpolate(a, b, 0.5);
  EXPECT_NEAR(mid.translation().x(), 1.0, 1e-12);
  EXPECT_NEAR(LogSO3<double>(mid.rotation()).z(), 0.5, 1e-12);
}

// dC = J_C_A dA + J_C_B dB, checked by central differences through PosePlus / PoseMinus.
TEST(Pose3, CompositionJacobiansMatchNumeric) {
  std::mt19937 rng(3);
  std::vector<std::pair<Pose3, Pose3>> cases;
  cases.reserve(50 + 2 * EdgePoses().size());
  for (int trial = 0; trial < 50; ++trial) {
    cases.emplace_back(RandomPose(rng), RandomPose(rng));
  }
  for (const Pose3& edge : EdgePoses()) {
    cases.emplace_back(edge, RandomPose(rng));
    cases.emplace_back(RandomPose(rng), edge);
  }
  constexpr double kStep = 1e-6;
  for (const auto& [A, B] : cases) {
    const Pose3 C = A * B;
    const Matrix6d J_A = ComposeJacobianLeft(A, B);
    const Matrix6d J_B = ComposeJacobianRight(A, B);
    for (int i = 0; i < kPoseTangentSize; ++i) {
      const Vector6d d = kStep * Vector6d::Unit(i);
      const Vector6d num_A =
          (PoseMinus(PosePlus(A, d) * B, C) - PoseMinus(PosePlus(A, Vector6d(-d)) * B, C)) /
          (2 * kStep);
      const Vector6d num_B =
          (PoseMinus(A * PosePlus(B, d), C) - PoseMinus(A * PosePlus(B, Vector6d(-d)), C)) /
          (2 * kStep);
      const double scale = 1.0 + A.translation().norm() + B.translation().norm();
      EXPECT_LT((num_A - J_A.col(i)).norm(), 1e-5 * scale);
      EXPECT_LT((num_B - J_B.col(i)).norm(), 1e-5 * scale);
    }
  }
}

// Exp(w + dw) = Exp(w) Exp(J_r(w) dw) and Log(Exp(w) Exp(dw)) = w + J_r^-1(w) dw, checked by
// central differences at random angles, tiny angles (the series branch) and angles near pi.
TEST(Pose3, RightJacobiansOfSO3MatchNumeric) {
  std::mt19937 rng(11);
  std::vector<Eigen::Vector3d> angles;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Vector3d w = RandomVector(rng, 1.0);
    if (w.norm() > 3.0) {
      w *= 3.0 / w.norm();
    }
    angles.push_back(w);
  }
  for (const double magnitude : {0.0, 1e-9, 1e-5, 1e-3, 3.1}) {
    angles.push_back(magnitude * Eigen::Vector3d(0.6, -0.8, 0.0));
  }
  constexpr double kStep = 1e-6;
  for (const Eigen::Vector3d& w : angles) {
    const Eigen::Matrix3d J_r = RightJacobianSO3(w);
    const Eigen::Matrix3d J_r_inverse = RightJacobianInverseSO3(w);
    const Eigen::Quaterniond q = ExpSO3<double>(w);
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d d = kStep * Eigen::Vector3d::Unit(i);
      const Eigen::Vector3d exp_numeric =
          (LogSO3<double>(q.conjugate() * ExpSO3<double>(Eigen::Vector3d(w + d))) -
           LogSO3<double>(q.conjugate() * ExpSO3<double>(Eigen::Vector3d(w - d)))) /
          (2 * kStep);
      const Eigen::Vector3d log_numeric =
          (LogSO3<double>(q * ExpSO3<double>(d)) -
           LogSO3<double>(q * ExpSO3<double>(Eigen::Vector3d(-d)))) /
          (2 * kStep);
      const double tolerance = w.norm() > 3.0 ? 1e-4 : 1e-7;
      EXPECT_LT((exp_numeric - J_r.col(i)).norm(), tolerance) << w.transpose();
      EXPECT_LT((log_numeric - J_r_inverse.col(i)).norm(), 50 * tolerance) << w.transpose();
    }
    EXPECT_LT((J_r * J_r_inverse - Eigen::Matrix3d::Identity()).norm(), 1e-9) << w.transpose();
  }
}

}  // namespace
}  // namespace mbfuse
