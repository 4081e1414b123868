// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/estimator/filter_fuser.h"

#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "testing/fuser_helpers.h"
#include "testing/random_poses.h"

namespace mbfuse {
namespace {

AbsolutePose Absolute(int64_t t_ns, const Pose3& pose, const Matrix6d& covariance) {
  AbsolutePose absolute;
  absolute.t_ns = t_ns;
  absolute.T_M_C = pose;
  absolute.covariance = covariance;
  return absolute;
}

RelativePose Step(int64_t from, int64_t to, const Pose3& motion, const Matrix6d& covariance) {
  RelativePose odometry;
  odometry.t_from_ns = from;
  odometry.t_to_ns = to;
  odometry.T_from_to = motion;
  odometry.covariance = covariance;
  return odometry;
}

// With H = I and a pure translation offset the EKF update is the scalar-free closed form
// x+ = x + P (P + R)^-1 (z - x), P+ = P - P (P + R)^-1 P.
TEST(FilterFuser, KalmanUpdateMatchesTheClosedForm) {
  FilterFuser ekf(FilterFuser::Update::kKalman, FuserOptions());
  Matrix6d P0 = Matrix6d::Identity() * 0.04;
  P0(0, 1) = P0(1, 0) = 0.01;
  ekf.AddAbsolute(Absolute(0, Pose3::Identity(), P0));
  Matrix6d R = Matrix6d::Identity() * 0.01;
  R(2, 2) = 0.09;
  const Pose3 z(Eigen::Vector3d(0.1, -0.05, 0.2), Eigen::Quaterniond::Identity());
  EXPECT_EQ(ekf.AddAbsolute(Absolute(0, z, R)), Verdict::kAccepted);
  const Matrix6d K = P0 * (P0 + R).inverse();
  const Vector6d expected = K * PoseMinus(z, Pose3::Identity());
  const PoseEstimate latest = *ekf.Latest();
  EXPECT_LT((PoseMinus(latest.T_M_C, Pose3::Identity()) - expected).norm(), 1e-12);
  EXPECT_LT((latest.covariance - (P0 - K * P0)).norm(), 1e-12);
}

TEST(FilterFuser, ResetSnapsToTheMeasurementAndOdometryModeIgnoresIt) {
  FilterFuser reset(FilterFuser::Update::kHardReset, FuserOptions());
  FilterFuser odometry(FilterFuser::Update::kNone, FuserOptions());
  const Matrix6d R = 1e-2 * Matrix6d::Identity();
  const Pose3 z(Eigen::Vector3d(0.1, 0.1, 0), Eigen::Quaterniond::Identity());
  for (FilterFuser* fuser : {&reset, &odometry}) {
    fuser->AddAbsolute(Absolute(0, Pose3::Identity(), R));
    fuser->AddOdometry(Step(0, 10, Pose3::Identity(), 1e-4 * Matrix6d::Identity()));
  }
  EXPECT_EQ(reset.AddAbsolute(Absolute(10, z, R)), Verdict::kAccepted);
  EXPECT_EQ(PoseMinus(reset.Latest()->T_M_C, z).norm(), 0.0);
  EXPECT_EQ(reset.Latest()->covariance, R);
  EXPECT_EQ(odometry.AddAbsolute(Absolute(10, z, R)), Verdict::kIgnored);
  EXPECT_EQ(PoseMinus(odometry.Latest()->T_M_C, Pose3::Identity()).norm(), 0.0);
}

// A late absolute pose is applied at its step and the odometry since is replayed.
TEST(FilterFuser, ReplaysOdometryAfterALateMeasurement) {
  FilterFuser reset(FilterFuser::Update::kHardReset, FuserOptions());
  const Matrix6d Q = 1e-6 * Matrix6d::Identity();
  const Pose3 forward(Eigen::Vector3d(0, 0, 0.1), Eigen::Quaterniond::Identity());
  reset.AddAbsolute(Absolute(0, Pose3::Identity(), 1e-4 * Matrix6d::Identity()));
  for (int k = 0; k < 5; ++k) {
    reset.AddOdometry(Step(k * 10, (k + 1) * 10, forward, Q));
  }
  const Pose3 corrected(Eigen::Vector3d(1.0, 0, 0.2), Eigen::Quaterniond::Identity());
  FuserOptions no_gate;
  EXPECT_EQ(reset.AddAbsolute(Absolute(20, corrected, 1e-4 * Matrix6d::Identity())),
            Verdict::kGated);
  FilterFuser ungated(FilterFuser::Update::kHardReset, [] {
    FuserOptions options;
    options.gate_quantile = 1.0;
    return options;
  }());
  ungated.AddAbsolute(Absolute(0, Pose3::Identity(), 1e-4 * Matrix6d::Identity()));
  for (int k = 0; k < 5; ++k) {
    ungated.AddOdometry(Step(k * 10, (k + 1) * 10, forward, Q));
  }
  EXPECT_EQ(ungated.AddAbsolute(Absolute(20, corrected, 1e-4 * Matrix6d::Identity())),
            Verdict::kAccepted);
  // Three steps of 0.1 after t = 20.
  EXPECT_LT((ungated.Latest()->T_M_C.translation() - Eigen::Vector3d(1.0, 0, 0.5)).norm(), 1e-12);
  const auto trajectory = ungated.Trajectory();
  ASSERT_EQ(trajectory.size(), 6u);
  EXPECT_LT((trajectory[2].T_M_C.translation() - corrected.translation()).norm(), 1e-12);
  EXPECT_LT(trajectory[1].T_M_C.translation().norm(), 0.11);  // Before the stamp: unchanged.
}

constexpr int64_t kStepNs = 33'000'000;

// Standing still at the origin with odometry every 33 ms, and absolute poses delivered in the
// given order: a linear-Gaussian problem (no rotation), so the order must not matter at all.
Pose3 RunStandingStill(Fuser& fuser, const std::vector<AbsolutePose>& poses, int steps) {
  fuser.AddAbsolute(Absolute(0, Pose3::Identity(), 0.01 * Matrix6d::Identity()));
  for (int k = 0; k < steps; ++k) {
    fuser.AddOdometry(
        Step(k * kStepNs, (k + 1) * kStepNs, Pose3::Identity(), 1e-4 * Matrix6d::Identity()));
  }
  for (const AbsolutePose& pose : poses) {
    EXPECT_EQ(fuser.AddAbsolute(pose), Verdict::kAccepted);
  }
  return fuser.Latest()->T_M_C;
}

Pose3 Translation(double x, double y) {
  return Pose3(Eigen::Vector3d(x, y, 0), Eigen::Quaterniond::Identity());
}

// The review's reproduction: A = +0.1 m in x at 132 ms, then B = +0.1 m in y at 66 ms. Before the
// fix the replay after B rebuilt the later steps from odometry alone and A vanished (0.000, 0.099).
TEST(FilterFuser, ALatePoseKeepsTheLaterOnesApplied) {
  const AbsolutePose A = Absolute(4 * kStepNs, Translation(0.1, 0), 0.01 * Matrix6d::Identity());
  const AbsolutePose B = Absolute(2 * kStepNs, Translation(0, 0.1), 0.01 * Matrix6d::Identity());
  FilterFuser in_order(FilterFuser::Update::kKalman, FuserOptions());
  FilterFuser late(FilterFuser::Update::kKalman, FuserOptions());
  const Pose3 a = RunStandingStill(in_order, {B, A}, 6);
  const Pose3 b = RunStandingStill(late, {A, B}, 6);
  // Both pulled the state (the bug left x at 0), and the late delivery changes nothing.
  EXPECT_GT(b.translation().x(), 0.03);
  EXPECT_GT(b.translation().y(), 0.03);
  EXPECT_LT((a.translation() - b.translation()).norm(), 1e-9);
  EXPECT_LT((in_order.Latest()->covariance - late.Latest()->covariance).norm(), 1e-9);
}

TEST(FilterFuser, EkfGivesTheSameStateForAnyArrivalOrder) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> step(0, 19);
  std::normal_distribution<double> offset(0.0, 0.05);
  std::vector<AbsolutePose> poses;
  for (int i = 0; i < 8; ++i) {
    // Stamps on steps and between them (applied at the nearest step).
    const int64_t t_ns = step(rng) * kStepNs + (i % 2) * 10'000'000;
    poses.push_back(
        Absolute(t_ns, Translation(offset(rng), offset(rng)), 0.01 * Matrix6d::Identity()));
  }
  std::vector<AbsolutePose> sorted = poses;
  std::stable_sort(
      sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.t_ns < b.t_ns; });
  FilterFuser reference(FilterFuser::Update::kKalman, FuserOptions());
  const Pose3 expected = RunStandingStill(reference, sorted, 20);
  const std::vector<PoseEstimate> expected_trajectory = reference.Trajectory();
  for (int shuffle = 0; shuffle < 5; ++shuffle) {
    std::shuffle(poses.begin(), poses.end(), rng);
    FilterFuser ekf(FilterFuser::Update::kKalman, FuserOptions());
    EXPECT_LT((RunStandingStill(ekf, poses, 20).translation() - expected.translation()).norm(),
              1e-9);
    EXPECT_LT((ekf.Latest()->covariance - reference.Latest()->covariance).norm(), 1e-9);
    EXPECT_EQ(ekf.diagnostics().absolute_accepted, 9);
    const std::vector<PoseEstimate> trajectory = ekf.Trajectory();
    ASSERT_EQ(trajectory.size(), expected_trajectory.size());
    for (std::size_t k = 0; k < trajectory.size(); ++k) {
      EXPECT_LT(
          (trajectory[k].T_M_C.translation() - expected_trajectory[k].T_M_C.translation()).norm(),
          1e-9)
          << k;
    }
  }
}

// The paper's reset: the newest stamp wins, whatever the arrival order.
TEST(FilterFuser, ResetTakesTheNewestStampInAnyArrivalOrder) {
  const AbsolutePose A = Absolute(4 * kStepNs, Translation(0.1, 0), 0.01 * Matrix6d::Identity());
  const AbsolutePose B = Absolute(2 * kStepNs, Translation(0, 0.1), 0.01 * Matrix6d::Identity());
  for (const auto& order : {std::vector<AbsolutePose>{A, B}, std::vector<AbsolutePose>{B, A}}) {
    auto reset = MakeFuser(FusionMode::kReset);
    const Pose3 latest = RunStandingStill(*reset, order, 6);
    EXPECT_LT((latest.translation() - A.T_M_C.translation()).norm(), 1e-12);
    // Two odometry steps of 1e-4 each since A.
    EXPECT_LT((reset->Latest()->covariance - 0.0102 * Matrix6d::Identity()).norm(), 1e-12);
  }
}

// The paper's reset takes what the gated one refuses.
TEST(FilterFuser, ResetIsUngatedAndResetGatedIsNot) {
  const AbsolutePose far = Absolute(kStepNs, Translation(2.0, 0), 1e-4 * Matrix6d::Identity());
  auto reset = MakeFuser(FusionMode::kReset);
  auto gated = MakeFuser(FusionMode::kResetGated);
  for (Fuser* fuser : {reset.get(), gated.get()}) {
    fuser->AddAbsolute(Absolute(0, Pose3::Identity(), 1e-4 * Matrix6d::Identity()));
    fuser->AddOdometry(Step(0, kStepNs, Pose3::Identity(), 1e-6 * Matrix6d::Identity()));
  }
  EXPECT_EQ(reset->AddAbsolute(far), Verdict::kAccepted);
  EXPECT_EQ(gated->AddAbsolute(far), Verdict::kGated);
  EXPECT_EQ(ToString(FusionMode::kResetGated), std::string("reset_gated"));
  EXPECT_EQ(ParseFusionMode("reset_gated"), FusionMode::kResetGated);
}

// Reference for one EKF update: the MAP of one state with prior N(xbar, P) on x [-] xbar and an
// absolute pose z with covariance R on x [-] z, by Gauss-Newton with numeric Jacobians, iterated
// to convergence; its covariance is (J^T W J)^-1 in the tangent at the optimum.
struct GaussNewtonReference {
  Pose3 x;
  Matrix6d covariance;
};

GaussNewtonReference IteratedGaussNewton(const Pose3& xbar,
                                         const Matrix6d& P,
                                         const Pose3& z,
                                         const Matrix6d& R) {
  const Matrix6d W_prior = P.inverse();
  const Matrix6d W_z = R.inverse();
  auto jacobian = [](const Pose3& x, const Pose3& reference) {
    Matrix6d J;
    for (int i = 0; i < 6; ++i) {
      const Vector6d d = 1e-7 * Vector6d::Unit(i);
      J.col(i) =
          (PoseMinus(PosePlus(x, d), reference) - PoseMinus(PosePlus(x, Vector6d(-d)), reference)) /
          2e-7;
    }
    return J;
  };
  Pose3 x = xbar;
  Matrix6d H = Matrix6d::Identity();
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Matrix6d J_prior = jacobian(x, xbar);
    const Matrix6d J_z = jacobian(x, z);
    H = J_prior.transpose() * W_prior * J_prior + J_z.transpose() * W_z * J_z;
    const Vector6d g = J_prior.transpose() * W_prior * PoseMinus(x, xbar) +
                       J_z.transpose() * W_z * PoseMinus(x, z);
    x = PosePlus(x, Vector6d(-H.ldlt().solve(g)));
  }
  return {x, H.inverse()};
}

// Rotation innovations of 0.05-0.2 rad about axes not aligned with an anisotropic, correlated P:
// there J_r^-1 of the innovation and J_r of the correction are far from I. With both Jacobians a
// single EKF update lands within a small fraction of the correction of the iterated optimum.
TEST(FilterFuser, KalmanUpdateWithRotationMatchesIteratedGaussNewton) {
  std::mt19937 rng(23);
  std::normal_distribution<double> n(0.0, 1.0);
  FuserOptions ungated;
  ungated.gate_quantile = 1.0;
  for (int trial = 0; trial < 40; ++trial) {
    const double angle = 0.05 + 0.15 * (trial % 4) / 3.0;
    const Pose3 xbar(Eigen::Vector3d(n(rng), n(rng), n(rng)), testing::RandomRotation(rng));
    const Matrix6d P = testing::RandomCovariance(rng, 0.05, 0.15);
    const Matrix6d R = testing::RandomCovariance(rng, 0.03, 0.08);
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    Vector6d offset;
    offset << 0.05 * Eigen::Vector3d(n(rng), n(rng), n(rng)), angle * axis;
    const Pose3 z = PosePlus(xbar, offset);
    FilterFuser ekf(FilterFuser::Update::kKalman, ungated);
    ekf.AddAbsolute(Absolute(0, xbar, P));
    ASSERT_EQ(ekf.AddAbsolute(Absolute(0, z, R)), Verdict::kAccepted);
    const PoseEstimate update = *ekf.Latest();
    const GaussNewtonReference reference = IteratedGaussNewton(xbar, P, z, R);
    const double correction = PoseMinus(reference.x, xbar).norm();
    const double miss = PoseMinus(update.T_M_C, reference.x).norm();
    EXPECT_LT(miss, 0.02 * correction) << "trial " << trial << ", angle " << angle;
    EXPECT_LT((update.covariance - reference.covariance).norm(), 0.02 * reference.covariance.norm())
        << "trial " << trial << ", angle " << angle;
  }
}

}  // namespace
}  // namespace mbfuse
