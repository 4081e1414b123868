// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include <ros/node_handle.h>

#include "mbfuse/runner/run.h"
#include "measurement_input.h"

namespace mbfuse::ros_bridge {

/// What the node reads from its private parameters (ros/launch/mbfuse.launch documents each).
/// robot_localization's names where they mean the same; config/pipeline.yaml's keys for the rest.
struct NodeParameters {
  enum class Input { kImages, kMeasurements };
  Input input = Input::kImages;
  Frames frames;
  bool publish_tf = true;
  double transform_time_offset_s = 0.0;
  double transform_timeout_s = 0.0;
  /// Absolute poses older than the latest odometry are fused (the smoother's window) when true;
  /// dropped and counted when false.
  bool smooth_lagged_data = true;
  /// Pose of the camera in base_link (the fuser's T_B_C), [x y z qx qy qz qw].
  Pose3 T_B_C;
  /// Frames waiting for the pipeline; a frame beyond this drops the oldest waiting one.
  int queue_size = 2;
  double diagnostics_period_s = 1.0;  ///< Seconds between two /diagnostics messages.
  /// The pipeline (mode, fuser, smoother, odometry, tracker): config/pipeline.yaml's keys, then
  /// the parameters that override them.
  RunOptions run;
  std::string init_file, clicks_file;  ///< For init "points" (default: beside the model).
  Pose3 initial_pose;                  ///< For init "pose": the camera's pose in the map.
  /// Topic names, relative to the node's namespace (remap them, or set them here).
  std::string odom_topic = "odom0", pose_topic = "pose0";
  /// ~imu0: sensor_msgs/Imu's topic; empty (the default): no IMU. With it, ~imu0_calibration (a
  /// Kalibr imu.yaml, as mbfuse_run reads beside a sequence) sets run.pipeline.fuser.imu, and
  /// ~imu0_frame, when not empty, is the only frame_id taken.
  std::string imu_topic;
  std::string imu_frame;
  /// ~print_config: where to write the effective configuration (a config file) at start-up.
  std::string config_out;
};

/// Reads and checks the parameters; throws std::runtime_error naming the parameter and what is
/// wrong (an unknown input or mode, a model that does not exist, a malformed pose).
NodeParameters ReadNodeParameters(const ros::NodeHandle& private_handle);

}  // namespace mbfuse::ros_bridge
