// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_node under bad input, with someone else's odom->base_link, and through its services:
// bad messages are counted by reason and the node goes on; TF goes map->odom; the hint is the
// map in the camera; reset forgets, set_pose restarts from the pose given.
#include <algorithm>
#include <limits>

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "image_input.h"
#include "mbfuse/runner/config.h"
#include "mbfuse/runner/option_table.h"
#include "mbfuse_ros/SetPose.h"
#include "ros_node_fixture.h"
#include "testing/option_values.h"

namespace mbfuse::testing {
namespace {

using ros_bridge::FromPoseMsg;
using ros_bridge::FromTransformMsg;
using ros_bridge::ToNanoseconds;
using ros_bridge::ToPoseMsg;
using ros_bridge::ToRosTime;

constexpr int64_t kStepNs = 33'333'333;

Pose3 PoseAt(int k) {
  return Pose3(Eigen::Vector3d(1.0 + 0.02 * k, 2.0, 1.4),
               Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d::UnitZ())));
}

// Measurements input with its publishers, odometry of base_link in odom at k * 33 ms.
class MeasurementsNode : public RosNodeTest {
 protected:
  void StartMeasurementsNode(const std::string& log) {
    node_ = StartNode({"_input:=measurements", "_odom0:=/odom", "_pose0:=/pose"}, log);
    ros::NodeHandle nh;
    odometry_pub_ = nh.advertise<nav_msgs::Odometry>("/odom", 100);
    pose_pub_ = nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("/pose", 100);
    ASSERT_TRUE(WaitFor(
        [&] { return odometry_pub_.getNumSubscribers() > 0 && pose_pub_.getNumSubscribers() > 0; },
        20s));
  }
  nav_msgs::Odometry Odometry(int k) const {
    nav_msgs::Odometry msg;
    msg.header.stamp = ToRosTime(kEpochNs + k * kStepNs);
    msg.header.frame_id = "odom";
    msg.child_frame_id = "base_link";
    msg.pose.pose = ToPoseMsg(PoseAt(k));
    for (int i = 0; i < 6; ++i) msg.twist.covariance[7 * i] = 1e-2;
    return msg;
  }
  geometry_msgs::PoseWithCovarianceStamped Absolute(int k, const Pose3& T_M_B) const {
    geometry_msgs::PoseWithCovarianceStamped msg;
    msg.header.stamp = ToRosTime(kEpochNs + k * kStepNs);
    msg.header.frame_id = "map";
    msg.pose.pose = ToPoseMsg(T_M_B);
    for (int i = 0; i < 6; ++i) msg.pose.covariance[7 * i] = 1e-4;
    return msg;
  }
  // Publishes, waits until the node has taken the message and every pose it published has
  // arrived here, and says whether that was one more estimate (or, with expect_estimate false,
  // none).
  template <typename Msg>
  bool PublishAndWait(const ros::Publisher& pub, const Msg& msg, bool expect_estimate = true) {
    const std::string key = &pub == &odometry_pub_ ? "odometry_received" : "pose_received";
    const int64_t handled = ++published_[key];
    const size_t before = ReceivedCount();
    pub.publish(msg);
    WaitForCounts(key + " = " + std::to_string(handled), [&](const Counts& c, size_t poses) {
      return Count(c, key) >= handled && static_cast<int64_t>(poses) == Count(c, "poses_published");
    });
    return expect_estimate ? ReceivedCount() == before + 1 : ReceivedCount() == before;
  }
  Pose3 LastPose() { return FromPoseMsg(Received().back().pose.pose); }

  std::unique_ptr<ChildProcess> node_;
  ros::Publisher odometry_pub_, pose_pub_;
  std::map<std::string, int64_t> published_;  // Messages sent, by the node's count of them.
};

TEST_F(MeasurementsNode, BadMessagesAreCountedByReasonAndTheNodeGoesOn) {
  StartMeasurementsNode("node_bad_measurements.log");
  ASSERT_TRUE(PublishAndWait(odometry_pub_, Odometry(0), false));
  ASSERT_TRUE(PublishAndWait(pose_pub_, Absolute(0, Pose3())));  // Initialises.
  ASSERT_TRUE(PublishAndWait(odometry_pub_, Odometry(1)));

  const double nan = std::numeric_limits<double>::quiet_NaN();
  nav_msgs::Odometry bad = Odometry(2);
  bad.pose.pose.position.x = nan;
  EXPECT_TRUE(PublishAndWait(odometry_pub_, bad, false));
  EXPECT_TRUE(PublishAndWait(odometry_pub_, Odometry(1), false));  // Not after the last.
  bad = Odometry(2);
  bad.child_frame_id = "wheels";
  EXPECT_TRUE(PublishAndWait(odometry_pub_, bad, false));
  auto bad_pose = Absolute(1, Pose3());
  bad_pose.pose.covariance[21] = nan;
  EXPECT_TRUE(PublishAndWait(pose_pub_, bad_pose, false));
  bad_pose = Absolute(1, Pose3());
  bad_pose.header.frame_id = "world";
  EXPECT_TRUE(PublishAndWait(pose_pub_, bad_pose, false));
  bad_pose = Absolute(1, Pose3());
  bad_pose.pose.covariance[0] = -1.0;
  EXPECT_TRUE(PublishAndWait(pose_pub_, bad_pose, false));

  // Still running, and the chain is intact: the next good odometry gives the next estimate.
  ASSERT_TRUE(node_->Running());
  ASSERT_TRUE(PublishAndWait(odometry_pub_, Odometry(2)));
  EXPECT_EQ(ToNanoseconds(Received().back().header.stamp), kEpochNs + 2 * kStepNs);
  EXPECT_LT((LastPose().translation() - (PoseAt(0).Inverse() * PoseAt(2)).translation()).norm(),
            1e-9);
  EXPECT_EQ(FreshCount("rejected_not_finite"), 2);
  EXPECT_EQ(FreshCount("rejected_stamp_not_increasing"), 1);
  EXPECT_EQ(FreshCount("rejected_unknown_frame"), 2);
  EXPECT_EQ(FreshCount("rejected_bad_covariance"), 1);
  EXPECT_EQ(FreshCount("odometry"), 2);
  EXPECT_EQ(FreshCount("skipped"), 6);
}

// REP-105: with someone else's odom->base_link, the node publishes map->odom, and map->base_link
// through it is the estimate. The hint is the map in the camera frame.
TEST_F(MeasurementsNode, TfGoesToOdomWhenOdomToBaseLinkExistsAndTheHintIsTheMapInTheCamera) {
  tf2_ros::Buffer buffer(ros::Duration(3600.0));
  tf2_ros::TransformListener listener(buffer);
  tf2_ros::TransformBroadcaster broadcaster;
  std::mutex hint_mutex;
  std::vector<geometry_msgs::TransformStamped> hints;
  ros::NodeHandle nh;
  ros::Subscriber hint_sub = nh.subscribe<geometry_msgs::TransformStamped>(
      "/object_position_hint", 10, [&](const geometry_msgs::TransformStamped::ConstPtr& msg) {
        std::lock_guard<std::mutex> lock(hint_mutex);
        hints.push_back(*msg);
      });
  StartMeasurementsNode("node_tf.log");
  // Wheel odometry's TF, over the stamps used below.
  for (int k = 0; k <= 3; ++k) {
    geometry_msgs::TransformStamped odom_base;
    odom_base.header.stamp = ToRosTime(kEpochNs + k * kStepNs);
    odom_base.header.frame_id = "odom";
    odom_base.child_frame_id = "base_link";
    odom_base.transform = ros_bridge::ToTransformMsg(PoseAt(k));
    broadcaster.sendTransform(odom_base);
  }
  ASSERT_TRUE(WaitFor([&] { return buffer.canTransform("odom", "base_link", ros::Time(0)); }, 5s));
  const Pose3 T_M_B0(Eigen::Vector3d(5.0, -1.0, 0.2),
                     Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())));
  ASSERT_TRUE(PublishAndWait(odometry_pub_, Odometry(0), false));
  ASSERT_TRUE(PublishAndWait(pose_pub_, Absolute(0, T_M_B0)));
  ASSERT_TRUE(PublishAndWait(odometry_pub_, Odometry(1)));
  const ros::Time stamp = ToRosTime(kEpochNs + kStepNs);
  ASSERT_TRUE(WaitFor([&] { return buffer.canTransform("map", "base_link", stamp); }, 5s));
  std::string parent;
  EXPECT_TRUE(buffer._getParent("base_link", stamp, parent));
  EXPECT_EQ(parent, "odom");
  const Pose3 via_tf =
      FromTransformMsg(buffer.lookupTransform("map", "base_link", stamp).transform);
  EXPECT_LT(PoseMinus(via_tf, LastPose()).norm(), 1e-6);
  EXPECT_EQ(FreshValue("tf_parent"), "odom");
  ASSERT_TRUE(WaitFor(
      [&] {
        std::lock_guard<std::mutex> lock(hint_mutex);
        return hints.size() >= 2;
      },
      5s));
  std::lock_guard<std::mutex> lock(hint_mutex);
  EXPECT_EQ(hints.back().header.frame_id, "camera_rgb_optical_frame");
  EXPECT_EQ(hints.back().child_frame_id, "map");
  // base_link is the camera here (identity extrinsic): the hint is the estimate's inverse.
  EXPECT_LT(PoseMinus(FromTransformMsg(hints.back().transform), LastPose().Inverse()).norm(), 1e-9);
}

TEST_F(MeasurementsNode, ResetForgetsAndSetPoseRestartsFromThePose) {
  StartMeasurementsNode("node_services.log");
  ASSERT_TRUE(PublishAndWait(odometry_pub_, Odometry(0), false));
  ASSERT_TRUE(PublishAndWait(pose_pub_, Absolute(0, Pose3())));
  ASSERT_TRUE(PublishAndWait(odometry_pub_, Odometry(1)));
  ros::NodeHandle nh;
  std_srvs::Empty reset;
  ASSERT_TRUE(ros::service::waitForService("/reset", 5000));
  ASSERT_TRUE(ros::service::call("/reset", reset));
  // Not initialised any more: odometry alone gives no estimate.
  EXPECT_TRUE(PublishAndWait(odometry_pub_, Odometry(2), false));
  EXPECT_TRUE(PublishAndWait(odometry_pub_, Odometry(3), false));
  mbfuse_ros::SetPose set_pose;
  const Pose3 restart(Eigen::Vector3d(10.0, 20.0, 1.0), Eigen::Quaterniond::Identity());
  set_pose.request.pose = Absolute(3, restart);
  ASSERT_TRUE(ros::service::call("/set_pose", set_pose));
  ASSERT_TRUE(PublishAndWait(odometry_pub_, Odometry(3), false));  // The chain restarts here.
  ASSERT_TRUE(PublishAndWait(odometry_pub_, Odometry(4)));
  const Pose3 expected = restart * (PoseAt(3).Inverse() * PoseAt(4));
  EXPECT_LT(PoseMinus(LastPose(), expected).norm(), 1e-9);
  EXPECT_EQ(FreshCount("reset"), 1);
  EXPECT_EQ(FreshCount("set_pose"), 1);
}

// Images input: wrong encodings, sizes and stamps are counted, and a good frame still runs.
TEST_F(RosNodeTest, ImagesBadMessagesAreCountedByReasonAndTheNodeGoesOn) {
  MakeSequence();
  ASSERT_FALSE(sequence_.empty());
  const auto node =
      StartNode({"_model:=" + sequence_ + "/model/building.cao"}, "node_bad_images.log");
  ros::NodeHandle nh;
  ros::Publisher color = nh.advertise<sensor_msgs::Image>("rgb/image_rect_color", 10);
  ros::Publisher depth = nh.advertise<sensor_msgs::Image>("depth_registered/image_raw", 10);
  ros::Publisher info = nh.advertise<sensor_msgs::CameraInfo>("rgb/camera_info", 10);
  ASSERT_TRUE(WaitFor(
      [&] {
        return color.getNumSubscribers() > 0 && depth.getNumSubscribers() > 0 &&
               info.getNumSubscribers() > 0;
      },
      20s));
  PinholeCamera camera;  // 640 x 480, as the sequence.
  RgbdFrame frame;
  frame.bgr = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 120, 150));
  frame.depth_m = cv::Mat(480, 640, CV_32FC1, cv::Scalar(2.0F));
  int64_t pairs = 0;
  const auto publish =
      [&](int k, const std::function<void(sensor_msgs::Image&, sensor_msgs::Image&)>& spoil) {
        frame.t_ns = kEpochNs + k * kStepNs;
        sensor_msgs::Image c = ros_bridge::ToColorImage(frame), d = ros_bridge::ToDepthImage(frame);
        sensor_msgs::CameraInfo i = ros_bridge::ToCameraInfo(camera);
        i.header.stamp = c.header.stamp;
        spoil(c, d);
        info.publish(i);
        color.publish(c);
        depth.publish(d);
        // One pair at a time: the node has it before the next comes.
        ++pairs;
        WaitForCounts("pair " + std::to_string(pairs), [&](const Counts& counts, size_t) {
          return Count(counts, "frames_received") >= pairs;
        });
      };
  publish(1, [](auto&, auto&) {});  // Good (a blank frame: no pose, but processed).
  publish(2, [](auto& c, auto&) { c.encoding = "bayer_rggb8"; });
  publish(3, [](auto&, auto& d) { d.encoding = "64FC1"; });
  publish(4, [](auto&, auto& d) { d.width = 320; });
  publish(5, [](auto& c, auto&) { c.data.resize(100); });
  publish(0, [](auto&, auto&) {});  // Before the last frame.
  publish(6, [](auto&, auto&) {});  // Good again.
  // The camera's resolution changes (consistent images and camera_info, but not the camera the
  // pipeline runs with): skipped and counted, and the node goes on. The first frame after each
  // change may meet the previous camera_info (another connection) and be refused as a size
  // mismatch instead; the second one meets its own.
  const auto resize = [&](int width, int height) {
    camera.width = width;
    camera.height = height;
    camera.cx = width / 2.0;
    camera.cy = height / 2.0;
    frame.bgr = cv::Mat(height, width, CV_8UC3, cv::Scalar(90, 120, 150));
    frame.depth_m = cv::Mat(height, width, CV_32FC1, cv::Scalar(2.0F));
  };
  resize(320, 240);
  publish(7, [](auto&, auto&) {});
  publish(8, [](auto&, auto&) {});
  resize(640, 480);
  camera = PinholeCamera();
  publish(9, [](auto&, auto&) {});
  publish(10, [](auto&, auto&) {});
  const Counts counts = WaitUntilDrained(pairs);
  EXPECT_TRUE(node->Running());
  const int64_t skipped = Count(counts, "frames_skipped");
  const int64_t processed = Count(counts, "frames_processed");
  const int64_t mismatched = Count(counts, "rejected_size_mismatch");
  EXPECT_GE(skipped, 1);     // Frame 8 at least.
  EXPECT_GE(processed, 3);   // Frames 1, 6 and 10 at least.
  EXPECT_GE(mismatched, 1);  // Frame 4.
  // Frames 1, 4 and 6 to 10: each processed, skipped or refused for its size, once.
  EXPECT_EQ(skipped + processed + mismatched, 7);
  EXPECT_EQ(Count(counts, "rejected_unsupported_encoding"), 2);
  EXPECT_EQ(Count(counts, "rejected_truncated_image"), 1);
  EXPECT_EQ(Count(counts, "rejected_stamp_not_increasing"), 1);
}

// A driver that publishes its CameraInfo once, latched, before the node is up: the node takes it,
// and the frames that follow (with no CameraInfo of their own) are processed.
TEST_F(RosNodeTest, ALatchedCameraInfoPublishedOnceIsTaken) {
  MakeSequence();
  ASSERT_FALSE(sequence_.empty());
  ros::NodeHandle nh;
  ros::Publisher info = nh.advertise<sensor_msgs::CameraInfo>("rgb/camera_info", 1, true);
  info.publish(ros_bridge::ToCameraInfo(PinholeCamera()));
  // A queue for the three frames: they come faster than the first one builds the pipeline.
  const auto node = StartNode({"_model:=" + sequence_ + "/model/building.cao", "_queue_size:=10"},
                              "node_latched_info.log");
  ros::Publisher color = nh.advertise<sensor_msgs::Image>("rgb/image_rect_color", 10);
  ros::Publisher depth = nh.advertise<sensor_msgs::Image>("depth_registered/image_raw", 10);
  ASSERT_TRUE(WaitFor(
      [&] {
        return color.getNumSubscribers() > 0 && depth.getNumSubscribers() > 0 &&
               info.getNumSubscribers() > 0;
      },
      20s));
  RgbdFrame frame;
  frame.bgr = cv::Mat(480, 640, CV_8UC3, cv::Scalar(90, 120, 150));
  frame.depth_m = cv::Mat(480, 640, CV_32FC1, cv::Scalar(2.0F));
  for (int k = 1; k <= 3; ++k) {
    frame.t_ns = kEpochNs + k * kStepNs;
    color.publish(ros_bridge::ToColorImage(frame));
    depth.publish(ros_bridge::ToDepthImage(frame));
  }
  const Counts counts = WaitUntilDrained(3);
  EXPECT_EQ(Count(counts, "frames_processed"), 3);
  EXPECT_EQ(Count(counts, "frames_without_camera_info"), 0);
}

// Every declared option reaches the node as a private parameter ~section/key
// (docs/executables.md, "Every option"), each set to a value other than its default; the node
// writes what it will run with (~print_config) before it starts.
TEST_F(RosNodeTest, EveryOptionArrivesAsAParameter) {
  const RunOptions defaults;
  const fs::path written = RosEnvironment::work / "node_effective_config.yaml";
  std::vector<std::string> arguments = {"_input:=measurements",
                                        "_odom0:=/options/odom",
                                        "_pose0:=/options/pose",
                                        "_print_config:=" + written.string()};
  std::map<std::string, std::string> expected;
  for (const OptionDeclaration& d : OptionTable()) {
    if (d.key == "mode" || d.key == "init")
      continue;  // The node's own ~mode and ~init (its init also takes "pose").
    std::string name = d.key;
    std::replace(name.begin(), name.end(), '.', '/');
    expected[d.key] = NonDefaultValue(d, defaults);
    arguments.push_back("_" + name + ":=" + expected[d.key]);
  }
  const auto node = StartNode(arguments, "node_options.log");
  ASSERT_TRUE(WaitFor([&] { return fs::exists(written); }, 30s))
      << "no " << written << " (see " << (RosEnvironment::work / "node_options.log") << ")";
  RunOptions read;
  ReadPipelineConfig(written.string(), &read);
  for (const OptionDeclaration& d : OptionTable()) {
    if (expected.count(d.key)) {
      EXPECT_EQ(d.get(read), expected[d.key]) << "~" << d.key;
    }
  }
}

// The launch file, through roslaunch, finds the node in the build tree's package folder, and
// every parameter it sets has the type the node reads (a wrong one would stop the node).
TEST_F(RosNodeTest, TheLaunchFileStartsTheNode) {
  MakeSequence();
  ASSERT_FALSE(sequence_.empty());
  ::setenv("ROS_PACKAGE_PATH", MBFUSE_ROS_PACKAGE_PATH, 1);
  ros::param::del("/mbfuse_node");  // roslaunch sets them all; none may come from earlier tests.
  ASSERT_TRUE(WaitFor([&] { return odometry_sub_.getNumPublishers() == 0; }, 10s));
  ChildProcess launch(
      {"roslaunch", "mbfuse", "mbfuse.launch", "model:=" + sequence_ + "/model/building.cao"},
      (RosEnvironment::work / "roslaunch.log").string());
  EXPECT_TRUE(
      WaitFor([&] { return odometry_sub_.getNumPublishers() > 0 || !launch.Running(); }, 60s));
  ASSERT_TRUE(launch.Running()) << RosEnvironment::work / "roslaunch.log";
  EXPECT_EQ(FreshValue("input"), "images");
  EXPECT_EQ(FreshValue("mode"), "smoothing");
  EXPECT_EQ(FreshValue("tf_parent"), "base_link");
}

}  // namespace
}  // namespace mbfuse::testing
