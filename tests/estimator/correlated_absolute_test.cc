// SPDX-License-Identifier: BSD-3-Clause
// Absolute poses whose errors are correlated in time (FuserOptions::absolute_correlation_time_s):
// a still camera seen by a tracker whose errors follow a Gauss-Markov process. Monte Carlo NEES
// of the last estimate: consistent when the fuser models the correlation, far over-confident when
// it takes the poses as independent.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "mbfuse/estimator/fuser.h"
#include "mbfuse/evaluation/trajectory_metrics.h"
#include "testing/random_poses.h"

namespace mbfuse {
namespace {

constexpr int64_t kFrameNs = 33'333'333;
constexpr double kCorrelationTimeS = 0.19;  // rho = 0.84 between frames, as the tracker's.

struct StillCameraResult {
  double nees = 0.0;   // Mean over the trials, of the last estimate.
  double gated = 0.0;  // Share of the poses the fuser's gate refused.
};

// `frames` correlated poses of a still camera, over `trials`.
StillCameraResult StillCamera(FusionMode mode, double modelled_time_s, int frames, int trials) {
  FuserOptions options;
  options.absolute_correlation_time_s = modelled_time_s;
  const double rho = std::exp(-kFrameNs * 1e-9 / kCorrelationTimeS);
  Vector6d sigma;
  sigma << 0.005, 0.004, 0.006, 0.003, 0.002, 0.004;
  const Matrix6d covariance = sigma.cwiseAbs2().asDiagonal();
  std::mt19937 rng(77);
  std::normal_distribution<double> unit;
  const Pose3 truth(
      Eigen::Vector3d(1.0, -2.0, 1.5),
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, 1, 0.2).normalized())));
  StillCameraResult result;
  int gated = 0;
  for (int trial = 0; trial < trials; ++trial) {
    auto fuser = MakeFuser(mode, options);
    int64_t t = 1'000'000'000;
    fuser->SetPose(t, truth, Matrix6d::Identity());  // Knows next to nothing: 1 m, 1 rad.
    Vector6d error = Vector6d::Zero();
    for (int k = 0; k < frames; ++k) {
      fuser->AddOdometry({t, t + kFrameNs, Pose3::Identity(), 1e-10 * Matrix6d::Identity()});
      t += kFrameNs;
      error = testing::NextGaussMarkovError(error, sigma, rho, k == 0, rng, unit);
      gated += fuser->AddAbsolute({t, PosePlus(truth, error), covariance}) == Verdict::kGated;
    }
    const PoseEstimate last = *fuser->Latest();
    result.nees += Nees(truth, last.T_M_C, last.covariance) / trials;
  }
  result.gated = static_cast<double>(gated) / (frames * trials);
  return result;
}

constexpr int kFrames = 40;  // 1.3 s, about 5 independent poses' worth.
constexpr int kTrials = 80;

// chi2(6): mean 6, and over 80 trials a standard error of 0.39. The smoother fuses each pose with
// what the last one's error does not explain; the ekf takes each as independent with (1 + rho) /
// (1 - rho) times the variance: right for a long run, cautious for the first few poses.
struct ModeBand {
  FusionMode mode;
  double lowest_nees;
};

class CorrelatedModes : public ::testing::TestWithParam<ModeBand> {};

TEST_P(CorrelatedModes, TheEstimateIsConsistentWithCorrelatedPoses) {
  const FusionMode mode = GetParam().mode;
  const StillCameraResult modelled = StillCamera(mode, kCorrelationTimeS, kFrames, kTrials);
  EXPECT_GT(modelled.nees, GetParam().lowest_nees);
  EXPECT_LT(modelled.nees, 7.2);
  EXPECT_LT(modelled.gated, 0.01);
  // Taken as independent, 40 poses correlated at 0.84 count as 40 instead of about 5.
  const StillCameraResult independent = StillCamera(mode, 0.0, kFrames, kTrials);
  EXPECT_GT(independent.nees, 25.0);
  std::printf(
      "%s NEES, 40 poses correlated at 0.84: %.2f modelled (%.1f %% gated), %.2f independent "
      "(%.1f %% gated)\n",
      ToString(mode),
      modelled.nees,
      100 * modelled.gated,
      independent.nees,
      100 * independent.gated);
}

INSTANTIATE_TEST_SUITE_P(Modes,
                         CorrelatedModes,
                         ::testing::Values(ModeBand{FusionMode::kSmoothing, 4.8},
                                           ModeBand{FusionMode::kEkf, 3.5}),
                         [](const auto& test) { return std::string(ToString(test.param.mode)); });

// Depth fixes of a still camera in a corridor along x (rank 5: nothing along x), their errors a
// Gauss-Markov process in the observed directions: the 5-DoF NEES of the last estimate (over
// what the fixes observe; along x the estimate keeps its prior and its error is nil), with the
// smoother modelling the correlation or taking the fixes as independent.
double StillCameraInACorridor(double modelled_time_s, int frames, int trials) {
  FuserOptions options;
  options.partial_correlation_time_s = modelled_time_s;
  const double rho = std::exp(-kFrameNs * 1e-9 / 1.0);  // 0.97 between frames, for 1 s.
  Vector6d sigma;
  sigma << 0.0, 0.004, 0.003, 0.002, 0.003, 0.002;  // Nothing along x.
  Vector6d information = Vector6d::Zero();
  for (int i = 1; i < 6; ++i) information[i] = 1.0 / (sigma[i] * sigma[i]);
  std::mt19937 rng(78);
  std::normal_distribution<double> unit;
  const Pose3 truth(Eigen::Vector3d(4.0, 1.2, 1.5), Eigen::Quaterniond::Identity());
  double nees = 0.0;
  for (int trial = 0; trial < trials; ++trial) {
    auto fuser = MakeFuser(FusionMode::kSmoothing, options);
    int64_t t = 1'000'000'000;
    fuser->SetPose(t, truth, Matrix6d::Identity());
    Vector6d error = Vector6d::Zero();
    for (int k = 0; k < frames; ++k) {
      fuser->AddOdometry({t, t + kFrameNs, Pose3::Identity(), 1e-10 * Matrix6d::Identity()});
      t += kFrameNs;
      error = testing::NextGaussMarkovError(error, sigma, rho, k == 0, rng, unit);
      PartialAbsolutePose fix;
      fix.t_ns = t;
      fix.T_M_C = PosePlus(truth, error);
      fix.information = information.asDiagonal();
      fuser->AddPartialAbsolute(fix);
    }
    const PoseEstimate last = *fuser->Latest();
    const Vector6d e = PoseMinus(last.T_M_C, truth);
    const Eigen::Matrix<double, 5, 1> observed = e.tail<5>();
    nees += observed.dot(last.covariance.bottomRightCorner<5, 5>().ldlt().solve(observed)) / trials;
  }
  return nees;
}

// chi2(5): mean 5, and over 80 trials a standard error of 0.35. Taken as independent, 40 fixes
// correlated at 0.97 count as 40 instead of about 1.6.
TEST(CorrelatedAbsoluteTest, TheEstimateIsConsistentWithCorrelatedDepthFixes) {
  const double modelled = StillCameraInACorridor(1.0, kFrames, kTrials);
  EXPECT_GT(modelled, 4.0);
  EXPECT_LT(modelled, 6.2);
  const double independent = StillCameraInACorridor(0.0, kFrames, kTrials);
  EXPECT_GT(independent, 25.0);
  std::printf(
      "smoothing NEES (5 DoF), 40 corridor fixes correlated at 0.97: %.2f modelled, %.2f "
      "independent\n",
      modelled,
      independent);
}

TEST(CorrelatedAbsoluteTest, ANegativeOrInfiniteCorrelationTimeIsRefused) {
  FuserOptions options;
  for (const double bad : {-0.1, std::numeric_limits<double>::infinity(), std::nan("")}) {
    options.absolute_correlation_time_s = bad;
    EXPECT_THROW(MakeFuser(FusionMode::kSmoothing, options), std::invalid_argument) << bad;
    options.absolute_correlation_time_s = 0.0;
    options.partial_correlation_time_s = bad;
    EXPECT_THROW(MakeFuser(FusionMode::kSmoothing, options), std::invalid_argument) << bad;
    options.partial_correlation_time_s = 0.0;
  }
}

}  // namespace
}  // namespace mbfuse
