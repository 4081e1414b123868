// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model/model_projection.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <utility>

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

/// Each stretch of the given 3D segments once: collinear segments that overlap or touch become
/// one (a door's edges on its wall's outline, a floor's outline under the walls), so no stretch of
/// image edge counts twice in an information matrix or a visible length. Lines are looked up by
/// their direction (sign fixed) and foot point from the origin, rounded to 1e-6: O(n log n) per
/// call (a pairwise search cost 7 ms for 3,600 faces). Rounding noise across a key boundary, which
/// is rare, leaves two copies of a line, as without the merge.
std::vector<std::array<Eigen::Vector3d, 2>> MergeCollinear(
    const std::vector<std::array<Eigen::Vector3d, 2>>& segments) {
  constexpr double kTolerance = 1e-6;
  struct Line {
    Eigen::Vector3d origin;
    Eigen::Vector3d direction;
    std::vector<std::pair<double, double>> intervals;
  };
  std::vector<Line> lines;
  std::map<std::array<int64_t, 6>, size_t> line_index;
  for (const auto& [a, b] : segments) {
    const double length = (b - a).norm();
    if (length < kTolerance)
      continue;
    Eigen::Vector3d d = (b - a) / length;
    int largest;
    d.cwiseAbs().maxCoeff(&largest);
    if (d[largest] < 0.0)
      d = -d;
    const Eigen::Vector3d foot = a - a.dot(d) * d;
    std::array<int64_t, 6> key;
    for (int i = 0; i < 3; ++i) {
      key[i] = std::llround(d[i] / kTolerance);
      key[3 + i] = std::llround(foot[i] / kTolerance);
    }
    const auto [it, added] = line_index.emplace(key, lines.size());
    if (added)
      lines.push_back({foot, d, {}});
    Line& line = lines[it->second];
    const double s = (a - line.origin).dot(line.direction);
    const double t = (b - line.origin).dot(line.direction);
    line.intervals.push_back({std::min(s, t), std::max(s, t)});
  }
  std::vector<std::array<Eigen::Vector3d, 2>> merged;
  for (Line& line : lines) {
    std::sort(line.intervals.begin(), line.intervals.end());
    std::pair<double, double> current = line.intervals.front();
    auto emit = [&](const std::pair<double, double>& i) {
      merged.push_back(
          {line.origin + i.first * line.direction, line.origin + i.second * line.direction});
    };
    for (size_t k = 1; k < line.intervals.size(); ++k) {
      if (line.intervals[k].first <= current.second + kTolerance) {
        current.second = std::max(current.second, line.intervals[k].second);
      } else {
        emit(current);
        current = line.intervals[k];
      }
    }
    emit(current);
  }
  return merged;
}

// Whether every corner lies beyond one plane bounding the view: the near plane, or a plane
// through the camera centre and an image border (a pixel wider, so that what the clip keeps is
// never left out). The face, their convex hull, is then wholly outside.
bool OutOfView(const PolygonModel& model,
               const std::vector<int>& vertices,
               const PinholeCamera& camera,
               double near,
               const Pose3& T_C_M) {
  bool all_near = true, all_left = true, all_right = true, all_top = true, all_bottom = true;
  const double right = camera.width, bottom = camera.height;  // A pixel past the last ones.
  for (const int i : vertices) {
    const Eigen::Vector3d p = T_C_M * model.points[static_cast<size_t>(i)];
    // u = fx x / z + cx lies left of -1 where fx x + (cx + 1) z < 0 (for z > 0), and so on.
    all_near = all_near && p.z() < near;
    all_left = all_left && camera.fx * p.x() + (camera.cx + 1.0) * p.z() < 0.0;
    all_right = all_right && camera.fx * p.x() + (camera.cx - right) * p.z() > 0.0;
    all_top = all_top && camera.fy * p.y() + (camera.cy + 1.0) * p.z() < 0.0;
    all_bottom = all_bottom && camera.fy * p.y() + (camera.cy - bottom) * p.z() > 0.0;
  }
  return all_near || all_left || all_right || all_top || all_bottom;
}

}  // namespace

std::vector<VisibleEdge> VisibleEdges(const PolygonModel& model,
                                      const PinholeCamera& camera,
                                      double near,
                                      const Pose3& T_M_C,
                                      bool skip_faces_out_of_view) {
  const Pose3 T_C_M = T_M_C.Inverse();
  std::vector<std::array<Eigen::Vector3d, 2>> segments_M;
  size_t corners = 0;
  for (const PolygonFace& face : model.faces) corners += face.vertices.size();
  segments_M.reserve(corners);
  for (size_t f = 0; f < model.faces.size(); ++f) {
    const auto& vertices = model.faces[f].vertices;
    const Eigen::Vector3d& p0 = model.points[vertices[0]];
    if (model.Normal(f).dot(T_M_C.translation() - p0) <= 0.0)
      continue;  // Seen from behind.
    if (skip_faces_out_of_view && OutOfView(model, vertices, camera, near, T_C_M))
      continue;
    for (size_t k = 0; k < vertices.size(); ++k) {
      segments_M.push_back(
          {model.points[vertices[k]], model.points[vertices[(k + 1) % vertices.size()]]});
    }
  }
  std::vector<VisibleEdge> edges;
  for (const auto& [a_M, b_M] : MergeCollinear(segments_M)) {
    Eigen::Vector3d a = T_C_M.rotation() * a_M + T_C_M.translation();
    Eigen::Vector3d b = T_C_M.rotation() * b_M + T_C_M.translation();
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
  return edges;
}

}  // namespace mbfuse
