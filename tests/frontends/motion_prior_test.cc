// SPDX-License-Identifier: BSD-3-Clause
// The motion prior that carries the estimate through gaps in odometry: its velocity, and the
// consistency of its covariance (Monte Carlo NEES through the smoother).
#include "mbfuse/pipeline/motion_prior.h"

#include <random>

#include <gtest/gtest.h>

#include "mbfuse/estimator/fuser.h"

namespace mbfuse {
namespace {

constexpr int64_t kFrameNs = 33'333'333;

PoseEstimate At(int64_t t_ns, const Pose3& T) {
  PoseEstimate e;
  e.t_ns = t_ns;
  e.T_M_C = T;
  return e;
}

// The camera-frame velocity of a camera walking forward (z) at 1.5 m/s, turning at 0.4 rad/s.
TEST(MotionPriorTest, TheVelocityIsTheMotionBeforeTheGapInTheCameraFrame) {
  MotionPrior prior;
  EXPECT_EQ(prior.Velocity(), Vector6d::Zero());  // Nothing seen yet: a camera at rest.
  Vector6d truth;
  truth << 0.0, 0.0, 1.5, 0.0, 0.0, 0.0;
  Pose3 T(Eigen::Vector3d(1, 2, 1.4), Eigen::Quaterniond::Identity());
  for (int k = 0; k < 30; ++k) {
    prior.Observe(At(k * kFrameNs, T));
    T = T * PosePlus(Pose3::Identity(), Vector6d(truth * kFrameNs * 1e-9));
  }
  EXPECT_LT((prior.Velocity() - truth).norm(), 1e-9);
  // Turning only: the rate is exact.
  prior.Reset();
  truth << 0.0, 0.0, 0.0, 0.0, 0.4, 0.0;
  for (int k = 0; k < 30; ++k) {
    prior.Observe(At(k * kFrameNs, T));
    T = T * PosePlus(Pose3::Identity(), Vector6d(truth * kFrameNs * 1e-9));
  }
  EXPECT_LT((prior.Velocity() - truth).norm(), 1e-9);
  EXPECT_THROW(prior.Step(At(5, T), 5), std::invalid_argument);
  EXPECT_THROW(MotionPrior(MotionPriorOptions{0.0, 1.0, 0.5}), std::invalid_argument);
}

// The velocity held is off by a draw from the prior's own sigmas, and the camera goes on at its
// true velocity for a gap of 2 s (60 steps): the smoother's covariance at the end of the gap must
// cover the error, over 400 trials. A random-walk covariance (the same one-step variance on every
// step) would be 60 times too small in variance and fail by far.
// With `fix_at_step` >= 0 the truth is fused there (a 1 mm tracker pose inside the gap), and with
// `restart` the prior restarts its growth after it, as the pipeline does.
struct GapFix {
  int at_step = -1;
  bool restart = true;
};

double GapNees(
    double sigma_rad_per_s, int trials, uint32_t seed, bool position_only, GapFix fix = {}) {
  MotionPriorOptions options;
  options.sigma_m_per_s = 0.3;
  options.sigma_rad_per_s = sigma_rad_per_s;
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  double sum = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    Vector6d truth;
    truth << 0.1, -0.05, 1.2, 0.05, 0.2, 0.0;
    Vector6d held = truth;
    for (int i = 0; i < 3; ++i) held[i] += options.sigma_m_per_s * unit(rng);
    for (int i = 3; i < 6; ++i) held[i] += options.sigma_rad_per_s * unit(rng);
    // Observed frames moving at the held velocity (what the estimate said before the gap).
    MotionPrior prior(options);
    Pose3 observed(Eigen::Vector3d(1, 2, 1.4), Eigen::Quaterniond::Identity());
    int64_t t = 0;
    for (int k = 0; k < 16; ++k, t += kFrameNs) {
      prior.Observe(At(t, observed));
      if (k < 15)
        observed = observed * PosePlus(Pose3::Identity(), Vector6d(held * kFrameNs * 1e-9));
    }
    t -= kFrameNs;
    auto fuser = MakeFuser(FusionMode::kSmoothing);
    fuser->SetPose(t, observed, 1e-10 * Matrix6d::Identity());
    Pose3 camera = observed;
    for (int k = 0; k < 60; ++k) {
      fuser->AddOdometry(prior.Step(*fuser->Latest(), t + kFrameNs));
      t += kFrameNs;
      camera = camera * PosePlus(Pose3::Identity(), Vector6d(truth * kFrameNs * 1e-9));
      if (k == fix.at_step) {
        AbsolutePose pose{t, camera, 1e-6 * Matrix6d::Identity()};
        EXPECT_EQ(fuser->AddAbsolute(pose), Verdict::kAccepted);
        if (fix.restart)
          prior.RestartGap();
      }
    }
    const PoseEstimate end = *fuser->Latest();
    const Vector6d e = PoseMinus(end.T_M_C, camera);
    if (position_only) {
      const Eigen::Vector3d p = e.head<3>();
      sum += p.dot(end.covariance.topLeftCorner<3, 3>().ldlt().solve(p));
    } else {
      sum += e.dot(end.covariance.ldlt().solve(e));
    }
  }
  return sum / trials;
}

TEST(MotionPriorTest, ItsCovarianceCoversAWrongVelocityThroughAGap) {
  // Translation errors alone (the rotation held exactly): the position's NEES is chi2(3), mean 3
  // (standard error of the mean 0.12).
  const double translation_only = GapNees(1e-6, 400, 11, true);
  EXPECT_GT(translation_only, 2.5);
  EXPECT_LT(translation_only, 3.5);
  // With the turn rate off too, its error also turns the translation: chi2(6), mean 6 if the
  // smoother's first-order propagation of the independent steps covers that coupling (measured
  // 5.9; standard error 0.17).
  const double with_rotation = GapNees(0.3, 400, 12, false);
  EXPECT_GT(with_rotation, 5.0);
  EXPECT_LT(with_rotation, 7.0);
  std::printf(
      "motion prior NEES over a 2 s gap: %.2f (velocity error only), %.2f (and turn rate)\n",
      translation_only,
      with_rotation);
}

// A tracker pose 1 s into a 2 s gap corrects what the held velocity did before it; the second
// second's error is again one second of the wrong velocity. The growth restarted there gives the
// position's NEES its chi2(3) mean; carried on, the steps after the fix would hold 60^2 - 30^2 =
// 3 times the variance of 30 steps (mean 1: a gate that wide lets a wrong fix in).
TEST(MotionPriorTest, AFixInsideTheGapRestartsItsGrowth) {
  const double restarted = GapNees(1e-6, 400, 13, true, {29, true});
  EXPECT_GT(restarted, 2.5);
  EXPECT_LT(restarted, 3.5);
  const double carried_on = GapNees(1e-6, 400, 13, true, {29, false});
  EXPECT_LT(carried_on, 1.5);
  std::printf("position NEES 1 s after a fix in a gap: %.2f restarted, %.2f carried on\n",
              restarted,
              carried_on);
}

}  // namespace
}  // namespace mbfuse
