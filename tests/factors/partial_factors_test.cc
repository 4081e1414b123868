// SPDX-License-Identifier: BSD-3-Clause
// Contract tests of the partial factors: position (3-DoF), gravity direction (2-DoF), yaw (1-DoF).
#include <random>

#include <gtest/gtest.h>

#include "mbfuse/factors/gravity_direction_factor.h"
#include "mbfuse/factors/position_factor.h"
#include "mbfuse/factors/sqrt_information.h"
#include "mbfuse/factors/yaw_factor.h"
#include "testing/factor_checks.h"
#include "testing/random_poses.h"

namespace mbfuse {
namespace {

using testing::EdgePoses;
using testing::ExpectJacobiansMatchNumeric;
using testing::RandomPose;
using testing::RandomVector;
using testing::Residuals;

// Yaw of forward_C about +z from +x, for a pose (the measurement model of YawFactor's defaults).
double TrueYaw(const Pose3& pose, const Eigen::Vector3d& forward_C = Eigen::Vector3d::UnitZ()) {
  const Eigen::Vector3d f = pose.rotation() * forward_C;
  return std::atan2(f.y(), f.x());
}

// States for partial factors: random poses, the edge poses, and edge rotations composed with a
// level camera (looking along +x of a z-up model), where the yaw factor is defined.
std::vector<Pose3> States(std::mt19937& rng) {
  std::vector<Pose3> states = EdgePoses();
  const Pose3 level(Eigen::Vector3d(1, 2, 1.5),
                    Eigen::Quaterniond(Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY()) *
                                       Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitZ())));
  for (const Pose3& edge : EdgePoses()) {
    states.push_back(level * Pose3(Eigen::Vector3d::Zero(), edge.rotation()));
  }
  for (int trial = 0; trial < 40; ++trial) {
    states.push_back(RandomPose(rng));
  }
  return states;
}

TEST(PositionFactor, ResidualIsZeroAtMeasurementAndWhitens) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose3 x = RandomPose(rng);
    const Eigen::Vector3d lever = RandomVector(rng, 0.2);
    const Eigen::Matrix3d Sigma = 1e-4 * testing::RandomCovariance<3>(rng);
    const auto cost =
        PositionFactor::Create(x * lever, SqrtInformationFromCovariance(Sigma), lever);
    EXPECT_LT(Residuals(*cost, {x}).norm(), 1e-12);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(Sigma);
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d one_sigma =
          std::sqrt(eigen.eigenvalues()(i)) * eigen.eigenvectors().col(i);
      const auto shifted = PositionFactor::Create(
          x * lever + one_sigma, SqrtInformationFromCovariance(Sigma), lever);
      EXPECT_NEAR(Residuals(*shifted, {x}).norm(), 1.0, 1e-9);
    }
  }
}

TEST(PositionFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(1);
  for (const Pose3& x : States(rng)) {
    const auto cost =
        PositionFactor::Create(RandomVector(rng, 3.0),
                               SqrtInformationFromCovariance(testing::RandomCovariance<3>(rng)),
                               RandomVector(rng, 0.3));
    ExpectJacobiansMatchNumeric(*cost, {x});
  }
}

TEST(PositionFactor, SolveRecoversPositionAndLeavesRotationFree) {
  const Pose3 truth(Eigen::Vector3d(1, -2, 3), ExpSO3<double>(Eigen::Vector3d(0.1, 0.2, 0.3)));
  const auto cost = PositionFactor::Create(truth.translation(), Eigen::Matrix3d::Identity() / 0.01);
  const Pose3 solved =
      testing::SolveSinglePose({cost.get()}, PosePlus(truth, Vector6d::Constant(0.2)));
  EXPECT_LT(testing::TranslationError(solved, truth), 1e-8);
}

TEST(GravityDirectionFactor, ResidualIsZeroAtMeasurementAndWhitens) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose3 x = RandomPose(rng);
    const Eigen::Vector3d g_M = -Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d g_C = x.rotation().conjugate() * g_M;
    const double sigma = 0.01;
    EXPECT_LT(Residuals(*GravityDirectionFactor::Create(g_C, sigma), {x}).norm(), 1e-12);
    // Tilting the camera by sigma about any horizontal axis gives a unit residual; about the
    // vertical (yaw) it gives none.
    const Eigen::Vector3d horizontal_C =
        x.rotation().conjugate() * Eigen::Vector3d(1, 1, 0).normalized();
    Vector6d tilt = Vector6d::Zero();
    tilt.tail<3>() = sigma * horizontal_C;
    EXPECT_NEAR(Residuals(*GravityDirectionFactor::Create(g_C, sigma), {PosePlus(x, tilt)}).norm(),
                1.0,
                1e-4);
    Vector6d yaw = Vector6d::Zero();
    yaw.tail<3>() = 0.3 * g_C;
    EXPECT_LT(Residuals(*GravityDirectionFactor::Create(g_C, sigma), {PosePlus(x, yaw)}).norm(),
              1e-9);
  }
}

TEST(GravityDirectionFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(3);
  for (const Pose3& x : States(rng)) {
    for (const Eigen::Vector3d& g_C :
         {Eigen::Vector3d(x.rotation().conjugate() * -Eigen::Vector3d::UnitZ()),
          Eigen::Vector3d(RandomVector(rng, 1.0).normalized())}) {
      ExpectJacobiansMatchNumeric(*GravityDirectionFactor::Create(g_C, 0.02), {x});
    }
  }
}

TEST(GravityDirectionFactor, SolveRecoversTilt) {
  const Pose3 truth(Eigen::Vector3d::Zero(), ExpSO3<double>(Eigen::Vector3d(0.2, -0.1, 0.7)));
  const Eigen::Vector3d g_C = truth.rotation().conjugate() * -Eigen::Vector3d::UnitZ();
  const auto cost = GravityDirectionFactor::Create(g_C, 0.01);
  Vector6d push = Vector6d::Zero();
  push.tail<3>() << 0.1, 0.15, 0.0;
  const Pose3 solved = testing::SolveSinglePose({cost.get()}, PosePlus(truth, push));
  const Eigen::Vector3d g_solved = solved.rotation().conjugate() * -Eigen::Vector3d::UnitZ();
  EXPECT_LT((g_solved - g_C).norm(), 1e-8);
}

TEST(YawFactor, ResidualIsZeroAtMeasurementAndWhitens) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose3 x = RandomPose(rng);
    const double yaw = TrueYaw(x);
    const double sigma = 0.02;
    EXPECT_LT(Residuals(*YawFactor::Create(yaw, sigma), {x}).norm(), 1e-12);
    // Rotating the camera by sigma about the model's vertical changes the yaw by sigma.
    const Pose3 turned(x.translation(),
                       ExpSO3<double>(Eigen::Vector3d(0, 0, sigma)) * x.rotation());
    EXPECT_NEAR(Residuals(*YawFactor::Create(yaw, sigma), {turned}).norm(), 1.0, 1e-9);
    // The error wraps: measuring yaw + 2 pi is the same as yaw.
    EXPECT_LT(Residuals(*YawFactor::Create(yaw + 2 * M_PI, sigma), {x}).norm(), 1e-9);
  }
}

TEST(YawFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(5);
  YawFactor::Axes camera_style;  // A y-down model frame: the identity camera is level.
  camera_style.up_M = -Eigen::Vector3d::UnitY();
  camera_style.reference_M = Eigen::Vector3d::UnitZ();
  for (const Pose3& x : States(rng)) {
    const Eigen::Vector3d f = x.rotation() * Eigen::Vector3d::UnitZ();
    // Away from a vertical optical axis (heading undefined; the curvature grows as 1/h^2 and the
    // numeric estimate degrades first), and with the measurement 0.3 rad off, clear of the wrap.
    if (std::hypot(f.x(), f.y()) > 0.3) {
      ExpectJacobiansMatchNumeric(*YawFactor::Create(TrueYaw(x) + 0.3, 0.05), {x});
    }
    const Eigen::Vector3d f_horizontal = f - f.dot(camera_style.up_M) * camera_style.up_M;
    if (f_horizontal.norm() > 0.3) {
      const double yaw = 0.05 * Residuals(*YawFactor::Create(0.0, 0.05, camera_style), {x})(0);
      ExpectJacobiansMatchNumeric(*YawFactor::Create(yaw + 0.3, 0.05, camera_style), {x});
    }
  }
}

TEST(YawFactor, FailsToEvaluateWhenLookingStraightUp) {
  const auto cost = YawFactor::Create(0.0, 0.1);
  const double up[kPoseSize] = {0, 0, 0, 0, 0, 0, 1};  // Identity: the optical axis is +z = up.
  const double* parameters[] = {up};
  double residual = 0.0;
  EXPECT_FALSE(cost->Evaluate(parameters, &residual, nullptr));
}

TEST(YawFactor, SolveRecoversHeading) {
  const Pose3 level(Eigen::Vector3d::Zero(),
                    Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()) *
                                       Eigen::AngleAxisd(-M_PI / 2, Eigen::Vector3d::UnitY())));
  const auto cost = YawFactor::Create(TrueYaw(level), 0.01);
  const Pose3 turned(level.translation(),
                     ExpSO3<double>(Eigen::Vector3d(0, 0, 0.4)) * level.rotation());
  const Pose3 solved = testing::SolveSinglePose({cost.get()}, turned);
  EXPECT_NEAR(TrueYaw(solved), TrueYaw(level), 1e-8);
}

}  // namespace
}  // namespace mbfuse
