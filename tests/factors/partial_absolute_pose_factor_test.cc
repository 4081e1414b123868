// SPDX-License-Identifier: BSD-3-Clause
// An absolute pose with a singular information matrix: whitening, Jacobians, and no pull along
// what it does not observe.
#include "mbfuse/factors/partial_absolute_pose_factor.h"

#include <random>

#include <gtest/gtest.h>

#include "mbfuse/factors/absolute_pose_factor.h"
#include "mbfuse/factors/sqrt_information.h"
#include "testing/factor_checks.h"
#include "testing/random_poses.h"

namespace mbfuse {
namespace {

using testing::EdgePoses;
using testing::RandomPose;
using testing::Residuals;

// A corridor along x: the walls (normal y), floor and ceiling (normal z) observe everything but
// the position along x. Information of independent unit point-to-plane residuals, rank 5.
Matrix6d CorridorInformation(std::mt19937& rng) {
  Matrix6d W = Matrix6d::Zero();
  std::uniform_real_distribution<double> along(-3.0, 3.0), across(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d n = i % 2 ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d p_C(along(rng), across(rng), across(rng));
    Eigen::Matrix<double, 1, 6> J;
    J << n.transpose(), -(n.transpose() * Hat<double>(p_C));  // Camera at identity.
    W += 1e4 * J.transpose() * J;
  }
  return W;
}

TEST(PartialAbsolutePoseFactor, TheSquareRootKeepsOnlyObservedDirections) {
  std::mt19937 rng(5);
  const Matrix6d full = testing::RandomCovariance<6>(rng).inverse();
  for (const Matrix6d& W : {full, CorridorInformation(rng), Matrix6d::Zero().eval()}) {
    const auto S = SqrtOfSingularInformation(W);
    EXPECT_LT((S.transpose() * S - W).norm(), 1e-9 * std::max(1.0, W.norm()));
  }
  EXPECT_EQ(SqrtOfSingularInformation(full).rows(), 6);
  EXPECT_EQ(SqrtOfSingularInformation(CorridorInformation(rng)).rows(), 5);
  EXPECT_EQ(SqrtOfSingularInformation(Matrix6d::Zero()).rows(), 0);
  Matrix6d bad = full;
  bad(0, 1) = std::nan("");
  EXPECT_THROW(SqrtOfSingularInformation(bad), std::invalid_argument);
  bad = full;
  bad(0, 1) += 1.0;
  EXPECT_THROW(SqrtOfSingularInformation(bad), std::invalid_argument);
  EXPECT_THROW(SqrtOfSingularInformation(-full), std::invalid_argument);
  EXPECT_THROW(
      PartialAbsolutePoseFactor::Create(Pose3(), SqrtOfSingularInformation(Matrix6d::Zero())),
      std::invalid_argument);
}

TEST(PartialAbsolutePoseFactor, WhitensObservedDirectionsAndIgnoresTheNullSpace) {
  std::mt19937 rng(6);
  const Matrix6d W = CorridorInformation(rng);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(W);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose3 x = RandomPose(rng);
    const auto at = PartialAbsolutePoseFactor::Create(x, SqrtOfSingularInformation(W));
    EXPECT_LT(Residuals(*at, {x}).norm(), 1e-12);
    for (int i = 0; i < 6; ++i) {
      const Vector6d v = eigen.eigenvectors().col(i);
      const double lambda = eigen.eigenvalues()[i];
      if (lambda < 1e-6 * eigen.eigenvalues().maxCoeff()) {
        // Along the corridor: any offset, no residual.
        EXPECT_LT(Residuals(*at, {PosePlus(x, 2.0 * v)}).norm(), 1e-9);
      } else {
        EXPECT_NEAR(Residuals(*at, {PosePlus(x, 1e-4 * v)}).norm(),
                    1e-4 * std::sqrt(lambda),
                    1e-3 * 1e-4 * std::sqrt(lambda));
      }
    }
  }
}

TEST(PartialAbsolutePoseFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(7);
  std::vector<Pose3> states = EdgePoses();
  for (int i = 0; i < 30; ++i) states.push_back(RandomPose(rng));
  int k = 0;
  for (const Pose3& x : states) {
    // Rank 5 (the corridor) and rank 6, about measurements near and far from the state.
    const Matrix6d W =
        k++ % 2 ? CorridorInformation(rng) : testing::RandomCovariance<6>(rng).inverse().eval();
    const Pose3 measured =
        k % 3 ? PosePlus(x, 0.1 * testing::RandomVector(rng, 1.0).replicate<2, 1>())
              : RandomPose(rng);
    const auto cost = PartialAbsolutePoseFactor::Create(measured, SqrtOfSingularInformation(W));
    testing::ExpectJacobiansMatchNumeric(*cost, {x});
  }
}

// A corridor fix and a weak full prior somewhere else: the solution takes the fix's cross-corridor
// position, height and rotation and the prior's position along the corridor, exactly as the closed
// form (W_fix + W_prior)^-1 (W_fix e_fix + W_prior e_prior) says, to first order.
TEST(PartialAbsolutePoseFactor, NoPullAlongTheNullSpace) {
  std::mt19937 rng(8);
  const Matrix6d W = CorridorInformation(rng);
  const Pose3 fix(Eigen::Vector3d(4.0, 1.2, 1.5), Eigen::Quaterniond::Identity());
  const Pose3 prior_pose(Eigen::Vector3d(1.0, 1.0, 1.4),
                         ExpSO3<double>(Eigen::Vector3d(0.01, 0, 0.02)));
  const Matrix6d prior_covariance = (Vector6d() << 1, 1, 1, 0.1, 0.1, 0.1).finished().asDiagonal();
  const auto fix_cost = PartialAbsolutePoseFactor::Create(fix, SqrtOfSingularInformation(W));
  const auto prior_cost =
      AbsolutePoseFactor::Create(prior_pose, SqrtInformationFromCovariance(prior_covariance));
  const Pose3 solved = testing::SolveSinglePose({fix_cost.get(), prior_cost.get()}, prior_pose);
  // Along the corridor: the prior's x, untouched by the fix 3 m away.
  EXPECT_NEAR(solved.translation().x(), prior_pose.translation().x(), 1e-6);
  // Across: the fix (1e4 against 1 in information).
  EXPECT_NEAR(solved.translation().y(), 1.2, 1e-3);
  EXPECT_NEAR(solved.translation().z(), 1.5, 1e-3);
  EXPECT_LT(solved.rotation().angularDistance(fix.rotation()), 1e-3);
}

// The correlated partial pose: with rho = 0 the newer fix's own factor; the innovation
// e_now - rho e_prev whitened by S / sqrt(1 - rho^2); nothing along what the newer fix does not
// observe, whatever either state does there.
TEST(CorrelatedPartialAbsolutePoseFactor, WhitensWhatThePreviousErrorDoesNotExplainWhereObserved) {
  std::mt19937 rng(9);
  const Matrix6d W = CorridorInformation(rng);
  const auto S = SqrtOfSingularInformation(W);
  const Pose3 z_prev = RandomPose(rng), z_now = RandomPose(rng);
  for (int trial = 0; trial < 20; ++trial) {
    const Pose3 prev = PosePlus(z_prev, 0.05 * testing::RandomVector(rng, 1.0).replicate<2, 1>());
    const Pose3 now = PosePlus(z_now, 0.05 * testing::RandomVector(rng, 1.0).replicate<2, 1>());
    const auto independent = CorrelatedPartialAbsolutePoseFactor::Create(z_prev, z_now, 0.0, S);
    const auto own = PartialAbsolutePoseFactor::Create(z_now, S);
    EXPECT_LT((Residuals(*independent, {prev, now}) - Residuals(*own, {now})).norm(), 1e-9);
  }
  const double rho = 0.9;
  const auto cost = CorrelatedPartialAbsolutePoseFactor::Create(z_prev, z_now, rho, S);
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(W);
  for (int i = 0; i < 6; ++i) {
    const Vector6d v = eigen.eigenvectors().col(i);
    const double lambda = eigen.eigenvalues()[i];
    const Vector6d e = 1e-4 * v;
    // e_now = rho e_prev: nothing new, along every direction.
    EXPECT_LT(Residuals(*cost, {PosePlus(z_prev, e), PosePlus(z_now, Vector6d(rho * e))}).norm(),
              1e-9 * std::max(1.0, std::sqrt(lambda)));
    if (lambda < 1e-6 * eigen.eigenvalues().maxCoeff()) {
      // Along the corridor: either state anywhere, no residual.
      EXPECT_LT(Residuals(*cost, {PosePlus(z_prev, 2.0 * v), PosePlus(z_now, -3.0 * v)}).norm(),
                1e-9);
    } else {
      EXPECT_NEAR(Residuals(*cost, {z_prev, PosePlus(z_now, e)}).norm(),
                  1e-4 * std::sqrt(lambda / (1 - rho * rho)),
                  1e-3 * 1e-4 * std::sqrt(lambda / (1 - rho * rho)));
    }
  }
  EXPECT_THROW(CorrelatedPartialAbsolutePoseFactor::Create(z_prev, z_now, 1.0, S),
               std::invalid_argument);
  EXPECT_THROW(CorrelatedPartialAbsolutePoseFactor::Create(z_prev, z_now, -0.1, S),
               std::invalid_argument);
  EXPECT_THROW(CorrelatedPartialAbsolutePoseFactor::Create(
                   z_prev, z_now, 0.5, SqrtOfSingularInformation(Matrix6d::Zero())),
               std::invalid_argument);
}

TEST(CorrelatedPartialAbsolutePoseFactor, JacobiansMatchNumeric) {
  std::mt19937 rng(10);
  std::vector<std::pair<Pose3, Pose3>> cases;
  for (int i = 0; i < 30; ++i) cases.emplace_back(RandomPose(rng), RandomPose(rng));
  for (const Pose3& edge : EdgePoses()) cases.emplace_back(edge, edge);
  int k = 0;
  for (const auto& [prev, now] : cases) {
    const Matrix6d W =
        k++ % 2 ? CorridorInformation(rng) : testing::RandomCovariance<6>(rng).inverse().eval();
    for (const double rho : {0.0, 0.5, 0.95}) {
      const Pose3 z_prev = PosePlus(prev, 0.3 * testing::RandomVector(rng, 1.0).replicate<2, 1>());
      const Pose3 z_now =
          k % 3 ? PosePlus(now, 0.3 * testing::RandomVector(rng, 1.0).replicate<2, 1>())
                : RandomPose(rng);
      const auto cost = CorrelatedPartialAbsolutePoseFactor::Create(
          z_prev, z_now, rho, SqrtOfSingularInformation(W));
      testing::ExpectJacobiansMatchNumeric(*cost, {prev, now});
    }
  }
}

// What a corridor fix observes lies within what a corner's fix observes, not the other way round;
// a corridor along y observes the position along x, which one along x does not.
TEST(CorrelatedPartialAbsolutePoseFactor, ObservesWithinComparesTheObservedDirections) {
  std::mt19937 rng(11);
  const auto corridor = SqrtOfSingularInformation(CorridorInformation(rng));
  const auto corner = SqrtOfSingularInformation(testing::RandomCovariance<6>(rng).inverse());
  EXPECT_TRUE(ObservesWithin(corridor, corner, 0.01));
  EXPECT_FALSE(ObservesWithin(corner, corridor, 0.5));
  EXPECT_TRUE(
      ObservesWithin(corridor, SqrtOfSingularInformation(2.0 * CorridorInformation(rng)), 0.01));
  // The corridor turned 90 degrees about z: its walls' normal is x now.
  Matrix6d turn = Matrix6d::Identity();
  turn.topLeftCorner<3, 3>() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  const auto turned = SqrtOfSingularInformation(turn * CorridorInformation(rng) * turn.transpose());
  EXPECT_FALSE(ObservesWithin(turned, corridor, 0.5));
  EXPECT_FALSE(ObservesWithin(corridor, SqrtOfSingularInformation(Matrix6d::Zero()), 0.5));
  EXPECT_TRUE(ObservesWithin(SqrtOfSingularInformation(Matrix6d::Zero()),
                             SqrtOfSingularInformation(Matrix6d::Zero()),
                             0.5));
}

}  // namespace
}  // namespace mbfuse
