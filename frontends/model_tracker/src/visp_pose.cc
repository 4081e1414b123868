// SPDX-License-Identifier: BSD-3-Clause
#include "visp_pose.h"

#include <cmath>

namespace mbfuse {

vpHomogeneousMatrix ToVisp(const Pose3& T) {
  vpHomogeneousMatrix M;
  const Eigen::Matrix3d R = T.rotation().toRotationMatrix();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) M[r][c] = R(r, c);
    M[r][3] = T.translation()[r];
  }
  return M;
}

Pose3 FromVisp(const vpHomogeneousMatrix& M) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = M[r][c];
    t[r] = M[r][3];
  }
  return Pose3(t, Eigen::Quaterniond(R).normalized());
}

bool IsFinite(const vpHomogeneousMatrix& M) {
  for (unsigned r = 0; r < 4; ++r) {
    for (unsigned c = 0; c < 4; ++c) {
      if (!std::isfinite(M[r][c]))
        return false;
    }
  }
  return true;
}

}  // namespace mbfuse
