// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/evaluation/alignment.h"

#include <stdexcept>

#include <Eigen/Geometry>

namespace mbfuse {

Pose3 AlignRigid(const std::vector<StampedPose>& estimate, const std::vector<StampedPose>& truth) {
  if (estimate.size() != truth.size())
    throw std::invalid_argument("AlignRigid: the estimate and truth lists differ in length");
  if (estimate.size() < 3)
    throw std::invalid_argument("AlignRigid: needs at least 3 pose pairs");
  Eigen::Matrix3Xd from(3, estimate.size()), to(3, truth.size());
  for (size_t i = 0; i < estimate.size(); ++i) {
    from.col(static_cast<Eigen::Index>(i)) = estimate[i].T_M_C.translation();
    to.col(static_cast<Eigen::Index>(i)) = truth[i].T_M_C.translation();
  }
  const Eigen::Matrix4d S = Eigen::umeyama(from, to, /*with_scaling=*/false);
  return Pose3(S.topRightCorner<3, 1>(),
               Eigen::Quaterniond(Eigen::Matrix3d(S.topLeftCorner<3, 3>())).normalized());
}

std::vector<StampedPose> Transformed(const Pose3& T, std::vector<StampedPose> poses) {
  // T * (t + dp, R Exp(dtheta)) = (T t + R_T dp, R_T R Exp(dtheta)): the position part of the
  // tangent (parent frame, docs/conventions.md) turns with T, the rotation part (child frame)
  // does not.
  Matrix6d J = Matrix6d::Identity();
  J.topLeftCorner<3, 3>() = T.rotation().toRotationMatrix();
  for (StampedPose& pose : poses) {
    pose.T_M_C = T * pose.T_M_C;
    pose.covariance = J * pose.covariance * J.transpose();
  }
  return poses;
}

}  // namespace mbfuse
