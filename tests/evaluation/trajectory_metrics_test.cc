// SPDX-License-Identifier: BSD-3-Clause
// Trajectory errors against exact offsets: the RMS, the median and the largest position error of
// estimates moved by known distances, and estimates without ground truth at their stamp skipped.
#include "mbfuse/evaluation/trajectory_metrics.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace mbfuse {
namespace {

std::vector<StampedPose> Moved(const std::vector<StampedPose>& truth,
                               const std::vector<double>& offsets_m) {
  std::vector<StampedPose> estimate = truth;
  for (size_t i = 0; i < estimate.size(); ++i)
    estimate[i].T_M_C = Pose3(truth[i].T_M_C.translation() + Eigen::Vector3d(0, offsets_m[i], 0),
                              truth[i].T_M_C.rotation());
  return estimate;
}

std::vector<StampedPose> Line(int n) {
  std::vector<StampedPose> truth;
  for (int k = 0; k < n; ++k)
    truth.push_back({k * 1000,
                     Pose3(Eigen::Vector3d(0.1 * k, 0, 1), Eigen::Quaterniond::Identity()),
                     Matrix6d::Zero()});
  return truth;
}

TEST(CompareTrajectories, MedianRmsAndMaxOfKnownOffsets) {
  const std::vector<StampedPose> truth = Line(5);
  const TrajectoryErrors odd =
      CompareTrajectories(Moved(truth, {0.001, 0.004, 0.002, 0.010, 0.003}), truth);
  EXPECT_EQ(odd.matched, 5);
  EXPECT_NEAR(odd.ate_median_m, 0.003, 1e-12);
  EXPECT_NEAR(odd.ate_max_m, 0.010, 1e-12);
  EXPECT_NEAR(odd.ate_rmse_m, std::sqrt((1 + 16 + 4 + 100 + 9) * 1e-6 / 5), 1e-12);

  const std::vector<StampedPose> four(truth.begin(), truth.begin() + 4);
  const TrajectoryErrors even =
      CompareTrajectories(Moved(four, {0.004, 0.001, 0.008, 0.002}), four);
  EXPECT_NEAR(even.ate_median_m, 0.003, 1e-12);  // The middle two's mean.
}

TEST(CompareTrajectories, EstimatesWithoutTruthAtTheirStampAreSkipped) {
  const std::vector<StampedPose> truth = Line(3);
  std::vector<StampedPose> estimate = Moved(truth, {0.002, 0.002, 0.002});
  estimate[1].t_ns += 1;  // No ground truth there: not matched, not counted.
  estimate[1].T_M_C = Pose3(Eigen::Vector3d(9, 9, 9), Eigen::Quaterniond::Identity());
  const TrajectoryErrors errors = CompareTrajectories(estimate, truth);
  EXPECT_EQ(errors.matched, 2);
  EXPECT_NEAR(errors.ate_median_m, 0.002, 1e-12);
  EXPECT_NEAR(errors.ate_max_m, 0.002, 1e-12);
}

// Confidently wrong: more than 10 cm off and outside its own 99.9 % ellipsoid. 20 cm off with a
// 1 cm sigma is; 20 cm off with a 1 m sigma is not (it said so); 5 cm off is not, whatever it says.
TEST(CompareTrajectories, ConfidentlyWrongIsFarAndOutsideItsOwnEllipsoid) {
  const std::vector<StampedPose> truth = Line(4);
  std::vector<StampedPose> estimate = Moved(truth, {0.20, 0.20, 0.05, 0.20});
  estimate[0].covariance = Matrix6d::Identity() * 1e-4;  // 1 cm, 0.01 rad.
  estimate[1].covariance = Matrix6d::Identity() * 1.0;
  estimate[2].covariance = Matrix6d::Identity() * 1e-6;
  estimate[3].covariance = Matrix6d::Zero();  // No uncertainty claimed: taken as certain.
  EXPECT_EQ(CompareTrajectories(estimate, truth).confidently_wrong, 2);
}

TEST(CompareTrajectories, NothingMatchedIsAllZero) {
  const TrajectoryErrors errors = CompareTrajectories({}, Line(3));
  EXPECT_EQ(errors.matched, 0);
  EXPECT_EQ(errors.ate_median_m, 0.0);
  EXPECT_EQ(errors.ate_rmse_m, 0.0);
}

}  // namespace
}  // namespace mbfuse
