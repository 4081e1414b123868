// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_node end to end, against its own ROS master on a free port (ctest label "ros"):
//  - images: a generated 300-frame sequence written by mbfuse_to_bag, played by rosbag at half
//    speed, gives mbfuse_run's online trajectory, every frame, with TF at every image stamp;
//    played too fast, frames are dropped and counted, never queued without bound;
//  - measurements: the simulated streams as Odometry and PoseWithCovarianceStamped give
//    mbfuse_sim_bench's smoothing estimates.
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "mbfuse/measurement_streams/measurement_streams.h"
#include "mbfuse/runner/run.h"
#include "ros_conversions.h"
#include "ros_node_fixture.h"
#include "sim_bench_runner.h"

namespace mbfuse::testing {
namespace {

// The master and this process's ROS client, for all the tests of the executable.
::testing::Environment* const kRos = ::testing::AddGlobalTestEnvironment(new RosEnvironment);

using ros_bridge::FromPoseMsg;
using ros_bridge::FromRosCovariance;
using ros_bridge::ToNanoseconds;
using ros_bridge::ToRosTime;

TEST_F(RosNodeTest, ImagesAtHalfSpeedGiveMbfuseRunsTrajectoryAndTfAtEveryFrame) {
  MakeSequence();
  ASSERT_FALSE(bag_.empty());
  tf2_ros::Buffer tf_buffer(ros::Duration(3600.0));
  tf2_ros::TransformListener tf_listener(tf_buffer);
  // A queue that holds the whole bag: on a busy machine the pipeline may fall behind even at half
  // speed, and then a drop would change the estimates; here every frame must be processed.
  std::vector<std::string> arguments = ImageRemaps();
  arguments.push_back("_queue_size:=400");
  const auto node = StartNode(arguments, "node_images.log");
  // Nothing is published before the node's subscriptions are connected.
  ChildProcess play({"rosbag", "play", "-q", "--wait-for-subscribers", "-r", "0.5", bag_},
                    (RosEnvironment::work / "play.log").string());
  ASSERT_EQ(play.Wait(600s), 0) << (RosEnvironment::work / "play.log");
  const Counts counts = WaitUntilDrained(300);
  EXPECT_EQ(Count(counts, "frames_received"), 300);
  EXPECT_EQ(Count(counts, "frames_dropped"), 0);
  EXPECT_EQ(Count(counts, "frames_processed"), 300);

  const RunOutput reference = RunSequence(sequence_, RunOptions());
  const std::vector<nav_msgs::Odometry> received = Received();
  ASSERT_EQ(received.size(), reference.online.size());
  double worst_m = 0.0, worst_rad = 0.0;
  for (size_t i = 0; i < received.size(); ++i) {
    ASSERT_EQ(ToNanoseconds(received[i].header.stamp) - kEpochNs, reference.online[i].t_ns);
    EXPECT_EQ(received[i].header.frame_id, "map");
    EXPECT_EQ(received[i].child_frame_id, "base_link");
    const Vector6d d = PoseMinus(FromPoseMsg(received[i].pose.pose), reference.online[i].T_M_C);
    worst_m = std::max(worst_m, d.head<3>().norm());
    worst_rad = std::max(worst_rad, d.tail<3>().norm());
    // TF resolves the estimate at every image stamp.
    EXPECT_TRUE(tf_buffer.canTransform("map", "base_link", received[i].header.stamp))
        << "frame " << i;
  }
  EXPECT_LE(worst_m, 1e-3);
  EXPECT_LE(worst_rad, 1e-3);
  std::printf("images: %zu poses, largest difference to mbfuse_run %.3g m, %.3g rad\n",
              received.size(),
              worst_m,
              worst_rad);
}

// Ten times the recorded rate is more than any machine runs the pipeline at: frames must be
// dropped and counted, every frame that arrived accounted for (processed, dropped, refused or
// still waiting: the sums hold at any speed), and the node must never have held more than its
// queue, the announced next frame and the one in hand.
TEST_F(RosNodeTest, ImagesTooFastAreDroppedAndCountedNotQueued) {
  MakeSequence();
  ASSERT_FALSE(bag_.empty());
  const auto node = StartNode(ImageRemaps(), "node_fast.log");
  ChildProcess play({"rosbag", "play", "-q", "--wait-for-subscribers", "-r", "10", bag_},
                    (RosEnvironment::work / "play_fast.log").string());
  ASSERT_EQ(play.Wait(600s), 0) << (RosEnvironment::work / "play_fast.log");
  const Counts counts = WaitUntilDrained(1);
  const int64_t received = Count(counts, "frames_received");
  const int64_t queued = Count(counts, "frames_queued");
  const int64_t dropped = Count(counts, "frames_dropped");
  const int64_t processed = Count(counts, "frames_processed");
  EXPECT_GT(dropped, 0);
  EXPECT_GT(processed, 0);
  // rosbag and the transport may lose some on the way; none is made up.
  EXPECT_LE(received, 300);
  EXPECT_EQ(queued + Count(counts, "skipped") + Count(counts, "frames_without_camera_info"),
            received);
  EXPECT_EQ(processed + Count(counts, "frames_skipped") + Count(counts, "frames_failed") + dropped,
            queued);
  EXPECT_LE(Count(counts, "frames_pending_max"), 2 + 2);  // The queue (2), next, in hand.
  EXPECT_EQ(static_cast<int64_t>(ReceivedCount()), Count(counts, "poses_published"));
  std::printf("10x: %lld received, %lld processed, %lld dropped, %lld incomplete\n",
              static_cast<long long>(received),
              static_cast<long long>(processed),
              static_cast<long long>(dropped),
              static_cast<long long>(Count(counts, "frames_incomplete")));
}

TEST_F(RosNodeTest, MeasurementsGiveTheSimBenchsSmoothingEstimates) {
  const SimulatedStreams streams =
      SimulateStreams(StreamScenario::kCorridorWalk, StreamOptions(), 1);
  const ModeRun reference = RunMode(FusionMode::kSmoothing, SmootherOptions(), streams);
  // The node's verdicts are the reference's: replay them to know when to wait for a publish.
  std::vector<Verdict> verdicts;
  {
    const auto fuser = MakeFuser(FusionMode::kSmoothing);
    for (const StreamEvent& event : streams.events) {
      if (event.kind == StreamEvent::Kind::kOdometry)
        fuser->AddOdometry(event.odometry);
      else
        verdicts.push_back(fuser->AddAbsolute(event.absolute));
    }
  }
  const auto node = StartNode({"_input:=measurements", "_odom0:=/wheel/odom", "_pose0:=/visp/pose"},
                              "node_measurements.log");
  ros::NodeHandle nh;
  ros::Publisher odometry_pub = nh.advertise<nav_msgs::Odometry>("/wheel/odom", 1000);
  ros::Publisher pose_pub =
      nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("/visp/pose", 1000);
  ASSERT_TRUE(WaitFor(
      [&] { return odometry_pub.getNumSubscribers() > 0 && pose_pub.getNumSubscribers() > 0; },
      20s));
  PublishStreams(streams.events, verdicts, odometry_pub, pose_pub);
  const std::vector<nav_msgs::Odometry> online = OnlineEstimates();
  ASSERT_EQ(online.size(), reference.online.size());
  double worst_m = 0.0, worst_rad = 0.0, worst_covariance = 0.0;
  for (size_t i = 0; i < online.size(); ++i) {
    ASSERT_EQ(ToNanoseconds(online[i].header.stamp) - kEpochNs, reference.online[i].t_ns);
    const Pose3 pose = FromPoseMsg(online[i].pose.pose);
    const Vector6d d = PoseMinus(pose, reference.online[i].T_M_C);
    worst_m = std::max(worst_m, d.head<3>().norm());
    worst_rad = std::max(worst_rad, d.tail<3>().norm());
    const Matrix6d covariance = FromRosCovariance(online[i].pose.covariance, pose);
    worst_covariance = std::max(worst_covariance,
                                (covariance - reference.online[i].covariance).norm() /
                                    reference.online[i].covariance.norm());
  }
  // The solver stops at its tolerances: 1e-6 is far below the estimates' spread (centimetres).
  EXPECT_LT(worst_m, 1e-6);
  EXPECT_LT(worst_rad, 1e-6);
  EXPECT_LT(worst_covariance, 1e-6);
  EXPECT_EQ(FreshCount("pose_accepted") + FreshCount("pose_initialized"),
            reference.diagnostics.absolute_accepted);
  std::printf("measurements: %zu estimates, largest difference %.3g m, %.3g rad, covariance %.3g\n",
              online.size(),
              worst_m,
              worst_rad,
              worst_covariance);
}

}  // namespace
}  // namespace mbfuse::testing
