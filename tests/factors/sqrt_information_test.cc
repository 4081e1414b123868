// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/factors/sqrt_information.h"

#include <limits>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "testing/random_poses.h"

namespace mbfuse {
namespace {

TEST(SqrtInformation, SquaresToTheInverseCovariance) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 100; ++trial) {
    const Matrix6d Sigma = testing::RandomCovariance<6>(rng);
    const Matrix6d S = SqrtInformationFromCovariance(Sigma);
    // S^T S Sigma = I, checked without forming an inverse.
    EXPECT_LT((S.transpose() * S * Sigma - Matrix6d::Identity()).norm(), 1e-7);
    EXPECT_TRUE(S.isLowerTriangular());
  }
}

TEST(SqrtInformation, ADrawOfTheNoiseWhitensToUnitVariance) {
  std::mt19937 rng(3);
  const Matrix6d Sigma = testing::RandomCovariance<6>(rng);
  const Matrix6d S = SqrtInformationFromCovariance(Sigma);
  double sum_sq = 0.0;
  constexpr int kDraws = 20000;
  for (int i = 0; i < kDraws; ++i) {
    sum_sq += (S * testing::SampleGaussian<6>(rng, Sigma)).squaredNorm();
  }
  EXPECT_NEAR(sum_sq / kDraws, 6.0, 0.15);  // E|S e|^2 = 6; std of the mean ~0.024.
}

TEST(SqrtInformation, RejectsBadCovariances) {
  Matrix6d nan = Matrix6d::Identity();
  nan(2, 2) = std::numeric_limits<double>::quiet_NaN();
  Matrix6d asymmetric = Matrix6d::Identity();
  asymmetric(0, 1) = 0.5;
  Matrix6d indefinite = Matrix6d::Identity();
  indefinite(3, 3) = -1e-6;
  const Matrix6d singular = Matrix6d::Zero();
  for (const Matrix6d& bad : {nan, asymmetric, indefinite, singular}) {
    EXPECT_THROW(SqrtInformationFromCovariance(bad), std::invalid_argument);
    std::string why;
    EXPECT_FALSE(IsValidCovariance(bad, &why));
    EXPECT_FALSE(why.empty());
  }
  EXPECT_THROW(SqrtInformationFromCovariance(Eigen::MatrixXd::Identity(2, 3)),
               std::invalid_argument);
}

}  // namespace
}  // namespace mbfuse
