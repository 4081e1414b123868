// SPDX-License-Identifier: BSD-3-Clause
// Statistical checks of the odometry over many rendered frames (seconds: labelled slow).
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "mbfuse/common/statistics.h"
#include "mbfuse/evaluation/trajectory_metrics.h"
#include "mbfuse/odometry/rgbd_odometry.h"
#include "testing/rendered_scene.h"

namespace mbfuse {
namespace {

// The covariance's calibration over many frames: one NEES sample says little (a covariance 100
// times too large passes "below 22.5"), the distribution does. For chi-squared(6) the mean is 6
// and the median 5.35. Measured: mean 3.10, median 2.54 (a little cautious). The band holds
// chi-squared(6)'s own values and fails a covariance 2.5 times too small (mean 7.8, median 6.4)
// or too large (mean 1.24, median 1.02).
TEST(OdometryCalibration, CovarianceIsCalibratedOverManyFrames) {
  const testing::RenderedScene scene;
  auto odometry = MakeFeatureOdometry(KinectCamera());
  const Scenario hallway = MakeScenario("hallway", scene.building());
  std::vector<double> nees;
  for (int i = 0; i < 41; ++i) {
    const int64_t t_ns = 1'000'000'000 + int64_t{66'000'000} * i;
    const OdometryResult result =
        odometry->Process(scene.Frame(ScenarioPose(hallway, t_ns * 1e-9, 1), t_ns));
    if (!result.odometry) {
      continue;
    }
    const Pose3 truth = ScenarioPose(hallway, result.odometry->t_from_ns * 1e-9, 1).Inverse() *
                        ScenarioPose(hallway, result.odometry->t_to_ns * 1e-9, 1);
    nees.push_back(Nees(truth, result.odometry->T_from_to, result.odometry->covariance));
  }
  ASSERT_GE(nees.size(), 35u);
  const SampleSummary summary = Summarize(nees);
  EXPECT_GT(summary.mean, 1.5);
  EXPECT_LT(summary.mean, 7.0);
  EXPECT_GT(summary.median, 1.1);
  EXPECT_LT(summary.median, 6.0);
  std::printf("odometry NEES over %zu frames: mean %.2f median %.2f\n",
              nees.size(),
              summary.mean,
              summary.median);
}

}  // namespace
}  // namespace mbfuse
