// SPDX-License-Identifier: BSD-3-Clause
#include "model_edges.h"

#include <algorithm>

#include <Eigen/QR>

#include "mbfuse/model/model_projection.h"

namespace mbfuse::internal {
namespace {}  // namespace

double VisibleEdgeLength(const PolygonModel& model,
                         const PinholeCamera& camera,
                         double near,
                         const Pose3& T_M_C) {
  double length = 0.0;
  for (const VisibleEdge& e : VisibleEdges(model, camera, near, T_M_C))
    length += (e.b_px - e.a_px).norm();
  return length;
}

Matrix6d EdgeInformation(const PolygonModel& model,
                         const PinholeCamera& camera,
                         double near,
                         double sample_step_px,
                         const Pose3& T_M_C) {
  Matrix6d H = Matrix6d::Zero();
  const Eigen::Matrix3d R_C_M = T_M_C.rotation().toRotationMatrix().transpose();
  for (const VisibleEdge& edge : VisibleEdges(model, camera, near, T_M_C)) {
    const Eigen::Vector3d& a = edge.a_C;
    const Eigen::Vector3d& b = edge.b_C;
    const Eigen::Vector2d& pa = edge.a_px;
    const Eigen::Vector2d& pb = edge.b_px;
    const Eigen::Vector2d d = pb - pa;
    const double length = d.norm();
    if (length < 1.0)
      continue;
    const Eigen::Vector2d n(-d.y() / length, d.x() / length);
    const int samples = std::max(1, static_cast<int>(length / sample_step_px));
    // Sample in the image and lift each sample to the 3D edge (ray-line closest point).
    const Eigen::Vector3d line = b - a;
    for (int i = 0; i < samples; ++i) {
      const Eigen::Vector2d uv = pa + (i + 0.5) / samples * d;
      const Eigen::Vector3d ray = camera.Ray(uv.x(), uv.y());
      // Solve a + s * line ~ t * ray for s (least squares over s, t).
      const Eigen::Matrix<double, 3, 2> A =
          (Eigen::Matrix<double, 3, 2>() << line, -ray).finished();
      const Eigen::Vector2d st = A.colPivHouseholderQr().solve(-a);
      const Eigen::Vector3d P = a + std::clamp(st.x(), 0.0, 1.0) * line;
      if (P.z() <= 1e-3)
        continue;
      Eigen::Matrix<double, 2, 3> J_uv_P;
      J_uv_P << camera.fx / P.z(), 0, -camera.fx * P.x() / (P.z() * P.z()), 0, camera.fy / P.z(),
          -camera.fy * P.y() / (P.z() * P.z());
      Eigen::Matrix<double, 3, 6> J_P_x;  // P_C = R^T (P_M - p): d/dp = -R^T, d/dtheta = [P_C]x.
      J_P_x.leftCols<3>() = -R_C_M;
      J_P_x.rightCols<3>() << 0, -P.z(), P.y(), P.z(), 0, -P.x(), -P.y(), P.x(), 0;
      const Eigen::Matrix<double, 1, 6> J = n.transpose() * J_uv_P * J_P_x;
      H += J.transpose() * J;
    }
  }
  return H;
}

}  // namespace mbfuse::internal
