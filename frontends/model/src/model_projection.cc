// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model/model_projection.h"

#include <algorithm>

namespace mbfuse {
namespace {

/// Clips the segment a-b (pixels) to the image rectangle (Liang-Barsky); false if nothing is left.
bool ClipToImage(Eigen::Vector2d* a, Eigen::Vector2d* b, double width, double height) {
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d d = *b - *a;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a->x(), width - 1 - a->x(), a->y(), height - 1 - a->y()};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0)
        return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
  }
  if (t0 > t1)
    return false;
  const Eigen::Vector2d start = *a;
  *a = start + t0 * d;
  *b = start + t1 * d;
  return true;
}

/// Calls visit(a_C, b_C, pa, pb) for every edge of a face turned towards the camera, clipped at
/// the near plane (3D, camera frame) and to the image (pixels); occlusion ignored. Computed here,
/// not by ViSP, because ViSP's getModelForDisplay reuses the scanline z-buffer of the last
/// tracked pose (measured: 0 px of model at the next frame's true pose).
}  // namespace

std::vector<VisibleEdge> VisibleEdges(const PolygonModel& model,
                                      const PinholeCamera& camera,
                                      double near,
                                      const Pose3& T_M_C) {
  std::vector<VisibleEdge> edges;
  const Pose3 T_C_M = T_M_C.Inverse();
  for (size_t f = 0; f < model.faces.size(); ++f) {
    const auto& vertices = model.faces[f].vertices;
    const Eigen::Vector3d& p0 = model.points[vertices[0]];
    if (model.Normal(f).dot(T_M_C.translation() - p0) <= 0.0)
      continue;  // Seen from behind.
    for (size_t k = 0; k < vertices.size(); ++k) {
      Eigen::Vector3d a = T_C_M.rotation() * model.points[vertices[k]] + T_C_M.translation();
      Eigen::Vector3d b = T_C_M.rotation() * model.points[vertices[(k + 1) % vertices.size()]] +
                          T_C_M.translation();
      if (a.z() < near && b.z() < near)
        continue;
      if (a.z() < near)
        a = a + (near - a.z()) / (b.z() - a.z()) * (b - a);
      if (b.z() < near)
        b = b + (near - b.z()) / (a.z() - b.z()) * (a - b);
      Eigen::Vector2d pa = camera.Project(a);
      Eigen::Vector2d pb = camera.Project(b);
      if (!ClipToImage(&pa, &pb, camera.width, camera.height))
        continue;
      edges.push_back({a, b, pa, pb});
    }
  }
  return edges;
}

}  // namespace mbfuse
