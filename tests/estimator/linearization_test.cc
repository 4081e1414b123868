// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/internal/linearization.h"

#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "testing/random_poses.h"

namespace mbfuse::internal {
namespace {

using mbfuse::testing::RandomMatrix;

// The exact reference: H' = H_kk - H_km H_mm^-1 H_mk, g' = g_k - H_km H_mm^-1 g_m.
TEST(MarginalizeLinearSystem, MatchesTheDenseSchurComplement) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::MatrixXd J = RandomMatrix(rng, 30, 18);  // Marginalise 1 pose onto 2.
    const Eigen::VectorXd r = RandomMatrix(rng, 30, 1);
    const SquareRootPrior prior = MarginalizeLinearSystem(J, r, kPoseTangentSize, 1e-12);
    const Eigen::MatrixXd H = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    const Eigen::MatrixXd H_mm_inv = H.topLeftCorner(6, 6).inverse();  // Reference only.
    const Eigen::MatrixXd H_schur = H.bottomRightCorner(12, 12) -
                                    H.bottomLeftCorner(12, 6) * H_mm_inv * H.topRightCorner(6, 12);
    const Eigen::VectorXd g_schur = g.tail(12) - H.bottomLeftCorner(12, 6) * H_mm_inv * g.head(6);
    EXPECT_EQ(prior.rank, 12);
    EXPECT_LT((prior.S.transpose() * prior.S - H_schur).norm(), 1e-9 * H_schur.norm());
    EXPECT_LT((prior.S.transpose() * prior.b - g_schur).norm(), 1e-9 * (1.0 + g_schur.norm()));
  }
}

TEST(MarginalizeLinearSystem, HandlesRankDeficiency) {
  std::mt19937 rng(1);
  // The kept poses see only 4 independent directions: the prior must have rank 4, not 12.
  const Eigen::MatrixXd basis = RandomMatrix(rng, 4, 12);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(16, 18);
  J.topLeftCorner(6, 6) = RandomMatrix(rng, 6, 6);
  J.block(6, 6, 4, 12) = basis;
  J.block(10, 0, 6, 6) = RandomMatrix(rng, 6, 6);
  const Eigen::VectorXd r = RandomMatrix(rng, 16, 1);
  const SquareRootPrior prior = MarginalizeLinearSystem(J, r, kPoseTangentSize, 1e-10);
  EXPECT_EQ(prior.rank, 4);
  EXPECT_EQ(prior.S.rows(), 4);
  EXPECT_LT((prior.S.transpose() * prior.S - basis.transpose() * basis).norm(), 1e-9);
}

TEST(MarginalizeLinearSystem, HandlesAnUnconstrainedMarginalizedDirection) {
  std::mt19937 rng(2);
  // Column 0 of the marginalised pose is never observed: elimination must not divide by zero.
  Eigen::MatrixXd J = RandomMatrix(rng, 20, 12);
  J.col(0).setZero();
  const Eigen::VectorXd r = RandomMatrix(rng, 20, 1);
  const SquareRootPrior prior = MarginalizeLinearSystem(J, r, kPoseTangentSize, 1e-12);
  EXPECT_TRUE(prior.S.allFinite());
  EXPECT_TRUE(prior.b.allFinite());
  EXPECT_EQ(prior.rank, 6);
  // Reference: eliminate the 5 observed columns only.
  const Eigen::MatrixXd H = J.transpose() * J;
  const Eigen::MatrixXd H_mm = H.block(1, 1, 5, 5);
  const Eigen::MatrixXd H_km = H.block(6, 1, 6, 5);
  const Eigen::MatrixXd H_schur =
      H.bottomRightCorner(6, 6) - H_km * H_mm.inverse() * H_km.transpose();
  EXPECT_LT((prior.S.transpose() * prior.S - H_schur).norm(), 1e-8 * H_schur.norm());
}

}  // namespace
}  // namespace mbfuse::internal
