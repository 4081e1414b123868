// SPDX-License-Identifier: BSD-3-Clause
// mbfuse_to_bag: writes any sequence mbfuse_run reads (a TUM folder, Castle-simu, an .oni file)
// into a rosbag that mbfuse_node (or anything else) can replay: colour, registered depth and
// camera info as openni2_launch names them, the IMU's readings (imu.txt beside the sequence) as
// sensor_msgs/Imu, and the ground truth as TF (docs/ros.md).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <rosbag/bag.h>
#include <tf2_msgs/TFMessage.h>

#include "image_input.h"
#include "imu_input.h"
#include "mbfuse/io/imu_file.h"
#include "mbfuse/runner/sequence_source.h"
#include "ros_conversions.h"

namespace {

struct BagOptions {
  std::string sequence, out;
  std::string ns = "/camera";
  std::string camera_frame = "camera_rgb_optical_frame";
  std::string map_frame = "map";
  std::string truth_frame = "camera_groundtruth";
  std::string imu_topic = "/imu/data";
  std::string imu_frame = "imu_link";
  int max_frames = 0;
  bool quiet = false;
  /// Added to every stamp [s]; negative: automatic (see main's --time-offset).
  double time_offset_s = -1.0;
};

// ROS takes stamp 0 for "the latest" (TF) and a bag refuses it: mbfuse_gen's sequences, which
// start at 0, move to this epoch (2001-09-09), far from any real recording's stamps.
constexpr int64_t kSyntheticEpochNs = 1'000'000'000LL * 1'000'000'000LL;
constexpr int64_t kNsPerSecond = 1'000'000'000;

// imu.txt's readings from a little before the first frame to a little after the last (the steps
// at both ends need one), on the IMU's clock moved by the same offset. Returns how many.
int WriteImu(const BagOptions& options,
             int64_t first_ns,
             int64_t last_ns,
             int64_t offset_ns,
             rosbag::Bag* bag) {
  const std::filesystem::path path = std::filesystem::path(options.sequence) / "imu.txt";
  if (!std::filesystem::is_directory(options.sequence) || !std::filesystem::exists(path))
    return 0;
  constexpr int64_t kMarginNs = 100'000'000;
  int written = 0;
  for (const mbfuse::ImuSample& reading : mbfuse::ReadImuCsv(path.string())) {
    if (reading.t_ns < first_ns - kMarginNs || reading.t_ns > last_ns + kMarginNs)
      continue;
    mbfuse::ImuSample moved = reading;
    moved.t_ns += offset_ns;
    const sensor_msgs::Imu msg = mbfuse::ros_bridge::ToImuMsg(moved, options.imu_frame);
    bag->write(options.imu_topic, msg.header.stamp, msg);
    ++written;
  }
  return written;
}

// Returns the number of frames written.
int WriteBag(const BagOptions& options) {
  using mbfuse::ros_bridge::ToRosTime;
  mbfuse::OpenedSequence opened = mbfuse::OpenSequence(options.sequence);
  mbfuse::FrameSource& source = *opened.source;
  rosbag::Bag bag(options.out, rosbag::bagmode::Write);
  sensor_msgs::CameraInfo info = mbfuse::ros_bridge::ToCameraInfo(source.camera());
  info.header.frame_id = options.camera_frame;
  const int length = source.size();
  const int total = options.max_frames > 0 && (length < 0 || options.max_frames < length)
                        ? options.max_frames
                        : length;
  int written = 0, skipped = 0;
  int64_t first_ns = -1, last_ns = -1;
  int64_t offset_ns = options.time_offset_s >= 0
                          ? static_cast<int64_t>(std::llround(options.time_offset_s * 1e9))
                          : -1;
  for (int i = 0; total < 0 || i < total; ++i) {
    mbfuse::FrameResult read = source.Next();
    if (read.status == mbfuse::FrameStatus::kEnd)
      break;
    if (read.status == mbfuse::FrameStatus::kSkipped) {
      ++skipped;
      std::fprintf(stderr, "\nmbfuse_to_bag: frame %d skipped: %s\n", i, read.message.c_str());
      continue;
    }
    if (offset_ns < 0)
      offset_ns = read.frame.t_ns < kNsPerSecond ? kSyntheticEpochNs : 0;
    const ros::Time stamp = ToRosTime(read.frame.t_ns + offset_ns);
    sensor_msgs::Image color = mbfuse::ros_bridge::ToColorImage(read.frame);
    sensor_msgs::Image depth = mbfuse::ros_bridge::ToDepthImage(read.frame);
    color.header.frame_id = depth.header.frame_id = options.camera_frame;
    color.header.stamp = depth.header.stamp = info.header.stamp = stamp;
    bag.write(options.ns + "/rgb/image_rect_color", stamp, color);
    bag.write(options.ns + "/depth_registered/image_raw", stamp, depth);
    bag.write(options.ns + "/rgb/camera_info", stamp, info);
    first_ns = first_ns < 0 ? read.frame.t_ns : first_ns;
    last_ns = read.frame.t_ns;
    ++written;
    if (!options.quiet && (written % 50 == 0 || written == total))
      std::fprintf(stderr, "\rmbfuse_to_bag: frame %d/%d", written, total);
  }
  if (!options.quiet)
    std::fprintf(stderr, "\n");
  // The ground truth over the frames written, as TF at its own stamps.
  int truth = 0;
  for (const mbfuse::StampedPose& pose : source.groundtruth()) {
    if (pose.t_ns < first_ns || pose.t_ns > last_ns)
      continue;
    geometry_msgs::TransformStamped transform;
    transform.header.stamp = ToRosTime(pose.t_ns + offset_ns);
    transform.header.frame_id = options.map_frame;
    transform.child_frame_id = options.truth_frame;
    transform.transform = mbfuse::ros_bridge::ToTransformMsg(pose.T_M_C);
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(transform);
    bag.write("/tf", transform.header.stamp, tf);
    ++truth;
  }
  const int readings =
      written > 0 ? WriteImu(options, first_ns, last_ns, std::max<int64_t>(offset_ns, 0), &bag) : 0;
  bag.close();
  offset_ns = std::max<int64_t>(offset_ns, 0);
  std::printf(
      "%s: %d frames (%d skipped), %d IMU readings on %s, %d ground-truth poses as %s->%s, "
      "stamps + %lld.%09lld s, in %s\n",
      opened.name.c_str(),
      written,
      skipped,
      readings,
      options.imu_topic.c_str(),
      truth,
      options.map_frame.c_str(),
      options.truth_frame.c_str(),
      static_cast<long long>(offset_ns / kNsPerSecond),
      static_cast<long long>(offset_ns % kNsPerSecond),
      options.out.c_str());
  return written;
}

}  // namespace

// Whatever the body did not catch (option set-up, allocation) ends the run with its reason.
int main(int argc, char** argv) try {
  BagOptions options;
  CLI::App app{"Write a sequence (" + std::string(mbfuse::SequenceKinds()) +
               ") into a rosbag for mbfuse_node."};
  app.add_option("sequence", options.sequence, "The sequence")->required();
  app.add_option("bag", options.out, "The bag to write (overwritten)")->required();
  app.add_option("--namespace", options.ns, "Topic namespace (openni2_launch's camera)")
      ->capture_default_str();
  app.add_option("--camera-frame", options.camera_frame, "frame_id of the images")
      ->capture_default_str();
  app.add_option("--map-frame", options.map_frame, "Parent frame of the ground truth")
      ->capture_default_str();
  app.add_option("--truth-frame", options.truth_frame, "Child frame of the ground truth")
      ->capture_default_str();
  app.add_option("--imu-topic", options.imu_topic, "Topic of imu.txt's readings, if there")
      ->capture_default_str();
  app.add_option("--imu-frame", options.imu_frame, "frame_id of the IMU's readings")
      ->capture_default_str();
  app.add_option("--max-frames", options.max_frames, "Frames to write (0: all)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--time-offset",
                 options.time_offset_s,
                 "Seconds added to every stamp (default: 1e9 if the sequence starts before 1 s, "
                 "as mbfuse_gen's do, since ROS reads stamp 0 as 'latest'; else 0)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--quiet", options.quiet, "No progress line");
  CLI11_PARSE(app, argc, argv);
  try {
    if (WriteBag(options) == 0) {
      std::fprintf(
          stderr, "mbfuse_to_bag: no frame could be read from %s\n", options.sequence.c_str());
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mbfuse_to_bag: %s\n", e.what());
    return 1;
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "mbfuse_to_bag: %s\n", e.what());
  return 1;
}
