// SPDX-License-Identifier: BSD-3-Clause
// With 10% gross absolute-pose outliers (0.5-1 m and/or 10-20 deg), the chi-squared gate must
// reject at least 99% of them and accept at least 98% of the inliers.
#include <gtest/gtest.h>

#include "testing/fuser_helpers.h"

namespace mbfuse {
namespace {

class Gating : public ::testing::TestWithParam<FusionMode> {};

TEST_P(Gating, RejectsOutliersAndKeepsInliers) {
  int outliers = 0;
  int outliers_rejected = 0;
  int inliers = 0;
  int inliers_accepted = 0;
  for (uint32_t seed = 0; seed < 5; ++seed) {  // Enough for 100+ outliers.
    StreamOptions options;                     // Default drift, dropouts and 10% outliers.
    options.duration_s = 60.0;
    const SimulatedStreams sequence = SimulateStreams(StreamScenario::kChain, options, seed);
    auto fuser = MakeFuser(GetParam());
    const testing::RunResult result = testing::RunFuser(*fuser, sequence);
    for (std::size_t i = 1; i < result.verdicts.size(); ++i) {  // 0 initialised.
      if (result.outlier[i]) {
        ++outliers;
        outliers_rejected += result.verdicts[i] == Verdict::kGated ? 1 : 0;
      } else {
        ++inliers;
        inliers_accepted += result.verdicts[i] == Verdict::kAccepted ? 1 : 0;
      }
    }
  }
  ASSERT_GT(outliers, 100);
  EXPECT_GE(outliers_rejected, 0.99 * outliers) << outliers_rejected << " of " << outliers;
  EXPECT_GE(inliers_accepted, 0.98 * inliers) << inliers_accepted << " of " << inliers;
}

INSTANTIATE_TEST_SUITE_P(
    Modes,
    Gating,
    ::testing::Values(FusionMode::kSmoothing, FusionMode::kEkf, FusionMode::kResetGated),
    [](const auto& param_info) { return std::string(ToString(param_info.param)); });

}  // namespace
}  // namespace mbfuse
