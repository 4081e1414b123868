// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>

#include "imu_input.h"
#include "mbfuse/common/child_process.h"
#include "mbfuse/measurement_streams/measurement_streams.h"
#include "ros_conversions.h"

namespace mbfuse::testing {

using namespace std::chrono_literals;

namespace fs = std::filesystem;

// mbfuse_to_bag's epoch for sequences that start at 0.
constexpr int64_t kEpochNs = 1'000'000'000LL * 1'000'000'000LL;

// One master and one ROS client in this process for every test (a gtest environment, since
// ros::init may run once per process).
class RosEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    work = fs::temp_directory_path() / ("mbfuse_ros_node_test_" + std::to_string(::getpid()));
    fs::create_directories(work);
    const std::string uri = "http://127.0.0.1:" + std::to_string(FreePort());
    ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
    ::setenv("ROS_LOG_DIR", (work / "ros_log").c_str(), 1);
    ::setenv("ROS_HOME", work.c_str(), 1);
    master_ = std::make_unique<ChildProcess>(
        std::vector<std::string>{"rosmaster", "--core", "-p", uri.substr(uri.rfind(':') + 1)},
        (work / "master.log").string());
    int argc = 0;
    ros::init(argc, nullptr, "mbfuse_node_test", ros::init_options::NoSigintHandler);
    ASSERT_TRUE(WaitFor([] { return ros::master::check(); }, 20s)) << "no master at " << uri;
    spinner_ = std::make_unique<ros::AsyncSpinner>(2);
    spinner_->start();
  }
  void TearDown() override {
    spinner_->stop();
    ros::shutdown();
    spinner_.reset();
    master_.reset();
    std::error_code ignored;
    fs::remove_all(work, ignored);
  }

  static inline fs::path work;  // Logs, the sequence and its bag.

 private:
  std::unique_ptr<ChildProcess> master_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
};

// Subscribes to the node's outputs; one generated sequence (with its bag) for all the tests.
class RosNodeTest : public ::testing::Test {
 protected:
  // The hallway sequence (300 frames) and its bag, made once.
  static void MakeSequence() {
    if (!bag_.empty())
      return;
    sequence_ = (RosEnvironment::work / "hallway").string();
    ChildProcess gen(
        {MBFUSE_GEN, "--scenario", "hallway", "--frames", "300", "--out", sequence_, "--quiet"},
        (RosEnvironment::work / "gen.log").string());
    ASSERT_EQ(gen.Wait(600s), 0) << "mbfuse_gen failed: " << (RosEnvironment::work / "gen.log");
    const std::string bag = (RosEnvironment::work / "hallway.bag").string();
    ChildProcess to_bag({MBFUSE_TO_BAG, sequence_, bag, "--quiet"},
                        (RosEnvironment::work / "to_bag.log").string());
    ASSERT_EQ(to_bag.Wait(300s), 0)
        << "mbfuse_to_bag failed: " << (RosEnvironment::work / "to_bag.log");
    bag_ = bag;
  }

  std::unique_ptr<ChildProcess> StartNode(const std::vector<std::string>& arguments,
                                          const std::string& log) {
    // A node's private parameters outlive it on the parameter server: an earlier test's
    // _input:=measurements would otherwise still hold.
    ros::param::del("/mbfuse_node");
    // The earlier node's publisher, while it deregisters, must not pass for this one's.
    EXPECT_TRUE(WaitFor([&] { return odometry_sub_.getNumPublishers() == 0; }, 10s));
    // Diagnostics at 20 Hz: the tests wait on the node's own counts, not for time.
    std::vector<std::string> argv = {MBFUSE_NODE, "_diagnostics_period:=0.05"};
    argv.insert(argv.end(), arguments.begin(), arguments.end());
    auto node = std::make_unique<ChildProcess>(argv, (RosEnvironment::work / log).string());
    // Up once its output topic is advertised.
    EXPECT_TRUE(
        WaitFor([&] { return odometry_sub_.getNumPublishers() > 0 || !node->Running(); }, 30s));
    EXPECT_TRUE(node->Running()) << "mbfuse_node exited: " << (RosEnvironment::work / log);
    return node;
  }

  void SetUp() override {
    ros::NodeHandle nh;
    odometry_sub_ = nh.subscribe<nav_msgs::Odometry>(
        "/odometry/filtered", 1000, [this](const nav_msgs::Odometry::ConstPtr& msg) {
          std::lock_guard<std::mutex> lock(mutex_);
          received_.push_back(*msg);
        });
    diagnostics_sub_ = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
        "/diagnostics", 10, [this](const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
          std::lock_guard<std::mutex> lock(mutex_);
          for (const auto& status : msg->status) {
            for (const auto& kv : status.values) counts_[kv.key] = kv.value;
          }
          ++diagnostics_received_;
        });
  }

  std::vector<nav_msgs::Odometry> Received() {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }
  size_t ReceivedCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return received_.size();
  }
  // The node's counter `key` from its next diagnostics (0 when it has not counted any).
  int64_t FreshCount(const std::string& key) {
    const std::string value = FreshValue(key);
    return value.empty() ? 0 : std::stoll(value);
  }
  // The value of `key` in the node's next diagnostics ("" when it has none).
  std::string FreshValue(const std::string& key) {
    int before = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      before = diagnostics_received_;
    }
    EXPECT_TRUE(WaitFor(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          return diagnostics_received_ > before + 1;
        },
        10s));
    std::lock_guard<std::mutex> lock(mutex_);
    return counts_.count(key) ? counts_[key] : "";
  }
  using Counts = std::map<std::string, std::string>;
  // The node's counter `key` in `counts` (0 when it has not counted any).
  static int64_t Count(const Counts& counts, const std::string& key) {
    const auto it = counts.find(key);
    return it == counts.end() || it->second.empty() ? 0 : std::stoll(it->second);
  }
  // The node's latest diagnostics once `done(counts, poses received here)` holds: a bounded wait
  // for a condition, which fails naming what was awaited and the counts as they stood.
  Counts WaitForCounts(const std::string& awaited,
                       const std::function<bool(const Counts&, size_t)>& done,
                       std::chrono::duration<double> timeout = 300s) {
    Counts counts;
    const bool reached = WaitFor(
        [&] {
          std::lock_guard<std::mutex> lock(mutex_);
          counts = counts_;
          return done(counts, received_.size());
        },
        timeout);
    std::string seen;
    for (const auto& [key, value] : counts) seen += " " + key + "=" + value;
    EXPECT_TRUE(reached) << "waited for " << awaited << "; the node's counts:" << seen;
    return counts;
  }
  // Once the node has dealt with every frame it received (none waiting or in hand) and every pose
  // it published has arrived here.
  Counts WaitUntilDrained(int64_t frames_received) {
    return WaitForCounts(std::to_string(frames_received) + " frames received and dealt with",
                         [&](const Counts& c, size_t poses) {
                           return Count(c, "frames_received") >= frames_received &&
                                  Count(c, "frames_pending") == 0 &&
                                  static_cast<int64_t>(poses) == Count(c, "poses_published");
                         });
  }

  // Publishes simulated streams as the node's measurements input takes them, one event at a
  // time, and waits for the node's answer to each: an estimate after each odometry step and each
  // pose the reference accepted (`verdicts`, one per absolute pose), the pose taken for the
  // others. Odometry is base_link in odom (the chain's start first), its covariance as the twist's;
  // poses are base_link in map; readings go to `imu` (imu_link), when given.
  void PublishStreams(const std::vector<StreamEvent>& events,
                      const std::vector<Verdict>& verdicts,
                      ros::Publisher& odometry,
                      ros::Publisher& poses,
                      ros::Publisher* imu = nullptr) {
    const auto estimates = [&](size_t count) {
      return WaitFor([&] { return ReceivedCount() >= count; }, 120s);
    };
    int64_t poses_sent = 0;
    size_t expected = 0, absolute_index = 0;
    Pose3 T_O_B;
    bool first_odometry = true;
    for (const StreamEvent& event : events) {
      if (event.kind == StreamEvent::Kind::kImu) {
        ASSERT_NE(imu, nullptr) << "the streams have an IMU";
        ImuSample reading = event.imu;
        reading.t_ns += kEpochNs;
        imu->publish(ros_bridge::ToImuMsg(reading, "imu_link"));
      } else if (event.kind == StreamEvent::Kind::kOdometry) {
        const RelativePose& step = event.odometry;
        nav_msgs::Odometry msg;
        msg.header.frame_id = "odom";
        msg.child_frame_id = "base_link";
        if (first_odometry) {  // The chain's start: the odometry frame's origin.
          msg.header.stamp = ros_bridge::ToRosTime(kEpochNs + step.t_from_ns);
          msg.pose.pose = ros_bridge::ToPoseMsg(T_O_B);
          msg.twist.covariance[0] = 1.0;
          odometry.publish(msg);
          first_odometry = false;
        }
        T_O_B = T_O_B * step.T_from_to;
        const double dt = (step.t_to_ns - step.t_from_ns) * 1e-9;
        msg.header.stamp = ros_bridge::ToRosTime(kEpochNs + step.t_to_ns);
        msg.pose.pose = ros_bridge::ToPoseMsg(T_O_B);
        Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(msg.twist.covariance.data()) =
            step.covariance / (dt * dt);
        odometry.publish(msg);
        ASSERT_TRUE(estimates(++expected)) << "no estimate for odometry to " << step.t_to_ns;
      } else {
        geometry_msgs::PoseWithCovarianceStamped msg;
        msg.header.stamp = ros_bridge::ToRosTime(kEpochNs + event.absolute.t_ns);
        msg.header.frame_id = "map";
        msg.pose.pose = ros_bridge::ToPoseMsg(event.absolute.T_M_C);
        const auto ros =
            ros_bridge::ToRosCovariance(event.absolute.covariance, event.absolute.T_M_C);
        std::copy(ros.begin(), ros.end(), msg.pose.covariance.begin());
        poses.publish(msg);
        ++poses_sent;
        const Verdict verdict = verdicts.at(absolute_index++);
        if (verdict == Verdict::kAccepted || verdict == Verdict::kInitialized) {
          ASSERT_TRUE(estimates(++expected)) << "no estimate after an accepted pose";
        } else {
          // Nothing is published for a gated pose: the node must have taken it before the next
          // odometry comes, as the reference did.
          WaitForCounts("the gated pose taken", [&](const Counts& c, size_t) {
            return Count(c, "pose_received") >= poses_sent;
          });
        }
      }
    }
  }

  // The first estimate at each stamp: the one the sim bench records as online.
  std::vector<nav_msgs::Odometry> OnlineEstimates() {
    std::vector<nav_msgs::Odometry> online;
    for (const nav_msgs::Odometry& msg : Received()) {
      if (online.empty() || msg.header.stamp > online.back().header.stamp)
        online.push_back(msg);
    }
    return online;
  }

  std::vector<std::string> ImageRemaps() const {
    return {"_model:=" + sequence_ + "/model/building.cao",
            "rgb/image_rect_color:=/camera/rgb/image_rect_color",
            "depth_registered/image_raw:=/camera/depth_registered/image_raw",
            "rgb/camera_info:=/camera/rgb/camera_info"};
  }

  static inline std::string sequence_, bag_;

  ros::Subscriber odometry_sub_, diagnostics_sub_;
  std::mutex mutex_;
  std::vector<nav_msgs::Odometry> received_;
  std::map<std::string, std::string> counts_;
  int diagnostics_received_ = 0;
};

}  // namespace mbfuse::testing
