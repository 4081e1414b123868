// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_ros_latency_bench: the time from an image's stamp to mbfuse_node's pose for it, with the
// node fed live: frames published at the sensor's rate, stamped when they are sent, on this
// benchmark's own ROS master (benchmarks/README.md has the command and the table).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include <CLI/CLI.hpp>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <nav_msgs/Odometry.h>
#include <nlohmann/json.hpp>
#include <ros/ros.h>

#include "image_input.h"
#include "mbfuse/common/child_process.h"
#include "mbfuse/common/statistics.h"
#include "mbfuse/runner/sequence_source.h"
#include "ros_conversions.h"

namespace {

using namespace std::chrono_literals;
using mbfuse::ChildProcess;
using mbfuse::WaitFor;

struct BenchOptions {
  std::string sequence, node, json, work = "/tmp/mbfuse_ros_latency_bench";
  int frames = 300;
  double rate_hz = 30.0;
};

struct Frame {
  sensor_msgs::Image color, depth;
};

int Run(const BenchOptions& options) {
  mbfuse::OpenedSequence opened = mbfuse::OpenSequence(options.sequence);
  std::vector<Frame> frames;
  for (int i = 0; i < options.frames; ++i) {
    mbfuse::FrameResult read = opened.source->Next();
    if (read.status == mbfuse::FrameStatus::kEnd)
      break;
    if (read.status == mbfuse::FrameStatus::kFrame)
      frames.push_back({mbfuse::ros_bridge::ToColorImage(read.frame),
                        mbfuse::ros_bridge::ToDepthImage(read.frame)});
  }
  if (frames.empty())
    throw std::runtime_error(options.sequence + ": no frames");
  sensor_msgs::CameraInfo info = mbfuse::ros_bridge::ToCameraInfo(opened.source->camera());

  std::filesystem::create_directories(options.work);
  const std::string uri = "http://127.0.0.1:" + std::to_string(mbfuse::FreePort());
  ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
  ::setenv("ROS_LOG_DIR", (options.work + "/ros_log").c_str(), 1);
  ChildProcess master({"rosmaster", "--core", "-p", uri.substr(uri.rfind(':') + 1)},
                      options.work + "/master.log");
  int argc = 0;
  ros::init(argc, nullptr, "mbfuse_ros_latency_bench", ros::init_options::NoSigintHandler);
  if (!WaitFor([] { return ros::master::check(); }, 20s))
    throw std::runtime_error("no ROS master at " + uri);
  ros::AsyncSpinner spinner(1);
  spinner.start();

  std::mutex mutex;
  std::vector<double> latency_ms;
  std::map<std::string, std::string> counts;
  ros::NodeHandle nh;
  ros::Subscriber odometry_sub = nh.subscribe<nav_msgs::Odometry>(
      "/odometry/filtered", 100, [&](const nav_msgs::Odometry::ConstPtr& msg) {
        const double ms = (ros::Time::now() - msg->header.stamp).toSec() * 1e3;
        std::lock_guard<std::mutex> lock(mutex);
        latency_ms.push_back(ms);
      });
  ros::Subscriber diagnostics_sub = nh.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10, [&](const diagnostic_msgs::DiagnosticArray::ConstPtr& msg) {
        std::lock_guard<std::mutex> lock(mutex);
        for (const auto& status : msg->status)
          for (const auto& kv : status.values) counts[kv.key] = kv.value;
      });
  ros::Publisher color_pub = nh.advertise<sensor_msgs::Image>("/camera/rgb/image_rect_color", 2);
  ros::Publisher depth_pub =
      nh.advertise<sensor_msgs::Image>("/camera/depth_registered/image_raw", 2);
  ros::Publisher info_pub = nh.advertise<sensor_msgs::CameraInfo>("/camera/rgb/camera_info", 2);

  const std::string folder = std::filesystem::path(options.sequence).string();
  ChildProcess node({options.node,
                     "_model:=" + mbfuse::DefaultModelPath(folder),
                     "rgb/image_rect_color:=/camera/rgb/image_rect_color",
                     "depth_registered/image_raw:=/camera/depth_registered/image_raw",
                     "rgb/camera_info:=/camera/rgb/camera_info"},
                    options.work + "/node.log");
  if (!WaitFor(
          [&] {
            return info_pub.getNumSubscribers() > 0 && color_pub.getNumSubscribers() > 0 &&
                   depth_pub.getNumSubscribers() > 0;
          },
          30s))
    throw std::runtime_error("mbfuse_node did not subscribe (see " + options.work + "/node.log)");

  // Live: each frame stamped as it is sent, at the sensor's rate.
  const auto period = std::chrono::duration<double>(1.0 / options.rate_hz);
  auto next = std::chrono::steady_clock::now();
  for (size_t i = 0; i < frames.size(); ++i) {
    std::this_thread::sleep_until(next);
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    const ros::Time stamp = ros::Time::now();
    frames[i].color.header.stamp = frames[i].depth.header.stamp = info.header.stamp = stamp;
    color_pub.publish(frames[i].color);
    depth_pub.publish(frames[i].depth);
    info_pub.publish(info);
    if ((i + 1) % 50 == 0)
      std::fprintf(stderr, "\rmbfuse_ros_latency_bench: frame %zu/%zu", i + 1, frames.size());
  }
  std::fprintf(stderr, "\n");
  std::this_thread::sleep_for(3s);  // The last frames, and one more diagnostics message.

  std::lock_guard<std::mutex> lock(mutex);
  if (latency_ms.empty())
    throw std::runtime_error("no pose came back (see " + options.work + "/node.log)");
  const mbfuse::SampleSummary summary = mbfuse::Summarize(latency_ms);
  const auto count = [&](const std::string& key) {
    return counts.count(key) ? std::stoll(counts[key]) : 0LL;
  };
  std::printf(
      "%s: %zu frames sent at %.0f Hz, %zu poses; latency ms median %.1f p95 %.1f p99 %.1f max "
      "%.1f; "
      "node: %lld processed, %lld dropped\n",
      opened.name.c_str(),
      frames.size(),
      options.rate_hz,
      latency_ms.size(),
      summary.median,
      summary.p95,
      mbfuse::Percentile(latency_ms, 99),
      summary.max,
      count("frames_processed"),
      count("frames_dropped"));
  if (!options.json.empty()) {
    const nlohmann::json report = {{"sequence", opened.name},
                                   {"frames_sent", frames.size()},
                                   {"rate_hz", options.rate_hz},
                                   {"poses", latency_ms.size()},
                                   {"latency_ms_median", summary.median},
                                   {"latency_ms_p95", summary.p95},
                                   {"latency_ms_p99", mbfuse::Percentile(latency_ms, 99)},
                                   {"latency_ms_max", summary.max},
                                   {"frames_processed", count("frames_processed")},
                                   {"frames_dropped", count("frames_dropped")}};
    std::ofstream(options.json) << report.dump(2) << "\n";
  }
  spinner.stop();
  ros::shutdown();
  return 0;
}

}  // namespace

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  BenchOptions options;
  CLI::App app{"Latency from an image's stamp to mbfuse_node's pose, fed live on its own master."};
  app.add_option("--sequence", options.sequence, "A sequence with its model (as mbfuse_run)")
      ->required();
  app.add_option("--node", options.node, "The mbfuse_node executable")->required();
  app.add_option("--frames", options.frames, "Frames to send")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--rate", options.rate_hz, "Frames per second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--json", options.json, "Also write the numbers here");
  app.add_option("--work", options.work, "Logs of the master and the node")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    return Run(options);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_ros_latency_bench: %s\n", e.what());
    return 1;
  }
} catch (const std::exception& e) {
  std::fprintf(stderr, "mbfuse_ros_latency_bench: %s\n", e.what());
  return 1;
}
