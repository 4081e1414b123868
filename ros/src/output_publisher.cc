// SPDX-License-Identifier: BSD-3-Clause
#include "output_publisher.h"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>

#include "ros_conversions.h"

namespace mbfuse::ros_bridge {
namespace {

constexpr double kUnknownVariance = 1e6;

}  // namespace

OutputPublisher::OutputPublisher(ros::NodeHandle& nh,
                                 const Frames& frames,
                                 bool publish_tf,
                                 double transform_time_offset_s,
                                 double transform_timeout_s)
    : frames_(frames),
      publish_tf_(publish_tf),
      transform_time_offset_(transform_time_offset_s),
      transform_timeout_(transform_timeout_s) {
  odometry_pub_ = nh.advertise<nav_msgs::Odometry>("odometry/filtered", 20);
  hint_pub_ = nh.advertise<geometry_msgs::TransformStamped>("object_position_hint", 5);
  diagnostics_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 5);
  if (publish_tf_) {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>();
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_);
  }
}

void OutputPublisher::Publish(const PoseEstimate& estimate, const BodyTwist* twist) {
  const ros::Time stamp = ToRosTime(estimate.t_ns);
  nav_msgs::Odometry odometry;
  odometry.header.stamp = stamp;
  odometry.header.frame_id = frames_.map;
  odometry.child_frame_id = frames_.base_link;
  odometry.pose.pose = ToPoseMsg(estimate.T_M_B);
  const RosCovariance covariance = ToRosCovariance(estimate.covariance_body, estimate.T_M_B);
  std::copy(covariance.begin(), covariance.end(), odometry.pose.covariance.begin());
  if (twist != nullptr) {
    odometry.twist.twist.linear.x = twist->linear.x();
    odometry.twist.twist.linear.y = twist->linear.y();
    odometry.twist.twist.linear.z = twist->linear.z();
    odometry.twist.twist.angular.x = twist->angular.x();
    odometry.twist.twist.angular.y = twist->angular.y();
    odometry.twist.twist.angular.z = twist->angular.z();
    // ROS's twist covariance is over [v; w], as BodyTwist's; row-major.
    Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(odometry.twist.covariance.data()) =
        twist->covariance;
  } else {
    for (int i = 0; i < 6; ++i) odometry.twist.covariance[7 * i] = kUnknownVariance;
  }
  odometry_pub_.publish(odometry);

  geometry_msgs::TransformStamped hint;
  hint.header.stamp = stamp;
  hint.header.frame_id = frames_.camera;
  hint.child_frame_id = frames_.map;
  hint.transform = ToTransformMsg(estimate.T_M_C.Inverse());
  hint_pub_.publish(hint);

  if (publish_tf_)
    PublishTransform(estimate);
}

void OutputPublisher::PublishTransform(const PoseEstimate& estimate) {
  const ros::Time stamp = ToRosTime(estimate.t_ns);
  geometry_msgs::TransformStamped transform;
  transform.header.stamp = stamp + transform_time_offset_;
  transform.header.frame_id = frames_.map;
  if (!map_to_odom_ && tf_buffer_->_frameExists(frames_.odom))
    map_to_odom_ = tf_buffer_->canTransform(frames_.odom, frames_.base_link, ros::Time(0));
  if (map_to_odom_) {
    // REP-105: base_link has odom as parent; the map correction goes above it.
    geometry_msgs::TransformStamped T_odom_base;
    try {
      T_odom_base =
          tf_buffer_->lookupTransform(frames_.odom, frames_.base_link, stamp, transform_timeout_);
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(5.0,
                        "mbfuse_node: no %s->%s at the estimate's stamp (%s); map->%s not "
                        "published",
                        frames_.odom.c_str(),
                        frames_.base_link.c_str(),
                        e.what(),
                        frames_.odom.c_str());
      return;
    }
    transform.child_frame_id = frames_.odom;
    transform.transform =
        ToTransformMsg(estimate.T_M_B * FromTransformMsg(T_odom_base.transform).Inverse());
  } else {
    transform.child_frame_id = frames_.base_link;
    transform.transform = ToTransformMsg(estimate.T_M_B);
  }
  broadcaster_.sendTransform(transform);
}

void OutputPublisher::PublishDiagnostics(uint8_t level,
                                         const std::string& message,
                                         const std::map<std::string, std::string>& values) {
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  diagnostic_msgs::DiagnosticStatus status;
  status.level = level;
  status.name = "mbfuse_node: fuser";
  status.hardware_id = frames_.camera;
  status.message = message;
  for (const auto& [key, value] : values) {
    diagnostic_msgs::KeyValue kv;
    kv.key = key;
    kv.value = value;
    status.values.push_back(kv);
  }
  array.status.push_back(status);
  diagnostics_pub_.publish(array);
}

}  // namespace mbfuse::ros_bridge
