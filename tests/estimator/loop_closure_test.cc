// SPDX-License-Identifier: BSD-3-Clause
// Relative poses between non-consecutive states (small loop closures against keyframes).
#include <gtest/gtest.h>

#include "mbfuse/estimator/fuser.h"
#include "mbfuse/estimator/sliding_window_smoother.h"

namespace mbfuse {
namespace {

constexpr int64_t kStep = 33'000'000;

Pose3 Truth(int k) {
  // A walk along x turning slowly about z.
  return Pose3(Eigen::Vector3d(0.03 * k, 0.01 * k * k * 0.01, 0.0),
               Eigen::Quaterniond(Eigen::AngleAxisd(0.004 * k, Eigen::Vector3d::UnitZ())));
}

Matrix6d Diagonal(double position, double rotation) {
  Matrix6d c = Matrix6d::Zero();
  c.diagonal() << Eigen::Vector3d::Constant(position * position),
      Eigen::Vector3d::Constant(rotation * rotation);
  return c;
}

// 60 states with biased odometry (drifts), an absolute pose at state 0 only, and optionally one
// closure from state 10 to state 59 measured exactly.
void RunWalk(Fuser& fuser, bool close) {
  fuser.AddAbsolute({0, Truth(0), Diagonal(0.001, 0.001), 1.0});
  const Pose3 bias(Eigen::Vector3d(0.002, 0.0, 0.0),
                   Eigen::Quaterniond(Eigen::AngleAxisd(0.002, Eigen::Vector3d::UnitZ())));
  for (int k = 1; k < 60; ++k) {
    RelativePose odometry;
    odometry.t_from_ns = (k - 1) * kStep;
    odometry.t_to_ns = k * kStep;
    odometry.T_from_to = Truth(k - 1).Inverse() * Truth(k) * bias;
    odometry.covariance = Diagonal(0.003, 0.003);
    fuser.AddOdometry(odometry);
  }
  if (!close)
    return;
  RelativePose closure;
  closure.t_from_ns = 10 * kStep;
  closure.t_to_ns = 59 * kStep;
  closure.T_from_to = Truth(10).Inverse() * Truth(59);
  closure.covariance = Diagonal(0.002, 0.002);
  EXPECT_EQ(fuser.AddLoopClosure(closure), Verdict::kAccepted);
}

double LatestError(const Fuser& fuser) {
  return (fuser.Latest()->T_M_C.translation() - Truth(59).translation()).norm();
}

TEST(LoopClosure, SmoothingMatchesBatchAndReducesDrift) {
  SmootherOptions window;
  window.window_size = 100;  // Both closure states stay in the window.
  auto open = MakeFuser(FusionMode::kSmoothing, FuserOptions(), window);
  auto smoothing = MakeFuser(FusionMode::kSmoothing, FuserOptions(), window);
  auto batch = MakeFuser(FusionMode::kBatch, FuserOptions(), window);
  RunWalk(*open, false);
  RunWalk(*smoothing, true);
  RunWalk(*batch, true);
  EXPECT_LT(LatestError(*smoothing), 0.5 * LatestError(*open));
  EXPECT_LT(
      (smoothing->Latest()->T_M_C.translation() - batch->Latest()->T_M_C.translation()).norm(),
      1e-6);
  const auto a = smoothing->Trajectory();
  const auto b = batch->Trajectory();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); i += 7) {
    EXPECT_LT((a[i].T_M_C.translation() - b[i].T_M_C.translation()).norm(), 1e-6) << i;
  }
}

TEST(LoopClosure, OutsideTheWindowIsTooOldAndFiltersIgnoreIt) {
  SmootherOptions small;
  small.window_size = 20;
  auto smoothing = MakeFuser(FusionMode::kSmoothing, FuserOptions(), small);
  RunWalk(*smoothing, false);
  RelativePose closure;
  closure.t_from_ns = 10 * kStep;  // Marginalised long ago.
  closure.t_to_ns = 59 * kStep;
  closure.T_from_to = Truth(10).Inverse() * Truth(59);
  closure.covariance = Diagonal(0.002, 0.002);
  EXPECT_EQ(smoothing->AddLoopClosure(closure), Verdict::kTooOld);
  auto ekf = MakeFuser(FusionMode::kEkf);
  RunWalk(*ekf, false);
  EXPECT_EQ(ekf->AddLoopClosure(closure), Verdict::kIgnored);
  closure.t_from_ns = 50 * kStep;
  closure.covariance(0, 0) = -1.0;
  EXPECT_THROW(smoothing->AddLoopClosure(closure), std::invalid_argument);
}

}  // namespace
}  // namespace mbfuse
