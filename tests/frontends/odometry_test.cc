// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "mbfuse/evaluation/trajectory_metrics.h"
#include "mbfuse/odometry/rgbd_odometry.h"
#include "mbfuse/sim/renderer.h"
#include "mbfuse/sim/scenario.h"
#include "testing/rendered_scene.h"

namespace mbfuse {
namespace {

class OdometryTest : public ::testing::Test {
 protected:
  RgbdFrame Frame(const Pose3& T_M_C, int64_t t_ns) const { return scene_.Frame(T_M_C, t_ns); }

  testing::RenderedScene scene_;
};

double TranslationError(const Pose3& a, const Pose3& b) {
  return (a.translation() - b.translation()).norm();
}
double RotationErrorDeg(const Pose3& a, const Pose3& b) {
  return a.rotation().angularDistance(b.rotation()) * 180.0 / M_PI;
}

TEST_F(OdometryTest, RecoversAKnownMotionWithAnHonestCovariance) {
  for (const char* features : {"orb", "sift"}) {
    SCOPED_TRACE(features);
    OdometryOptions options;
    options.features = features;
    auto odometry = MakeFeatureOdometry(KinectCamera(), options);
    const Pose3 a(Eigen::Vector3d(8.0, 1.5, 1.4), LookRotation(-40.0, -5.0));
    const Pose3 b(Eigen::Vector3d(8.03, 1.49, 1.41), LookRotation(-38.5, -5.3));
    EXPECT_FALSE(odometry->Process(Frame(a, 0)).odometry);  // First frame.
    const OdometryResult result = odometry->Process(Frame(b, 33'000'000));
    ASSERT_TRUE(result.odometry) << result.failure;
    const Pose3 truth = a.Inverse() * b;
    EXPECT_EQ(result.odometry->t_from_ns, 0);
    EXPECT_EQ(result.odometry->t_to_ns, 33'000'000);
    EXPECT_LT(TranslationError(result.odometry->T_from_to, truth), 0.005);
    EXPECT_LT(RotationErrorDeg(result.odometry->T_from_to, truth), 0.2);
    EXPECT_GT(result.inliers, 100);
    EXPECT_GT(result.odometry->covariance.diagonal().minCoeff(), 0.0);
  }
}

TEST_F(OdometryTest, BlankWallAndEmptyFramesGiveNoMeasurementAndAReason) {
  auto odometry = MakeFeatureOdometry(KinectCamera());
  const Pose3 a(Eigen::Vector3d(1.2, 5.0, 1.4), LookRotation(180.0, 0.0));  // The plain west wall.
  const Pose3 b(Eigen::Vector3d(1.2, 5.05, 1.4), LookRotation(180.0, 0.0));
  odometry->Process(Frame(a, 0));
  const OdometryResult blank = odometry->Process(Frame(b, 33'000'000));
  EXPECT_FALSE(blank.odometry);
  EXPECT_NE(blank.failure.find("too few"), std::string::npos) << blank.failure;

  RgbdFrame black = Frame(b, 66'000'000);
  black.bgr.setTo(cv::Scalar(0, 0, 0));
  EXPECT_FALSE(odometry->Process(black).odometry);
  const OdometryResult stale = odometry->Process(Frame(b, 0));  // Older than the reference.
  EXPECT_FALSE(stale.odometry);
  EXPECT_NE(stale.failure.find("not after"), std::string::npos);
  RgbdFrame small;
  small.bgr = cv::Mat::zeros(240, 320, CV_8UC3);
  small.depth_m = cv::Mat::zeros(240, 320, CV_32FC1);
  const OdometryResult wrong = odometry->Process(small);
  EXPECT_FALSE(wrong.odometry);
  EXPECT_NE(wrong.failure.find("size"), std::string::npos);
  OdometryOptions bad;
  bad.features = "surf";
  EXPECT_THROW(MakeFeatureOdometry(KinectCamera(), bad), std::invalid_argument);
}

TEST_F(OdometryTest, ChainsPastAFailedFrameAndClosesSmallLoopsAgainstKeyframes) {
  OdometryOptions options;
  options.loop_every_n_frames = 3;
  auto odometry = MakeFeatureOdometry(KinectCamera(), options);
  const Scenario hallway = MakeScenario("hallway", scene_.building());
  int closures = 0;
  int64_t last_to = -1;
  for (int i = 0; i < 40; ++i) {
    const int64_t t_ns = 1'000'000'000 + int64_t{66'000'000} * i;  // 15 Hz from t = 1 s.
    RgbdFrame frame = Frame(ScenarioPose(hallway, t_ns * 1e-9, 1), t_ns);
    if (i == 20)
      frame.depth_m.setTo(0.0f);  // A frame without depth.
    const OdometryResult result = odometry->Process(frame);
    if (i == 20) {
      EXPECT_FALSE(result.odometry);
      continue;
    }
    if (i == 0)
      continue;
    ASSERT_TRUE(result.odometry) << i << ": " << result.failure;
    EXPECT_EQ(result.odometry->t_from_ns,
              last_to < 0 ? 1'000'000'000 : last_to);  // Chains past frame 20.
    last_to = result.odometry->t_to_ns;
    {
      const Pose3 truth = ScenarioPose(hallway, result.odometry->t_from_ns * 1e-9, 1).Inverse() *
                          ScenarioPose(hallway, result.odometry->t_to_ns * 1e-9, 1);
      EXPECT_LT(TranslationError(result.odometry->T_from_to, truth), 0.01)
          << "odometry " << i << " from " << result.odometry->t_from_ns << " est "
          << result.odometry->T_from_to.translation().transpose() << " truth "
          << truth.translation().transpose() << " inliers " << result.inliers;
    }
    for (const RelativePose& c : result.loop_closures) {
      ++closures;
      // The previous frame's closures: its pose did not wait for them.
      EXPECT_EQ(c.t_to_ns, result.odometry->t_from_ns);
      EXPECT_LT(c.t_from_ns, result.odometry->t_from_ns);
      const Pose3 truth = ScenarioPose(hallway, c.t_from_ns * 1e-9, 1).Inverse() *
                          ScenarioPose(hallway, c.t_to_ns * 1e-9, 1);
      EXPECT_LT(TranslationError(c.T_from_to, truth), 0.02)
          << c.t_from_ns << " -> " << c.t_to_ns << " est " << c.T_from_to.translation().transpose()
          << " truth " << truth.translation().transpose();
    }
  }
  EXPECT_GT(closures, 3);
}

// Closures taken between frames (a live pipeline's idle second thread) are those the next
// Process() returns where nobody takes them, bit for bit, and that Process() then returns none.
TEST_F(OdometryTest, ClosuresTakenBetweenFramesAreThoseTheNextFrameReturns) {
  OdometryOptions options;
  options.loop_every_n_frames = 3;
  auto taking = MakeFeatureOdometry(KinectCamera(), options);
  auto returning = MakeFeatureOdometry(KinectCamera(), options);
  const Scenario hallway = MakeScenario("hallway", scene_.building());
  std::vector<RelativePose> taken;  // After the last frame.
  int closures = 0;
  for (int i = 0; i < 16; ++i) {
    const int64_t t_ns = 1'000'000'000 + int64_t{66'000'000} * i;
    const RgbdFrame frame = Frame(ScenarioPose(hallway, t_ns * 1e-9, 1), t_ns);
    EXPECT_TRUE(taking->Process(frame).loop_closures.empty()) << i;
    const OdometryResult returned = returning->Process(frame);
    ASSERT_EQ(taken.size(), returned.loop_closures.size()) << i;
    for (size_t c = 0; c < taken.size(); ++c) {
      EXPECT_EQ(taken[c].t_from_ns, returned.loop_closures[c].t_from_ns);
      EXPECT_EQ(taken[c].t_to_ns, returned.loop_closures[c].t_to_ns);
      EXPECT_LT(taken[c].t_to_ns, t_ns);  // Never this frame's own.
      EXPECT_TRUE(taken[c].T_from_to.translation() ==
                  returned.loop_closures[c].T_from_to.translation());
      EXPECT_TRUE(taken[c].covariance == returned.loop_closures[c].covariance);
    }
    closures += static_cast<int>(taken.size());
    taken = taking->TakeLoopClosures();
    EXPECT_TRUE(taking->TakeLoopClosures().empty());  // Taken once.
  }
  EXPECT_GT(closures, 2);
}

TEST_F(OdometryTest, DeterministicForTheSameInput) {
  const Pose3 a(Eigen::Vector3d(8.0, 1.5, 1.4), LookRotation(-40.0, -5.0));
  const Pose3 b(Eigen::Vector3d(8.03, 1.49, 1.41), LookRotation(-38.5, -5.3));
  const RgbdFrame fa = Frame(a, 0), fb = Frame(b, 33'000'000);
  auto one = MakeFeatureOdometry(KinectCamera());
  auto two = MakeFeatureOdometry(KinectCamera());
  one->Process(fa);
  two->Process(fa);
  const OdometryResult r1 = one->Process(fb);
  const OdometryResult r2 = two->Process(fb);
  ASSERT_TRUE(r1.odometry && r2.odometry);
  EXPECT_EQ(r1.odometry->T_from_to.translation(), r2.odometry->T_from_to.translation());
  EXPECT_EQ(r1.odometry->covariance, r2.odometry->covariance);
}

// A recording replayed with other stamps (a rosbag moves mbfuse_gen's epoch 0 to 10^9 s) must give
// the same motion: the RANSAC seeds follow the time since the first frame, not the epoch.
TEST_F(OdometryTest, SameMotionWhateverTheEpoch) {
  std::vector<RgbdFrame> frames;
  for (int k = 0; k < 6; ++k) {
    const Pose3 pose(Eigen::Vector3d(8.0 + 0.02 * k, 1.5 - 0.01 * k, 1.4),
                     LookRotation(-40.0 + 1.2 * k, -5.0));
    frames.push_back(Frame(pose, k * 33'333'333));
  }
  std::vector<OdometryResult> at_zero;
  auto reference = MakeFeatureOdometry(KinectCamera());
  for (const RgbdFrame& frame : frames) at_zero.push_back(reference->Process(frame));
  for (const int64_t epoch :
       {int64_t{1'305'031'098'665'900'000}, int64_t{1'000'000'000'000'000'000}}) {
    auto shifted = MakeFeatureOdometry(KinectCamera());
    for (size_t k = 0; k < frames.size(); ++k) {
      RgbdFrame frame = frames[k];
      frame.t_ns += epoch;
      const OdometryResult result = shifted->Process(frame);
      ASSERT_EQ(result.odometry.has_value(), at_zero[k].odometry.has_value());
      if (!result.odometry)
        continue;
      EXPECT_EQ(result.odometry->t_to_ns - epoch, at_zero[k].odometry->t_to_ns);
      EXPECT_EQ(result.odometry->T_from_to.translation(),
                at_zero[k].odometry->T_from_to.translation())
          << "frame " << k << ", epoch " << epoch;
      EXPECT_EQ(result.odometry->covariance, at_zero[k].odometry->covariance);
    }
  }
}

// An exposure change is not a change of the scene: the same motion seen through a camera that
// turned its gain down to 0.45 between the frames keeps its inliers with the grey images scaled to
// a common mean (normalise_brightness, the default) and loses most of them without.
TEST_F(OdometryTest, AnExposureChangeKeepsTheInliersWhenBrightnessIsNormalised) {
  const Pose3 a(Eigen::Vector3d(8.0, 1.5, 1.4), LookRotation(-40.0, -5.0));
  const Pose3 b(Eigen::Vector3d(8.03, 1.49, 1.41), LookRotation(-38.5, -5.3));
  RgbdFrame dark = Frame(b, 33'000'000);
  dark.bgr.convertTo(dark.bgr, -1, 0.45);
  auto inliers = [&](bool normalise, RgbdFrame second) {
    OdometryOptions options;
    options.normalise_brightness = normalise;
    auto odometry = MakeFeatureOdometry(KinectCamera(), options);
    odometry->Process(Frame(a, 0));
    const OdometryResult result = odometry->Process(second);
    if (result.odometry) {
      EXPECT_LT(TranslationError(result.odometry->T_from_to, a.Inverse() * b), 0.005);
    }
    return result.inliers;
  };
  const int bright = inliers(true, Frame(b, 33'000'000));
  const int normalised = inliers(true, dark);
  const int raw = inliers(false, dark);
  RecordProperty(
      "inliers_bright_normalised_raw",
      std::to_string(bright) + " " + std::to_string(normalised) + " " + std::to_string(raw));
  EXPECT_GT(normalised, 0.8 * bright);
  EXPECT_LT(raw, 0.6 * normalised);
  EXPECT_TRUE(OdometryOptions{}.normalise_brightness);
}

TEST_F(OdometryTest, OpenCvDenseOdometryRuns) {
  auto dense = MakeDenseOdometry(KinectCamera(), "rgbd");
  const Pose3 a(Eigen::Vector3d(8.0, 1.5, 1.4), LookRotation(-40.0, -5.0));
  const Pose3 b(Eigen::Vector3d(8.02, 1.5, 1.4), LookRotation(-39.5, -5.0));
  dense->Process(Frame(a, 0));
  const OdometryResult result = dense->Process(Frame(b, 33'000'000));
  ASSERT_TRUE(result.odometry) << result.failure;
  EXPECT_LT(TranslationError(result.odometry->T_from_to, a.Inverse() * b), 0.01);
  EXPECT_THROW(MakeDenseOdometry(KinectCamera(), "kinfu"), std::invalid_argument);
}

}  // namespace
}  // namespace mbfuse
