// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <map>
#include <memory>
#include <string>

#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "imu_input.h"
#include "mbfuse/estimator/types.h"
#include "measurement_input.h"

namespace mbfuse::ros_bridge {

/// What the node publishes for each estimate (docs/ros.md, "Topics"):
///  - nav_msgs/Odometry on odometry/filtered: the pose of base_link in the map with its
///    covariance (ROS's row order and axes). The fuser estimates no velocity: the twist is zero
///    with a covariance of 1e6 on its diagonal, so whoever fuses it gives it no weight;
///  - TF after REP-105: map->odom when someone else publishes odom->base_link, else
///    map->base_link;
///  - the prediction for a ViSP tracker (visp_tracker's object_position_hint): the pose of the
///    map in the camera frame, as geometry_msgs/TransformStamped;
///  - diagnostic_msgs on /diagnostics: the counts the node keeps.
class OutputPublisher {
 public:
  OutputPublisher(ros::NodeHandle& nh,
                  const Frames& frames,
                  bool publish_tf,
                  double transform_time_offset_s,
                  double transform_timeout_s);

  /// odometry/filtered (with `twist` in base_link where there is one, else a zero twist of
  /// unknown, 1e6, variance), object_position_hint and TF.
  void Publish(const PoseEstimate& estimate, const BodyTwist* twist = nullptr);
  /// `level`: diagnostic_msgs::DiagnosticStatus's OK, WARN or ERROR.
  void PublishDiagnostics(uint8_t level,
                          const std::string& message,
                          const std::map<std::string, std::string>& values);
  /// Whether TF goes to odom (someone publishes odom->base_link).
  bool publishes_map_to_odom() const { return map_to_odom_; }

 private:
  void PublishTransform(const PoseEstimate& estimate);

  Frames frames_;
  bool publish_tf_;
  ros::Duration transform_time_offset_, transform_timeout_;
  ros::Publisher odometry_pub_, hint_pub_, diagnostics_pub_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  tf2_ros::TransformBroadcaster broadcaster_;
  bool map_to_odom_ = false;  // Once odom->base_link was seen, base_link keeps that parent.
};

}  // namespace mbfuse::ros_bridge
