// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/factors/marginalization_prior_factor.h"

#include <random>

#include <gtest/gtest.h>

#include "testing/factor_checks.h"
#include "testing/random_poses.h"

namespace mbfuse {
namespace {

using testing::RandomPose;
using testing::Residuals;

using testing::RandomMatrix;

TEST(MarginalizationPriorFactor, ResidualIsBAtTheLinearizationPoint) {
  std::mt19937 rng(42);
  const std::vector<Pose3> xbar = {RandomPose(rng), RandomPose(rng)};
  const Eigen::MatrixXd S = RandomMatrix(rng, 9, 12);  // Rank 9 < 12: a partial prior.
  const Eigen::VectorXd b = RandomMatrix(rng, 9, 1);
  const auto cost = MarginalizationPriorFactor::Create(xbar, S, b);
  EXPECT_EQ(cost->num_residuals(), 9);
  EXPECT_LT((Residuals(*cost, xbar) - b).norm(), 1e-12);
}

TEST(MarginalizationPriorFactor, IsLinearInTheManifoldMinus) {
  std::mt19937 rng(1);
  const std::vector<Pose3> xbar = {RandomPose(rng), RandomPose(rng), RandomPose(rng)};
  const Eigen::MatrixXd S = RandomMatrix(rng, 18, 18);
  const Eigen::VectorXd b = Eigen::VectorXd::Zero(18);
  const auto cost = MarginalizationPriorFactor::Create(xbar, S, b);
  Eigen::VectorXd d = 0.1 * RandomMatrix(rng, 18, 1);
  std::vector<Pose3> x;
  x.reserve(3);
  for (int i = 0; i < 3; ++i) {
    x.push_back(PosePlus<double>(xbar[i], d.segment<6>(6 * i)));
  }
  EXPECT_LT((Residuals(*cost, x) - S * d).norm(), 1e-10);
}

// Away from xbar too: the Jacobian is the exact derivative of x [-] xbar (not the one at xbar).
TEST(MarginalizationPriorFactor, JacobiansMatchNumericAwayFromLinearizationPoint) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 30; ++trial) {
    std::vector<Pose3> xbar = {RandomPose(rng), RandomPose(rng)};
    if (trial < 6) {
      xbar[0] = testing::EdgePoses()[trial];
    }
    const auto cost = MarginalizationPriorFactor::Create(
        xbar, RandomMatrix(rng, 12, 12), RandomMatrix(rng, 12, 1));
    Vector6d push;
    push << 0.5, -0.3, 0.2, 0.6, -0.4, 0.3;
    testing::ExpectJacobiansMatchNumeric(
        *cost, {PosePlus(xbar[0], push), PosePlus(xbar[1], Vector6d(-push))});
    testing::ExpectJacobiansMatchNumeric(*cost, xbar);
  }
}

TEST(MarginalizationPriorFactor, SolveRecoversTheLinearizationPointShiftedByB) {
  std::mt19937 rng(3);
  const Pose3 xbar = RandomPose(rng);
  const Eigen::MatrixXd S = 10.0 * Eigen::MatrixXd::Identity(6, 6);
  Eigen::VectorXd b(6);
  b << 0.1, 0.2, -0.1, 0.05, 0.0, -0.05;
  const auto cost = MarginalizationPriorFactor::Create({xbar}, S, b);
  const Pose3 solved =
      testing::SolveSinglePose({cost.get()}, PosePlus(xbar, Vector6d::Constant(0.2)));
  // Minimum at S d + b = 0: d = -b / 10.
  const Vector6d d = PoseMinus(solved, xbar);
  EXPECT_LT((d + b / 10.0).norm(), 1e-9);
}

}  // namespace
}  // namespace mbfuse
