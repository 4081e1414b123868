// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/chi_squared.h"

#include <stdexcept>

#include <gtest/gtest.h>

namespace mbfuse {
namespace {

// Reference values from standard chi-squared tables.
TEST(ChiSquared, QuantilesMatchTables) {
  EXPECT_NEAR(ChiSquaredQuantile(1, 0.95), 3.841459, 1e-5);
  EXPECT_NEAR(ChiSquaredQuantile(2, 0.99), 9.210340, 1e-5);
  EXPECT_NEAR(ChiSquaredQuantile(3, 0.95), 7.814728, 1e-5);
  EXPECT_NEAR(ChiSquaredQuantile(6, 0.95), 12.591587, 1e-5);
  EXPECT_NEAR(ChiSquaredQuantile(6, 0.99), 16.811894, 1e-5);
  EXPECT_NEAR(ChiSquaredQuantile(6, 0.999), 22.457744, 1e-5);
  EXPECT_NEAR(ChiSquaredQuantile(300, 0.025), 253.9123, 1e-3);
  EXPECT_NEAR(ChiSquaredQuantile(300, 0.975), 349.8744, 1e-3);
}

TEST(ChiSquared, CdfInvertsQuantile) {
  for (const int dof : {1, 2, 5, 6, 12, 100}) {
    for (const double p : {0.001, 0.05, 0.5, 0.95, 0.999}) {
      EXPECT_NEAR(ChiSquaredCdf(dof, ChiSquaredQuantile(dof, p)), p, 1e-9);
    }
  }
}

TEST(ChiSquared, RejectsInvalidArguments) {
  EXPECT_THROW(ChiSquaredQuantile(0, 0.5), std::invalid_argument);
  EXPECT_THROW(ChiSquaredQuantile(6, 1.0), std::invalid_argument);
  EXPECT_THROW(ChiSquaredQuantile(6, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace mbfuse
