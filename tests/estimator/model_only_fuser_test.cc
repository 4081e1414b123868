// SPDX-License-Identifier: BSD-3-Clause
// Mode `model`: the absolute poses alone, exactly, in stamp order, with the body pose derived.
#include <gtest/gtest.h>

#include "mbfuse/estimator/fuser.h"

namespace mbfuse {
namespace {

AbsolutePose Absolute(int64_t t_ns, double x) {
  AbsolutePose pose;
  pose.t_ns = t_ns;
  pose.T_M_C = Pose3(Eigen::Vector3d(x, 0.5, -1.0),
                     Eigen::Quaterniond(Eigen::AngleAxisd(x, Eigen::Vector3d::UnitZ())));
  pose.covariance = Matrix6d::Identity() * (1e-4 + x * 1e-5);
  return pose;
}

RelativePose Odometry(int64_t from, int64_t to) {
  RelativePose odometry;
  odometry.t_from_ns = from;
  odometry.t_to_ns = to;
  odometry.T_from_to = Pose3(Eigen::Vector3d(1.0, 0, 0), Eigen::Quaterniond::Identity());
  return odometry;
}

TEST(ModelOnlyFuser, TheTrajectoryIsTheAbsolutePosesInStampOrder) {
  FuserOptions options;
  options.T_B_C = Pose3(Eigen::Vector3d(0.1, 0, 0.2), Eigen::Quaterniond::Identity());
  const auto fuser = MakeFuser(FusionMode::kModel, options);
  EXPECT_FALSE(fuser->Latest());
  EXPECT_EQ(fuser->AddAbsolute(Absolute(100, 1.0)), Verdict::kInitialized);
  fuser->AddOdometry(Odometry(100, 200));  // Ignored: no motion model.
  EXPECT_EQ(fuser->Latest()->t_ns, 100);
  EXPECT_EQ(fuser->AddAbsolute(Absolute(300, 3.0)), Verdict::kAccepted);
  EXPECT_EQ(fuser->AddAbsolute(Absolute(200, 2.0)), Verdict::kAccepted);  // Late: inserted.
  EXPECT_EQ(fuser->AddAbsolute(Absolute(300, 4.0)), Verdict::kAccepted);  // Same stamp: replaces.
  const std::vector<PoseEstimate> trajectory = fuser->Trajectory();
  ASSERT_EQ(trajectory.size(), 3u);
  const double expected_x[] = {1.0, 2.0, 4.0};
  for (size_t i = 0; i < 3; ++i) {
    const AbsolutePose given = Absolute(trajectory[i].t_ns, expected_x[i]);
    EXPECT_EQ(trajectory[i].t_ns, static_cast<int64_t>(100 * (i + 1)));
    EXPECT_EQ(trajectory[i].T_M_C.ToVector(), given.T_M_C.ToVector());
    EXPECT_EQ(trajectory[i].covariance, given.covariance);
    EXPECT_EQ(trajectory[i].status, EstimateStatus::kFused);
    // The body is 0.1 m along x and 0.2 m along z of the camera: T_M_B = T_M_C * T_B_C^-1.
    EXPECT_TRUE(trajectory[i].T_M_B.ToVector().isApprox(
        (given.T_M_C * options.T_B_C.Inverse()).ToVector(), 1e-12));
  }
  EXPECT_EQ(fuser->Latest()->t_ns, 300);
  EXPECT_EQ(fuser->diagnostics().absolute_accepted, 4);
  EXPECT_EQ(fuser->diagnostics().odometry_received, 1);
}

TEST(ModelOnlyFuser, ResetAndSetPoseStartOver) {
  const auto fuser = MakeFuser(FusionMode::kModel);
  fuser->AddAbsolute(Absolute(100, 1.0));
  fuser->AddOdometry(Odometry(100, 200));
  EXPECT_THROW(fuser->AddOdometry(Odometry(250, 300)), std::invalid_argument);  // Does not chain.
  fuser->Reset();
  EXPECT_FALSE(fuser->Latest());
  fuser->AddOdometry(Odometry(250, 300));  // After a reset, odometry may start anywhere.
  EXPECT_EQ(fuser->AddAbsolute(Absolute(400, 1.0)), Verdict::kInitialized);
  fuser->SetPose(500, Absolute(500, 2.0).T_M_C, Matrix6d::Identity());
  ASSERT_EQ(fuser->Trajectory().size(), 1u);
  EXPECT_EQ(fuser->Latest()->t_ns, 500);
  EXPECT_EQ(ParseFusionMode("model"), FusionMode::kModel);
  EXPECT_FALSE(UsesOdometry(FusionMode::kModel));
  EXPECT_TRUE(UsesOdometry(FusionMode::kSmoothing));
}

}  // namespace
}  // namespace mbfuse
