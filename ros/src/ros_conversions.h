// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>

#include <boost/array.hpp>
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <ros/time.h>

#include "mbfuse/factors/pose3.h"

namespace mbfuse::ros_bridge {

// Between mbfuse's types and ROS messages (docs/ros.md, "Conventions").
//
// ROS covariances (geometry_msgs/PoseWithCovariance) are 6x6 row-major over
// (x, y, z, rotation about X, rotation about Y, rotation about Z), all about the axes of the
// header's frame (the parent): a perturbation p' = p + dp, R' = Exp(dphi) R. mbfuse's tangent
// (Pose3Manifold) has dp in the parent frame but dtheta in the child frame: R' = R Exp(dtheta).
// So dtheta = R^T dphi, and converting is a rotation of the lower block.

// The type ROS messages hold their covariances in.
using RosCovariance = boost::array<double, 36>;

int64_t ToNanoseconds(const ros::Time& stamp);
ros::Time ToRosTime(int64_t t_ns);

Pose3 FromPoseMsg(const geometry_msgs::Pose& msg);
geometry_msgs::Pose ToPoseMsg(const Pose3& pose);
Pose3 FromTransformMsg(const geometry_msgs::Transform& msg);
geometry_msgs::Transform ToTransformMsg(const Pose3& pose);

/// A ROS covariance of `pose` (header-frame axes) into mbfuse's tangent of the same pose.
Matrix6d FromRosCovariance(const RosCovariance& covariance, const Pose3& pose);
/// mbfuse's tangent covariance of `pose` into ROS's row order and axes.
RosCovariance ToRosCovariance(const Matrix6d& covariance, const Pose3& pose);

/// First-order map of mbfuse tangents under inversion: d(X^-1) = J d(X).
Matrix6d InverseJacobian(const Pose3& X);
/// The covariance of A * X * B for constant A and B, given X's (mbfuse's tangent).
Matrix6d ConjugatedCovariance(const Pose3& A,
                              const Pose3& X,
                              const Pose3& B,
                              const Matrix6d& covariance_X);

}  // namespace mbfuse::ros_bridge
