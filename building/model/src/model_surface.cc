// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model/model_surface.h"

#include <cmath>
#include <stdexcept>

namespace mbfuse {
namespace {

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

bool InTriangle(const Eigen::Vector2d& p,
                const Eigen::Vector2d& a,
                const Eigen::Vector2d& b,
                const Eigen::Vector2d& c) {
  // Counter-clockwise a, b, c; points on the boundary count as inside, so that an ear never has
  // another vertex of the polygon on its edge.
  return Cross(a, b, p) >= 0.0 && Cross(b, c, p) >= 0.0 && Cross(c, a, p) >= 0.0;
}

}  // namespace

std::vector<std::array<int, 3>> TriangulatePolygon(const std::vector<Eigen::Vector2d>& polygon) {
  std::vector<std::array<int, 3>> triangles;
  const int n = static_cast<int>(polygon.size());
  if (n < 3)
    return triangles;
  double area = 0.0;
  for (int i = 0; i < n; ++i)
    area += Cross(Eigen::Vector2d::Zero(), polygon[i], polygon[(i + 1) % n]);
  std::vector<int> ring;
  ring.reserve(polygon.size());
  for (int i = 0; i < n; ++i) ring.push_back(area >= 0.0 ? i : n - 1 - i);  // Counter-clockwise.
  double scale = 0.0;
  for (const Eigen::Vector2d& p : polygon) scale = std::max(scale, p.cwiseAbs().maxCoeff());
  const double eps = 1e-12 * std::max(1.0, scale * scale);
  while (ring.size() > 3) {
    const int m = static_cast<int>(ring.size());
    bool clipped = false;
    for (int i = 0; i < m && !clipped; ++i) {
      const int ia = ring[(i + m - 1) % m], ib = ring[i], ic = ring[(i + 1) % m];
      const Eigen::Vector2d &a = polygon[ia], &b = polygon[ib], &c = polygon[ic];
      const double turn = Cross(a, b, c);
      if (std::abs(turn) <= eps) {  // A straight-through vertex: drop it, it adds no area.
        ring.erase(ring.begin() + i);
        clipped = true;
        break;
      }
      if (turn < 0.0)
        continue;  // Reflex.
      bool empty = true;
      for (int k = 0; k < m && empty; ++k) {
        const int ik = ring[k];
        const Eigen::Vector2d& p = polygon[ik];
        if (ik == ia || ik == ib || ik == ic || p == a || p == b || p == c)
          continue;
        empty = !InTriangle(p, a, b, c);
      }
      if (!empty)
        continue;
      triangles.push_back({ia, ib, ic});
      ring.erase(ring.begin() + i);
      clipped = true;
    }
    if (!clipped) {
      // Not simple (self-touching) or numerically stuck: fan the rest rather than lose it.
      for (int i = 1; i + 1 < static_cast<int>(ring.size()); ++i)
        triangles.push_back({ring[0], ring[i], ring[i + 1]});
      return triangles;
    }
  }
  if (std::abs(Cross(polygon[ring[0]], polygon[ring[1]], polygon[ring[2]])) > eps)
    triangles.push_back({ring[0], ring[1], ring[2]});
  return triangles;
}

ModelSurface::ModelSurface(const PolygonModel& model) {
  ValidatePolygonModel(model, "ModelSurface");
  TriangleMesh mesh;
  mesh.vertices = model.points;
  for (size_t f = 0; f < model.faces.size(); ++f) {
    const Eigen::Vector3d n = model.Normal(f);
    const Eigen::Vector3d& origin = model.points[static_cast<size_t>(model.faces[f].vertices[0])];
    normals_.push_back(n);
    offsets_.push_back(n.dot(origin));
    if (!(n.squaredNorm() > 0.5))
      continue;  // No area.
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d v = n.cross(u);
    std::vector<Eigen::Vector2d> flat;
    for (const int i : model.faces[f].vertices) {
      const Eigen::Vector3d d = model.points[static_cast<size_t>(i)] - origin;
      flat.emplace_back(d.dot(u), d.dot(v));
    }
    for (const std::array<int, 3>& t : TriangulatePolygon(flat)) {
      const std::vector<int>& ids = model.faces[f].vertices;
      mesh.triangles.push_back({ids[static_cast<size_t>(t[0])],
                                ids[static_cast<size_t>(t[1])],
                                ids[static_cast<size_t>(t[2])]});
      face_of_triangle_.push_back(static_cast<int>(f));
    }
  }
  if (mesh.triangles.empty())
    throw std::invalid_argument("ModelSurface: the model has no face with an area");
  index_ = std::make_unique<TriangleIndex>(mesh);
}

ModelSurface::~ModelSurface() = default;

}  // namespace mbfuse
