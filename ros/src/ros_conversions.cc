// SPDX-License-Identifier: BSD-3-Clause
#include "ros_conversions.h"

namespace mbfuse::ros_bridge {
namespace {

constexpr int64_t kNsPerSecond = 1'000'000'000;

// Rotates the rotation block of a tangent: blockdiag(I, R).
Matrix6d RotateRotationBlock(const Eigen::Matrix3d& R) {
  Matrix6d J = Matrix6d::Identity();
  J.bottomRightCorner<3, 3>() = R;
  return J;
}

}  // namespace

int64_t ToNanoseconds(const ros::Time& stamp) {
  return static_cast<int64_t>(stamp.sec) * kNsPerSecond + stamp.nsec;
}

ros::Time ToRosTime(int64_t t_ns) {
  ros::Time stamp;
  stamp.sec = static_cast<uint32_t>(t_ns / kNsPerSecond);
  stamp.nsec = static_cast<uint32_t>(t_ns % kNsPerSecond);
  return stamp;
}

Pose3 FromPoseMsg(const geometry_msgs::Pose& msg) {
  Eigen::Quaterniond q(msg.orientation.w, msg.orientation.x, msg.orientation.y, msg.orientation.z);
  q.normalize();
  return Pose3(Eigen::Vector3d(msg.position.x, msg.position.y, msg.position.z), q);
}

geometry_msgs::Pose ToPoseMsg(const Pose3& pose) {
  geometry_msgs::Pose msg;
  msg.position.x = pose.translation().x();
  msg.position.y = pose.translation().y();
  msg.position.z = pose.translation().z();
  msg.orientation.x = pose.rotation().x();
  msg.orientation.y = pose.rotation().y();
  msg.orientation.z = pose.rotation().z();
  msg.orientation.w = pose.rotation().w();
  return msg;
}

Pose3 FromTransformMsg(const geometry_msgs::Transform& msg) {
  geometry_msgs::Pose pose;
  pose.position.x = msg.translation.x;
  pose.position.y = msg.translation.y;
  pose.position.z = msg.translation.z;
  pose.orientation = msg.rotation;
  return FromPoseMsg(pose);
}

geometry_msgs::Transform ToTransformMsg(const Pose3& pose) {
  const geometry_msgs::Pose p = ToPoseMsg(pose);
  geometry_msgs::Transform msg;
  msg.translation.x = p.position.x;
  msg.translation.y = p.position.y;
  msg.translation.z = p.position.z;
  msg.rotation = p.orientation;
  return msg;
}

Matrix6d FromRosCovariance(const RosCovariance& covariance, const Pose3& pose) {
  const Matrix6d ros =
      Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(covariance.data());
  const Matrix6d J = RotateRotationBlock(pose.RotationMatrix().transpose());
  return J * ros * J.transpose();
}

RosCovariance ToRosCovariance(const Matrix6d& covariance, const Pose3& pose) {
  const Matrix6d J = RotateRotationBlock(pose.RotationMatrix());
  const Matrix6d ros = J * covariance * J.transpose();
  RosCovariance out;
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(out.data()) = ros;
  return out;
}

// X = (t, R), X [+] d = (t + dp, R Exp(dtheta)). X^-1 = (-R^T t, R^T) moves, to first order, by
// dp' = -R^T dp - Hat(R^T t) dtheta and dtheta' = -R dtheta.
Matrix6d InverseJacobian(const Pose3& X) {
  const Eigen::Matrix3d R = X.RotationMatrix();
  Matrix6d J = Matrix6d::Zero();
  J.topLeftCorner<3, 3>() = -R.transpose();
  J.topRightCorner<3, 3>() = -Hat<double>(R.transpose() * X.translation());
  J.bottomRightCorner<3, 3>() = -R;
  return J;
}

Matrix6d ConjugatedCovariance(const Pose3& A,
                              const Pose3& X,
                              const Pose3& B,
                              const Matrix6d& covariance_X) {
  // (A X) B: B is constant, A X varies with X through the right factor of A * X.
  const Matrix6d J = ComposeJacobianLeft(A * X, B) * ComposeJacobianRight(A, X);
  return J * covariance_X * J.transpose();
}

}  // namespace mbfuse::ros_bridge
