// SPDX-License-Identifier: BSD-3-Clause
// The absolute pose whose error is correlated with the previous one's (a Gauss-Markov process).
#include "mbfuse/factors/correlated_absolute_pose_factor.h"

#include <random>

#include <gtest/gtest.h>

#include "mbfuse/factors/absolute_pose_factor.h"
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

Vector6d RandomTangent(std::mt19937& rng) {
  Vector6d d;
  d << testing::RandomVector(rng, 1.0), testing::RandomVector(rng, 1.0);
  return d;
}

TEST(CorrelatedAbsolutePoseFactor, WithoutCorrelationItIsTheNewerPosesAbsoluteFactor) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 30; ++trial) {
    const Pose3 prev = RandomPose(rng), now = RandomPose(rng);
    const Pose3 z_prev = PosePlus(prev, 0.1 * RandomTangent(rng));
    const Pose3 z_now = PosePlus(now, 0.1 * RandomTangent(rng));
    const Matrix6d S = SqrtInformationFromCovariance(1e-4 * RandomCovariance<6>(rng));
    const auto correlated = CorrelatedAbsolutePoseFactor::Create(z_prev, z_now, 0.0, S);
    const auto absolute = AbsolutePoseFactor::Create(z_now, S);
    EXPECT_LT((Residuals(*correlated, {prev, now}) - Residuals(*absolute, {now})).norm(), 1e-12);
  }
}

// Where the older pose's error is rho times the newer one's, the whole error is what rho cannot
// explain, whitened by (1 - rho^2) Sigma: zero when e_now = rho e_prev exactly.
TEST(CorrelatedAbsolutePoseFactor, ItWhitensWhatThePreviousErrorDoesNotExplain) {
  const Pose3 z_prev(Eigen::Vector3d(1, 2, 3), Eigen::Quaterniond::Identity());
  const Pose3 z_now(Eigen::Vector3d(1.5, 2, 3), Eigen::Quaterniond::Identity());
  const double rho = 0.8, sigma = 0.01;
  const Matrix6d S = Matrix6d::Identity() / sigma;
  const auto cost = CorrelatedAbsolutePoseFactor::Create(z_prev, z_now, rho, S);
  Vector6d e = Vector6d::Zero();
  e[0] = 0.02;
  // e_now = rho e_prev: nothing new.
  EXPECT_LT(Residuals(*cost, {PosePlus(z_prev, e), PosePlus(z_now, Vector6d(rho * e))}).norm(),
            1e-12);
  // e_prev = 0: the whole e_now, over sqrt(1 - rho^2) sigma.
  EXPECT_NEAR(Residuals(*cost, {z_prev, PosePlus(z_now, e)}).norm(),
              0.02 / (std::sqrt(1 - rho * rho) * sigma),
              1e-9);
  EXPECT_THROW(CorrelatedAbsolutePoseFactor::Create(z_prev, z_now, 1.0, S), std::invalid_argument);
  EXPECT_THROW(CorrelatedAbsolutePoseFactor::Create(z_prev, z_now, -0.1, S), std::invalid_argument);
}

TEST(CorrelatedAbsolutePoseFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(22);
  std::vector<std::pair<Pose3, Pose3>> cases;
  for (int trial = 0; trial < 40; ++trial) cases.emplace_back(RandomPose(rng), RandomPose(rng));
  for (const Pose3& edge : EdgePoses()) cases.emplace_back(edge, edge);
  for (const auto& [prev, now] : cases) {
    for (const double rho : {0.0, 0.5, 0.95}) {
      const Pose3 z_prev = PosePlus(prev, 0.3 * RandomTangent(rng));
      const Pose3 z_now = PosePlus(now, 0.3 * RandomTangent(rng));
      const auto cost = CorrelatedAbsolutePoseFactor::Create(
          z_prev, z_now, rho, SqrtInformationFromCovariance(RandomCovariance<6>(rng)));
      ExpectJacobiansMatchNumeric(*cost, {prev, now});
    }
  }
}

}  // namespace
}  // namespace mbfuse
