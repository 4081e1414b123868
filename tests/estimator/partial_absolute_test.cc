// SPDX-License-Identifier: BSD-3-Clause
// A partial absolute pose (singular information) in the smoother, against the closed form.
#include <gtest/gtest.h>

#include "mbfuse/estimator/fuser.h"
#include "mbfuse/estimator/sliding_window_smoother.h"
#include "mbfuse/estimator/thread_safe_fuser.h"
#include "mbfuse/factors/pose3.h"

namespace mbfuse {
namespace {

// Depth aligned to a corridor along x (walls: normal y, floor and ceiling: normal z), for a camera
// at the origin of the tangent: information of unit point-to-plane residuals, rank 5.
Matrix6d CorridorInformation() {
  Matrix6d W = Matrix6d::Zero();
  for (double x = -2.0; x <= 2.0; x += 0.5) {
    for (const Eigen::Vector3d n : {Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()}) {
      for (const double a : {-1.0, 1.0}) {
        const Eigen::Vector3d p_C(x, a * 0.8, -a * 0.6);
        Eigen::Matrix<double, 1, 6> J;
        J << n.transpose(), -(n.transpose() * Hat<double>(p_C));
        W += 2.5e3 * J.transpose() * J;
      }
    }
  }
  return W;
}

// One state with a known Gaussian prior P and a partial fix e away: the smoother's update is the
// closed-form (P^-1 + W)^-1 W e, gated with 5 degrees of freedom, and the position along the
// corridor does not move at all when the prior does not couple it to the rest.
TEST(PartialAbsolutePoseTest, OneStateUpdateIsTheClosedForm) {
  const Matrix6d W = CorridorInformation();
  Matrix6d P = Matrix6d::Zero();
  P.diagonal() << 0.04, 0.01, 0.01, 1e-3, 1e-3, 2e-3;
  P(1, 5) = P(5, 1) = 0.5 * std::sqrt(P(1, 1) * P(5, 5));  // Across-corridor with yaw.
  const Pose3 prior(Eigen::Vector3d(3.0, 1.0, 1.5), Eigen::Quaterniond::Identity());
  Vector6d offset;
  offset << 0.5, 0.03, -0.02, 0.01, -0.005, 0.02;  // 0.5 m along x: must be ignored.
  SlidingWindowSmoother smoother{FuserOptions(), SmootherOptions()};
  smoother.SetPose(0, prior, P);
  PartialAbsolutePose fix;
  fix.t_ns = 0;
  fix.T_M_C = PosePlus(prior, offset);
  fix.information = W;
  ASSERT_EQ(smoother.AddPartialAbsolute(fix), Verdict::kAccepted);
  EXPECT_EQ(smoother.diagnostics().last_gate_dof, 5);
  EXPECT_EQ(smoother.diagnostics().partial_accepted, 1);
  const Vector6d closed_form = (P.inverse() + W).ldlt().solve(W * offset);
  const Vector6d moved = PoseMinus(smoother.Latest()->T_M_C, prior);
  EXPECT_LT((moved - closed_form).norm(), 2e-3 * closed_form.norm()) << moved.transpose() << "\n"
                                                                     << closed_form.transpose();
  EXPECT_NEAR(moved[0], 0.0, 1e-6);  // Nothing invented along the corridor.
  // The posterior covariance: along x it stays P's, the rest shrinks as (P^-1 + W)^-1.
  const Matrix6d posterior = *smoother.Covariance(0);
  EXPECT_NEAR(posterior(0, 0), P(0, 0), 1e-6);
  EXPECT_LT((posterior - (P.inverse() + W).inverse()).norm(), 1e-3 * P.norm());
}

TEST(PartialAbsolutePoseTest, AFixBeyondItsRankGateIsGatedAndBadInformationRefused) {
  SlidingWindowSmoother smoother{FuserOptions(), SmootherOptions()};
  const Pose3 prior(Eigen::Vector3d(3.0, 1.0, 1.5), Eigen::Quaterniond::Identity());
  smoother.SetPose(0, prior, 1e-4 * Matrix6d::Identity());
  PartialAbsolutePose fix;
  fix.t_ns = 0;
  fix.information = CorridorInformation();
  // 0.5 m across a corridor whose prior says 1 cm: gated.
  fix.T_M_C = Pose3(prior.translation() + Eigen::Vector3d(0, 0.5, 0), prior.rotation());
  EXPECT_EQ(smoother.AddPartialAbsolute(fix), Verdict::kGated);
  // 5 m along it: unobserved, so it passes and changes nothing.
  fix.T_M_C = Pose3(prior.translation() + Eigen::Vector3d(5, 0, 0), prior.rotation());
  EXPECT_EQ(smoother.AddPartialAbsolute(fix), Verdict::kAccepted);
  EXPECT_LT((smoother.Latest()->T_M_C.translation() - prior.translation()).norm(), 1e-6);
  fix.t_ns = 5;
  EXPECT_EQ(smoother.AddPartialAbsolute(fix), Verdict::kTooOld);  // No state at that stamp.
  fix.t_ns = 0;
  fix.information(0, 1) += 1.0;
  EXPECT_THROW(smoother.AddPartialAbsolute(fix), std::invalid_argument);
  fix.information = Matrix6d::Zero();
  EXPECT_EQ(smoother.AddPartialAbsolute(fix), Verdict::kIgnored);
  // Filters do not take it.
  auto ekf = MakeFuser(FusionMode::kEkf);
  ekf->SetPose(0, prior, 1e-4 * Matrix6d::Identity());
  fix.information = CorridorInformation();
  EXPECT_EQ(ekf->AddPartialAbsolute(fix), Verdict::kIgnored);
}

// The README recommends the thread-safe wrapper for several sensor callbacks: it must pass a
// partial fix on, not answer with the base class's "ignored".
TEST(PartialAbsolutePoseTest, TheThreadSafeWrapperPassesItOn) {
  const Pose3 prior(Eigen::Vector3d(3.0, 1.0, 1.5), Eigen::Quaterniond::Identity());
  ThreadSafeFuser wrapped(
      std::make_unique<SlidingWindowSmoother>(FuserOptions(), SmootherOptions()));
  SlidingWindowSmoother plain{FuserOptions(), SmootherOptions()};
  PartialAbsolutePose fix;
  fix.t_ns = 0;
  fix.information = CorridorInformation();
  fix.T_M_C = Pose3(prior.translation() + Eigen::Vector3d(0, 0.01, 0), prior.rotation());
  for (Fuser* fuser : {static_cast<Fuser*>(&wrapped), static_cast<Fuser*>(&plain)}) {
    fuser->SetPose(0, prior, 1e-4 * Matrix6d::Identity());
    EXPECT_EQ(fuser->AddPartialAbsolute(fix), Verdict::kAccepted);
  }
  EXPECT_EQ(wrapped.Latest()->T_M_C.translation(), plain.Latest()->T_M_C.translation());
  EXPECT_EQ(wrapped.diagnostics().partial_accepted, 1);
}

// Frames held by depth fixes alone are fused estimates, not dead reckoning: an accepted partial
// fix counts as an accepted absolute measurement for the estimate's status.
TEST(PartialAbsolutePoseTest, AcceptedFixesKeepTheEstimateFused) {
  FuserOptions options;
  options.fused_timeout_s = 1.0;
  SlidingWindowSmoother smoother{options, SmootherOptions()};
  const Pose3 start(Eigen::Vector3d(3.0, 1.0, 1.5), Eigen::Quaterniond::Identity());
  smoother.SetPose(0, start, 1e-4 * Matrix6d::Identity());
  constexpr int64_t kStepNs = 33'333'333;
  Pose3 at = start;
  for (int k = 1; k <= 90; ++k) {  // 3 s, three times the timeout.
    RelativePose step;
    step.t_from_ns = (k - 1) * kStepNs;
    step.t_to_ns = k * kStepNs;
    step.T_from_to = Pose3(Eigen::Vector3d(0.01, 0, 0), Eigen::Quaterniond::Identity());
    step.covariance = 1e-6 * Matrix6d::Identity();
    smoother.AddOdometry(step);
    at = at * step.T_from_to;
    PartialAbsolutePose fix;
    fix.t_ns = step.t_to_ns;
    fix.T_M_C = at;
    fix.information = CorridorInformation();
    ASSERT_EQ(smoother.AddPartialAbsolute(fix), Verdict::kAccepted) << k;
  }
  EXPECT_EQ(smoother.Latest()->status, EstimateStatus::kFused);
}

}  // namespace
}  // namespace mbfuse
