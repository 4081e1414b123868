// SPDX-License-Identifier: BSD-3-Clause
// The one association of estimates with ground truth, against pairs worked out by hand.
#include "mbfuse/evaluation/association.h"

#include <gtest/gtest.h>

namespace mbfuse {
namespace {

StampedPose At(int64_t t_ns, double x) {
  return {t_ns, Pose3(Eigen::Vector3d(x, 0, 0), Eigen::Quaterniond::Identity()), Matrix6d::Zero()};
}

TEST(AssociateWithTruth, PairsTheClosestWithinTheToleranceOnceAndRestampsTheTruth) {
  constexpr int64_t kMs = 1'000'000;
  // Ground truth at 100 Hz (mocap), estimates at ~30 Hz with jitter, one far from any sample.
  std::vector<StampedPose> truth;
  truth.reserve(20);
  for (int k = 0; k < 20; ++k) truth.push_back(At(k * 10 * kMs, k));
  const std::vector<StampedPose> estimate = {
      At(2 * kMs, 100), At(36 * kMs, 101), At(64 * kMs, 102), At(500 * kMs, 103)};
  const AssociatedPoses pairs = AssociateWithTruth(estimate, truth, 5 * kMs);
  ASSERT_EQ(pairs.estimate.size(), 3u);
  ASSERT_EQ(pairs.truth.size(), 3u);
  // 2 ms -> truth at 0 ms; 36 ms -> 40 ms; 64 ms -> 60 ms; 500 ms: nothing within 5 ms.
  const double expected_truth_x[] = {0, 4, 6};
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(pairs.estimate[i].t_ns, estimate[i].t_ns);
    EXPECT_EQ(pairs.truth[i].t_ns, estimate[i].t_ns) << "re-stamped to the estimate";
    EXPECT_EQ(pairs.truth[i].T_M_C.translation().x(), expected_truth_x[i]);
  }
}

TEST(AssociateWithTruth, ATruthPoseServesOneEstimateOnly) {
  // Two estimates 2 ms either side of one truth sample: the closer wins, the other gets the next
  // closest within the tolerance, or nothing.
  const std::vector<StampedPose> truth = {At(100, 1), At(110, 2)};
  const AssociatedPoses pairs = AssociateWithTruth({At(99, 0), At(102, 0)}, truth, 10);
  ASSERT_EQ(pairs.truth.size(), 2u);
  EXPECT_EQ(pairs.truth[0].T_M_C.translation().x(), 1);  // 99 -> 100 (1 ns off).
  EXPECT_EQ(pairs.truth[1].T_M_C.translation().x(), 2);  // 102 -> 110 (8 ns): 100 is taken.
  EXPECT_TRUE(AssociateWithTruth({At(99, 0)}, {}, 10).estimate.empty());
}

// One estimate against the truth at its stamp: a known offset of 3 cm and 2 degrees.
TEST(ErrorAgainstTruth, GivesTheOffsetWorkedOutByHandAndNothingWithoutATruth) {
  constexpr int64_t kMs = 1'000'000;
  const std::vector<StampedPose> truth = {At(0, 0.0), At(100 * kMs, 1.0)};
  StampedPose estimate = At(101 * kMs, 1.03);
  const double angle = 2.0 * M_PI / 180.0;
  estimate.T_M_C = Pose3(estimate.T_M_C.translation(),
                         Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ())));
  const std::optional<PoseError> error = ErrorAgainstTruth(estimate, truth, 5 * kMs);
  ASSERT_TRUE(error);
  EXPECT_NEAR(error->position_m, 0.03, 1e-12);
  EXPECT_NEAR(error->rotation_deg, 2.0, 1e-9);
  // The tangent takes the estimate to the truth: PosePlus(estimate, tangent) == truth.
  const Pose3 back = PosePlus(estimate.T_M_C, error->tangent);
  EXPECT_NEAR((back.translation() - truth[1].T_M_C.translation()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(back.rotation().angularDistance(truth[1].T_M_C.rotation()), 0.0, 1e-12);
  EXPECT_FALSE(ErrorAgainstTruth(At(50 * kMs, 0.5), truth, 5 * kMs));
}

// Two runs' estimates of the same frames: only shared stamps before the limit count.
TEST(ChangeBetween, ComparesSharedStampsBeforeTheLimitOnly) {
  const std::vector<StampedPose> a = {At(1, 0.0), At(2, 1.0), At(3, 2.0), At(4, 9.0)};
  const std::vector<StampedPose> b = {At(2, 1.25), At(3, 2.5), At(4, 0.0), At(5, 7.0)};
  const TrajectoryChange change = ChangeBetween(a, b, 4);
  EXPECT_EQ(change.compared, 2);  // Stamps 2 and 3; 1 is not in b, 4 is not before the limit.
  EXPECT_DOUBLE_EQ(change.max_position_m, 0.5);
  EXPECT_EQ(ChangeBetween(a, {}, 100).compared, 0);
}

}  // namespace
}  // namespace mbfuse
