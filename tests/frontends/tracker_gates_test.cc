// SPDX-License-Identifier: BSD-3-Clause
// The tracker's gates that need the depth or the clock: a pose whose depth disagrees with the
// model's, and a start pose too old to trust without a hint.
#include <gtest/gtest.h>

#include "mbfuse/model_tracker/model_tracker.h"
#include "mbfuse/sim/sequence_generator.h"
#include "testing/rendered_scene.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using testing::TempDir;

// The rendered building with its wireframe written out for the tracker.
struct Scene : testing::RenderedScene {
  Scene() { WriteCao(dir / "building.cao", building().wireframe); }
  TempDir dir;
};

// The hallway's first view, with its own depth and with the depth of a wall 0.6 m in front of the
// camera (what a tracker that locked onto edges of something else would face).
TEST(TrackerGatesTest, APoseWhoseDepthDisagreesWithTheModelIsNoMeasurement) {
  const Scene scene;
  const Pose3 truth = ScenarioPose(MakeScenario("hallway", scene.building()), 0.0, 1);
  const RgbdFrame frame = scene.Frame(truth, 0);
  ModelTracker tracker(scene.dir / "building.cao", KinectCamera());
  tracker.InitFromPose(frame, truth);
  const TrackResult good = tracker.Track(frame, truth);
  ASSERT_TRUE(good.valid()) << good.reason;
  EXPECT_GT(good.depth.score(), 0.8);
  EXPECT_GT(good.depth.compared, 500);
  RgbdFrame wrong_depth = frame;
  wrong_depth.depth_m = cv::Mat(frame.depth_m.size(), CV_32FC1, cv::Scalar(0.6));
  const TrackResult bad = tracker.Track(wrong_depth, truth);
  EXPECT_EQ(bad.status, TrackStatus::kDepthMismatch) << bad.reason;
  EXPECT_LT(bad.depth.score(), 0.1);
  // Off, the same frame passes: it is the depth check that refused it.
  ModelTrackerOptions off;
  off.depth_check.enabled = false;
  ModelTracker unchecked(scene.dir / "building.cao", KinectCamera(), off);
  unchecked.InitFromPose(frame, truth);
  EXPECT_TRUE(unchecked.Track(wrong_depth, truth).valid());
}

TEST(TrackerGatesTest, WithoutAHintAStalePoseIsNotAStart) {
  const Scene scene;
  const Scenario hallway = MakeScenario("hallway", scene.building());
  const Pose3 start = ScenarioPose(hallway, 0.0, 1);
  ModelTracker tracker(scene.dir / "building.cao", KinectCamera());
  tracker.InitFromPose(scene.Frame(start, 0), start);
  // 2 s later the camera is where it was (still): without a hint the start is too old...
  const RgbdFrame later = scene.Frame(start, 2'000'000'000);
  const TrackResult stale = tracker.Track(later);
  EXPECT_EQ(stale.status, TrackStatus::kStaleStart) << stale.reason;
  // ...with a hint it is not, and after a valid frame the unhinted start is fresh again.
  ASSERT_TRUE(tracker.Track(later, start).valid());
  EXPECT_TRUE(tracker.Track(scene.Frame(start, 2'033'333'333)).valid());
}

}  // namespace
}  // namespace mbfuse
