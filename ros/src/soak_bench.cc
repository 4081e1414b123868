// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_ros_soak_bench: an hour (or --minutes) of simulated measurements (long_loop odometry and
// model poses) through mbfuse_node's measurements input, faster than real time, on this
// benchmark's own ROS master: the node's resident memory and throughput, minute by minute.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <string>

#include <CLI/CLI.hpp>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <nav_msgs/Odometry.h>
#include <nlohmann/json.hpp>
#include <ros/ros.h>

#include "mbfuse/common/atomic_file.h"
#include "mbfuse/common/child_process.h"
#include "mbfuse/common/stopwatch.h"
#include "mbfuse/measurement_streams/measurement_streams.h"
#include "ros_conversions.h"

namespace {

using namespace std::chrono_literals;
namespace rb = mbfuse::ros_bridge;

// Messages sent before waiting for the node to have taken them all: below its input queues (50).
constexpr int kBatch = 40;

// VmRSS of a process [MiB] (0 if it cannot be read).
double ResidentMiB(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0)
      return std::stod(line.substr(6)) / 1024.0;  // kB.
  }
  return 0.0;
}

struct Options {
  std::string node, json, work = "/tmp/mbfuse_ros_soak_bench";
  double minutes = 60.0;
  uint32_t seed = 1;
};

/// The streams' stamps start at 0; ROS time starts at this epoch (1e9 s), as a bag's would.
constexpr int64_t kEpochNs = 1'000'000'000LL * 1'000'000'000LL;

/// The odometry chain at t_ns: the pose of the body in the odometry frame, and the step's
/// covariance as a twist covariance (what the node reads).
nav_msgs::Odometry OdometryMessage(int64_t t_ns,
                                   const mbfuse::Pose3& T_O_B,
                                   const mbfuse::Matrix6d& twist_covariance) {
  nav_msgs::Odometry msg;
  msg.header.frame_id = "odom";
  msg.child_frame_id = "base_link";
  msg.header.stamp = rb::ToRosTime(kEpochNs + t_ns);
  msg.pose.pose = rb::ToPoseMsg(T_O_B);
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(msg.twist.covariance.data()) =
      twist_covariance;
  return msg;
}

geometry_msgs::PoseWithCovarianceStamped PoseMessage(const mbfuse::AbsolutePose& pose) {
  geometry_msgs::PoseWithCovarianceStamped msg;
  msg.header.stamp = rb::ToRosTime(kEpochNs + pose.t_ns);
  msg.header.frame_id = "map";
  msg.pose.pose = rb::ToPoseMsg(pose.T_M_C);
  const auto ros_covariance = rb::ToRosCovariance(pose.covariance, pose.T_M_C);
  std::copy(ros_covariance.begin(), ros_covariance.end(), msg.pose.covariance.begin());
  return msg;
}

int Run(const Options& options) {
  mbfuse::StreamOptions stream_options;
  stream_options.duration_s = 60.0 * options.minutes;
  const mbfuse::SimulatedStreams streams =
      mbfuse::SimulateStreams(mbfuse::StreamScenario::kLongLoop, stream_options, options.seed);

  std::filesystem::create_directories(options.work);
  const std::string uri = "http://127.0.0.1:" + std::to_string(mbfuse::FreePort());
  ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
  ::setenv("ROS_LOG_DIR", (options.work + "/ros_log").c_str(), 1);
  mbfuse::ChildProcess master({"rosmaster", "--core", "-p", uri.substr(uri.rfind(':') + 1)},
                              options.work + "/master.log");
  int argc = 0;
  ros::init(argc, nullptr, "mbfuse_ros_soak_bench", ros::init_options::NoSigintHandler);
  if (!mbfuse::WaitFor([] { return ros::master::check(); }, 20s))
    throw std::runtime_error("no ROS master at " + uri);
  ros::AsyncSpinner spinner(1);
  spinner.start();
  std::mutex mutex;
  int64_t taken = 0;  // Messages the node has taken, from its diagnostics.
  ros::NodeHandle nh;
  ros::Subscriber diagnostics_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
        int64_t sum = 0;
        for (const auto& status : msg->status)
          for (const auto& kv : status.values)
            if (kv.key == "odometry_received" || kv.key == "pose_received")
              sum += std::stoll(kv.value);
        std::lock_guard<std::mutex> lock(mutex);
        taken = sum;
      });
  ros::Publisher odometry_pub = nh.advertise<nav_msgs::Odometry>("/soak/odom", 100);
  ros::Publisher pose_pub =
      nh.advertise<geometry_msgs::PoseWithCovarianceStamped>("/soak/pose", 100);
  mbfuse::ChildProcess node({options.node,
                             "_input:=measurements",
                             "_odom0:=/soak/odom",
                             "_pose0:=/soak/pose",
                             "_diagnostics_period:=0.02",
                             "_publish_tf:=false"},
                            options.work + "/node.log");
  if (!mbfuse::WaitFor(
          [&] { return odometry_pub.getNumSubscribers() > 0 && pose_pub.getNumSubscribers() > 0; },
          30s))
    throw std::runtime_error("mbfuse_node did not subscribe (see " + options.work + "/node.log)");

  const int64_t t0 = streams.stamps_ns.front();
  const int total_minutes = static_cast<int>(options.minutes);
  nlohmann::json rows = nlohmann::json::array();
  std::printf("| minute | node resident [MiB] | messages/s |\n|---|---|---|\n");
  int minute = 0;
  int64_t sent = 0, sent_at_minute = 0;
  mbfuse::Stopwatch minute_clock;
  const auto wait_taken = [&] {
    if (!mbfuse::WaitFor(
            [&] {
              std::lock_guard<std::mutex> lock(mutex);
              return taken >= sent;
            },
            120s))
      throw std::runtime_error("the node took no message for 120 s (see " + options.work +
                               "/node.log)");
  };
  const auto close_minute = [&] {
    wait_taken();
    const double rss = ResidentMiB(node.pid());
    const double rate = (sent - sent_at_minute) / (minute_clock.ElapsedMs() * 1e-3);
    rows.push_back({{"minute", minute + 1}, {"resident_mib", rss}, {"messages_per_s", rate}});
    if (minute < 5 || (minute + 1) % 10 == 0 || minute + 1 == total_minutes)
      std::printf("| %d | %.1f | %.0f |\n", minute + 1, rss, rate);
    std::fflush(stdout);
    ++minute;
    sent_at_minute = sent;
    minute_clock = mbfuse::Stopwatch();
  };
  mbfuse::Pose3 T_O_B;
  bool first_odometry = true;
  for (const mbfuse::StreamEvent& event : streams.events) {
    const bool odometry = event.kind == mbfuse::StreamEvent::Kind::kOdometry;
    const int64_t t = odometry ? event.odometry.t_to_ns : event.absolute.t_ns;
    while (minute + 1 < total_minutes && t - t0 >= (minute + 1) * 60'000'000'000LL) close_minute();
    if (odometry) {
      const mbfuse::RelativePose& step = event.odometry;
      if (first_odometry) {  // The chain's start: the odometry frame's origin.
        // No step yet: a covariance the node takes, as in the first message of a bag.
        mbfuse::Matrix6d none = mbfuse::Matrix6d::Zero();
        none(0, 0) = 1.0;
        odometry_pub.publish(OdometryMessage(step.t_from_ns, T_O_B, none));
        ++sent;
        first_odometry = false;
      }
      T_O_B = T_O_B * step.T_from_to;
      const double dt = (step.t_to_ns - step.t_from_ns) * 1e-9;
      odometry_pub.publish(OdometryMessage(step.t_to_ns, T_O_B, step.covariance / (dt * dt)));
    } else {
      // In order with the odometry: the pose waits until the node has what came before it.
      wait_taken();
      pose_pub.publish(PoseMessage(event.absolute));
    }
    if (++sent % kBatch == 0 || !odometry)
      wait_taken();
  }
  close_minute();
  if (!node.Running())
    throw std::runtime_error("mbfuse_node ended (see " + options.work + "/node.log)");
  const double fifth = rows.size() >= 5 ? rows[4]["resident_mib"].get<double>() : 0.0;
  const double last = rows.back()["resident_mib"].get<double>();
  std::printf("node resident at the end / at minute 5: %.3f (%+.2f MiB), %lld messages\n",
              fifth > 0 ? last / fifth : 0.0,
              last - fifth,
              static_cast<long long>(sent));
  if (!options.json.empty())
    mbfuse::WriteFileAtomically(options.json, nlohmann::json({{"minutes", rows}}).dump(2) + "\n");
  spinner.stop();
  ros::shutdown();
  return 0;
}

}  // namespace

int main(int argc, char** argv) try {
  Options options;
  CLI::App app{
      "An hour of simulated measurements through mbfuse_node (measurements input), faster "
      "than real time, on its own master: the node's memory minute by minute."};
  app.add_option("--node", options.node, "The mbfuse_node executable")->required();
  app.add_option("--minutes", options.minutes, "Simulated minutes")
      ->check(CLI::Range(1.0, 1e4))
      ->capture_default_str();
  app.add_option("--seed", options.seed, "Stream seed")->capture_default_str();
  app.add_option("--json", options.json, "Also write the minutes here");
  app.add_option("--work", options.work, "Logs of the master and the node")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  return Run(options);
} catch (const std::exception& e) {
  std::fprintf(stderr, "mbfuse_ros_soak_bench: %s\n", e.what());
  return 1;
}
