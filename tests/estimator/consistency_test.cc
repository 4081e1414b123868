// SPDX-License-Identifier: BSD-3-Clause
// Monte Carlo NEES: with measurements whose noise matches their covariances, the online estimate
// of smoothing and ekf must be consistent (Bar-Shalom et al. 2001, Sec. 5.4.2).
#include <gtest/gtest.h>

#include "mbfuse/estimator/chi_squared.h"
#include "mbfuse/evaluation/trajectory_metrics.h"
#include "testing/fuser_helpers.h"

namespace mbfuse {
namespace {

class Consistency : public ::testing::TestWithParam<FusionMode> {};

TEST_P(Consistency, MonteCarloNeesIsInsideTheChiSquaredBand) {
  constexpr int kRuns = 40;
  StreamOptions options = testing::ConsistentOptions();
  options.duration_s = 6.0;
  std::vector<double> nees_sum;  // Per online step, summed over runs.
  for (int run = 0; run < kRuns; ++run) {
    const SimulatedStreams sequence =
        SimulateStreams(StreamScenario::kCorridorWalk, options, 1000 + run);
    auto fuser = MakeFuser(GetParam());
    const testing::RunResult result = testing::RunFuser(*fuser, sequence);
    nees_sum.resize(result.online.size(), 0.0);
    for (std::size_t i = 0; i < result.online.size(); ++i) {
      const PoseEstimate& estimate = result.online[i];
      const Pose3& truth = sequence.groundtruth[testing::FrameAt(sequence, estimate.t_ns)];
      nees_sum[i] += Nees(truth, estimate.T_M_C, estimate.covariance);
    }
  }
  // Each step's average over runs, times kRuns, is chi-squared with 6 kRuns DoF.
  const double lo = ChiSquaredQuantile(6 * kRuns, 0.025) / kRuns;
  const double hi = ChiSquaredQuantile(6 * kRuns, 0.975) / kRuns;
  int inside = 0;
  double mean = 0.0;
  for (const double sum : nees_sum) {
    const double average = sum / kRuns;
    inside += average >= lo && average <= hi ? 1 : 0;
    mean += average / nees_sum.size();
  }
  const double fraction_inside = static_cast<double>(inside) / nees_sum.size();
  // 95% of steps in the band is the ideal; steps are correlated in time, so allow 85%.
  EXPECT_GE(fraction_inside, 0.85) << "band [" << lo << ", " << hi << "], mean NEES " << mean;
  EXPECT_NEAR(mean, 6.0, 0.6);
}

INSTANTIATE_TEST_SUITE_P(Modes,
                         Consistency,
                         ::testing::Values(FusionMode::kSmoothing, FusionMode::kEkf),
                         [](const auto& param_info) {
                           return std::string(ToString(param_info.param));
                         });

}  // namespace
}  // namespace mbfuse
