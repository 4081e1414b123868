// SPDX-License-Identifier: BSD-3-Clause
#include "measurement_input.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "mbfuse/factors/sqrt_information.h"
#include "ros_conversions.h"

namespace mbfuse::ros_bridge {
namespace {

template <typename Range>
bool Finite(const Range& values) {
  return std::all_of(
      std::begin(values), std::end(values), [](double v) { return std::isfinite(v); });
}

bool AllFinite(const geometry_msgs::Pose& pose, const RosCovariance& covariance) {
  const double values[] = {pose.position.x,
                           pose.position.y,
                           pose.position.z,
                           pose.orientation.x,
                           pose.orientation.y,
                           pose.orientation.z,
                           pose.orientation.w};
  const double norm = std::abs(pose.orientation.x) + std::abs(pose.orientation.y) +
                      std::abs(pose.orientation.z) + std::abs(pose.orientation.w);
  return Finite(values) && norm > 0.0 && Finite(covariance);
}

bool HasTwistCovariance(const nav_msgs::Odometry& msg) {
  for (int i = 0; i < 6; ++i) {
    if (msg.twist.covariance[7 * i] != 0.0)
      return true;
  }
  return false;
}

bool IsValid(const Matrix6d& covariance) {
  std::string why;
  return IsValidCovariance(covariance, &why);
}

}  // namespace

DifferentialOdometry::DifferentialOdometry(Frames frames, const Pose3& T_B_C)
    : frames_(std::move(frames)), T_B_C_(T_B_C) {}

DifferentialOdometry::Result DifferentialOdometry::Add(const nav_msgs::Odometry& msg) {
  Result result;
  if (msg.child_frame_id != frames_.base_link && msg.child_frame_id != frames_.camera) {
    result.rejected = reject::kUnknownFrame;
    return result;
  }
  if (!AllFinite(msg.pose.pose, msg.pose.covariance) || !Finite(msg.twist.covariance)) {
    result.rejected = reject::kNotFinite;
    return result;
  }
  if (!previous_) {
    previous_ = msg;
    return result;
  }
  if (msg.header.stamp <= previous_->header.stamp) {
    result.rejected = reject::kStampNotIncreasing;
    return result;
  }
  const Pose3 T_O_i = FromPoseMsg(previous_->pose.pose);
  const Pose3 T_O_j = FromPoseMsg(msg.pose.pose);
  const Pose3 T_i_O = T_O_i.Inverse();
  const Pose3 T_i_j = T_i_O * T_O_j;
  Matrix6d covariance;
  if (HasTwistCovariance(msg)) {
    const double dt = (msg.header.stamp - previous_->header.stamp).toSec();
    covariance = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(
                     msg.twist.covariance.data()) *
                 (dt * dt);
  } else {
    const Matrix6d cov_i = FromRosCovariance(previous_->pose.covariance, T_O_i);
    const Matrix6d cov_j = FromRosCovariance(msg.pose.covariance, T_O_j);
    const Matrix6d J_i = ComposeJacobianLeft(T_i_O, T_O_j) * InverseJacobian(T_O_i);
    const Matrix6d J_j = ComposeJacobianRight(T_i_O, T_O_j);
    covariance = J_i * cov_i * J_i.transpose() + J_j * cov_j * J_j.transpose();
  }
  // Odometry of the camera itself needs no extrinsic.
  const bool of_camera = msg.child_frame_id == frames_.camera;
  if (!of_camera)
    covariance = ConjugatedCovariance(T_B_C_.Inverse(), T_i_j, T_B_C_, covariance);
  covariance = 0.5 * (covariance + covariance.transpose()).eval();
  if (!IsValid(covariance)) {
    result.rejected = reject::kBadCovariance;
    return result;
  }
  RelativePose relative;
  relative.t_from_ns = ToNanoseconds(previous_->header.stamp);
  relative.t_to_ns = ToNanoseconds(msg.header.stamp);
  relative.T_from_to = of_camera ? T_i_j : T_B_C_.Inverse() * T_i_j * T_B_C_;
  relative.covariance = covariance;
  result.relative = relative;
  previous_ = msg;
  return result;
}

AbsoluteResult ToAbsolutePose(const geometry_msgs::PoseWithCovarianceStamped& msg,
                              const Frames& frames,
                              const Pose3& T_B_C) {
  AbsoluteResult result;
  const bool of_base_in_map = msg.header.frame_id == frames.map;
  const bool of_map_in_camera = msg.header.frame_id == frames.camera;
  if (!of_base_in_map && !of_map_in_camera) {
    result.rejected = reject::kUnknownFrame;
    return result;
  }
  if (!AllFinite(msg.pose.pose, msg.pose.covariance)) {
    result.rejected = reject::kNotFinite;
    return result;
  }
  const Pose3 pose = FromPoseMsg(msg.pose.pose);
  const Matrix6d covariance = FromRosCovariance(msg.pose.covariance, pose);
  if (!IsValid(covariance)) {
    result.rejected = reject::kBadCovariance;
    return result;
  }
  AbsolutePose absolute;
  absolute.t_ns = ToNanoseconds(msg.header.stamp);
  if (of_base_in_map) {
    absolute.T_M_C = pose * T_B_C;
    absolute.covariance = ConjugatedCovariance(Pose3(), pose, T_B_C, covariance);
  } else {
    absolute.T_M_C = pose.Inverse();
    const Matrix6d J = InverseJacobian(pose);
    absolute.covariance = J * covariance * J.transpose();
  }
  absolute.covariance = 0.5 * (absolute.covariance + absolute.covariance.transpose()).eval();
  result.pose = absolute;
  return result;
}

}  // namespace mbfuse::ros_bridge
