// SPDX-License-Identifier: BSD-3-Clause
// report.json's "consistency": the online estimate's NEES split by what held each frame.
#include "mbfuse/runner/consistency.h"

#include <random>

#include <gtest/gtest.h>

#include "testing/random_poses.h"

namespace mbfuse {
namespace {

StampedPose At(int64_t t_ns, const Vector6d& offset, double sigma) {
  StampedPose pose{t_ns, PosePlus(Pose3::Identity(), offset), Matrix6d::Identity() * sigma * sigma};
  return pose;
}

TEST(ConsistencyTest, ClassesGetTheirOwnNeesAndConfidentlyWrongFrames) {
  std::vector<StampedPose> truth;
  std::vector<HeldEstimate> online;
  std::mt19937 rng(3);
  std::normal_distribution<double> unit;
  constexpr int kFrames = 4000;
  for (int i = 0; i < kFrames; ++i) {
    const int64_t t = 1'000'000'000 + i * 33'000'000LL;
    truth.push_back({t, Pose3::Identity(), Matrix6d::Zero()});
    Vector6d draw;
    for (int k = 0; k < 6; ++k) draw[k] = unit(rng);
    // Even frames: errors drawn from their own covariance (NEES ~ chi2(6)). Odd frames: 20 cm
    // errors claiming 1 cm (NEES 400, each one confidently wrong).
    if (i % 2 == 0)
      online.push_back({At(t, 0.01 * draw, 0.01), "tracker"});
    else
      online.push_back({At(t, 0.2 * Vector6d::Unit(i % 3), 0.01), "depth_rank5"});
  }
  online.push_back({At(7, Vector6d::Zero(), 0.01), "tracker"});  // No truth at its stamp.
  const nlohmann::json report = ConsistencyReport(online, truth, 1'000'000);
  const nlohmann::json& tracker = report["by_held_by"]["tracker"];
  EXPECT_EQ(tracker["frames"], kFrames / 2);
  EXPECT_NEAR(tracker["nees_mean"].get<double>(), 6.0, 0.25);
  EXPECT_NEAR(tracker["nees_median"].get<double>(), 5.35, 0.3);  // chi2(6)'s median.
  EXPECT_EQ(tracker["confidently_wrong_frames"], 0);
  const nlohmann::json& depth = report["by_held_by"]["depth_rank5"];
  EXPECT_EQ(depth["frames"], kFrames / 2);
  EXPECT_NEAR(depth["nees_mean"].get<double>(), 400.0, 1e-6);
  EXPECT_EQ(depth["confidently_wrong_frames"], kFrames / 2);
  EXPECT_EQ(report["all"]["frames"], kFrames);
  EXPECT_EQ(report["all"]["confidently_wrong_frames"], kFrames / 2);
}

TEST(ConsistencyTest, ACovarianceThatIsNotPositiveDefiniteIsNeverTrustedNorAveraged) {
  const std::vector<StampedPose> truth = {{100, Pose3::Identity(), Matrix6d::Zero()}};
  Vector6d off = Vector6d::Zero();
  off[0] = 0.5;
  StampedPose broken = At(100, off, 0.01);
  broken.covariance(2, 2) = -1.0;
  const nlohmann::json report = ConsistencyReport({{broken, "odometry"}}, truth, 10);
  EXPECT_EQ(report["all"]["frames"], 1);
  EXPECT_EQ(report["all"]["confidently_wrong_frames"], 1);
  EXPECT_FALSE(report["all"].contains("nees_mean"));
}

// Tracker errors drawn as AR(1), e_k = rho e_{k-1} + w_k with the stationary covariance the
// tracker claims: the NEES is chi2(6)'s and the lag-1 correlation rho; a frame without a pose
// between two is no consecutive pair.
nlohmann::json TrackerErrors(double rho, int frames, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit;
  const double sigma = 0.004;
  std::vector<StampedPose> truth;
  std::vector<TrackedPose> tracked;
  Vector6d e = Vector6d::Zero();
  for (int i = 0; i < frames; ++i) {
    e = testing::NextGaussMarkovError(e, Vector6d::Constant(sigma), rho, i == 0, rng, unit);
    const int64_t t = 1'000'000 + i * 33'000'000LL;
    truth.push_back({t, Pose3::Identity(), Matrix6d::Zero()});
    if (i % 50 != 49)  // Every 50th frame the tracker has nothing.
      tracked.push_back({i, At(t, e, sigma)});
  }
  return TrackerErrorReport(tracked, truth, 1'000'000);
}

TEST(ConsistencyTest, TheTrackersLagOneCorrelationIsMeasuredOverConsecutiveFrames) {
  const nlohmann::json correlated = TrackerErrors(0.8, 6000, 5);
  EXPECT_NEAR(correlated["lag1_correlation"].get<double>(), 0.8, 0.03);
  // AR(1): rho^lag at every lag.
  EXPECT_NEAR(correlated["correlation_by_lag"]["5"].get<double>(), std::pow(0.8, 5), 0.05);
  EXPECT_NEAR(correlated["correlation_by_lag"]["10"].get<double>(), std::pow(0.8, 10), 0.05);
  EXPECT_NEAR(correlated["nees_mean"].get<double>(), 6.0, 0.5);
  EXPECT_EQ(correlated["frames"], 6000 - 120);
  EXPECT_EQ(correlated["consecutive_pairs"], 6000 - 120 - 120);  // After each gap, one less.
  const nlohmann::json independent = TrackerErrors(0.0, 6000, 6);
  EXPECT_NEAR(independent["lag1_correlation"].get<double>(), 0.0, 0.03);
  for (const auto& mean : independent["whitened_mean"]) EXPECT_NEAR(mean.get<double>(), 0.0, 0.05);
}

// Depth fixes of a corridor along x (rank 5: nothing along x), with AR(1) errors of the
// covariance they claim in the directions they observe, and every third run of 100 frames a
// corner's (rank 6). The pairs of different ranks are no pair.
nlohmann::json DepthFixErrors(double rho, int frames, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> unit;
  const double sigma = 0.003;
  std::vector<StampedPose> truth;
  std::vector<DepthFix> fixes;
  Vector6d e = Vector6d::Zero();
  for (int i = 0; i < frames; ++i) {
    e = testing::NextGaussMarkovError(e, Vector6d::Constant(sigma), rho, i == 0, rng, unit);
    const bool corner = (i / 100) % 3 == 2;
    Vector6d information = Vector6d::Constant(1.0 / (sigma * sigma));
    Vector6d error = e;
    if (!corner) {
      information[0] = 0.0;
      error[0] = 0.0;  // Along the corridor the fix is the prediction: here the truth.
    }
    const int64_t t = 1'000'000 + i * 33'000'000LL;
    truth.push_back({t, Pose3::Identity(), Matrix6d::Zero()});
    // PoseMinus(truth, fix) = error: the fix is the truth moved by -error.
    fixes.push_back({i,
                     t,
                     PosePlus(Pose3::Identity(), Vector6d(-error)),
                     Matrix6d(information.asDiagonal()),
                     corner ? 6 : 5});
  }
  return DepthFixErrorReport(fixes, truth, 1'000'000);
}

TEST(ConsistencyTest, DepthFixesAreCalibratedOverTheirRankAndCorrelatedOverConsecutiveFrames) {
  const int frames = 6000;
  const nlohmann::json correlated = DepthFixErrors(0.9, frames, 7);
  EXPECT_EQ(correlated["fixes"], frames);
  EXPECT_EQ(correlated["by_rank"]["5"], 4000);
  EXPECT_EQ(correlated["by_rank"]["6"], 2000);
  EXPECT_NEAR(correlated["nees_per_rank_mean"].get<double>(), 1.0, 0.1);
  // chi2(5) / 5 and chi2(6) / 6 have medians of 0.87 and 0.89.
  EXPECT_NEAR(correlated["nees_per_rank_median"].get<double>(), 0.88, 0.06);
  EXPECT_NEAR(correlated["outside_999_frames"].get<double>(), 6.0, 8.0);
  EXPECT_NEAR(correlated["correlation_by_lag"]["1"].get<double>(), 0.9, 0.03);
  EXPECT_NEAR(correlated["correlation_by_lag"]["10"].get<double>(), std::pow(0.9, 10), 0.08);
  // Ranks 5, 5, 6 in each three runs of 100 frames: 39 changes of rank, no pair across them.
  EXPECT_EQ(correlated["consecutive_pairs"], frames - 1 - 39);
  const nlohmann::json independent = DepthFixErrors(0.0, frames, 8);
  EXPECT_NEAR(independent["correlation_by_lag"]["1"].get<double>(), 0.0, 0.04);
  // Fixes 10 times as far off as they claim: NEES / rank 100, each outside its ellipsoid.
  std::vector<DepthFix> wrong = {{0,
                                  1'000'000,
                                  PosePlus(Pose3::Identity(), Vector6d::Constant(0.03)),
                                  Matrix6d::Identity() / (0.003 * 0.003),
                                  6}};
  const nlohmann::json off =
      DepthFixErrorReport(wrong, {{1'000'000, Pose3::Identity(), Matrix6d::Zero()}}, 1'000'000);
  EXPECT_GT(off["nees_per_rank_mean"].get<double>(), 90.0);
  EXPECT_EQ(off["outside_999_frames"], 1);
}

TEST(ConsistencyTest, NoTruthGivesNoSection) {
  EXPECT_TRUE(ConsistencyReport({{At(1, Vector6d::Zero(), 0.1), "tracker"}}, {}, 10).empty());
  EXPECT_TRUE(
      DepthFixErrorReport({{0, 1, Pose3::Identity(), Matrix6d::Identity(), 6}}, {}, 10).empty());
}

}  // namespace
}  // namespace mbfuse
