// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mbfuse/geometry/triangle_index.h"
#include "mbfuse/model/polygon_model.h"

namespace mbfuse {

/// A polygon model's faces as triangles in one Embree index, for casting camera rays at the model:
/// which face a pixel sees from a pose, and how far away it is. Faces may be concave (a wall around
/// its door openings); they are split by ear clipping in their own plane.
class ModelSurface {
 public:
  /// Throws std::invalid_argument if the model is invalid or has no face with an area.
  explicit ModelSurface(const PolygonModel& model);
  ~ModelSurface();
  ModelSurface(const ModelSurface&) = delete;
  ModelSurface& operator=(const ModelSurface&) = delete;

  const TriangleIndex& index() const { return *index_; }
  int faces() const { return static_cast<int>(normals_.size()); }
  /// The model face a triangle of index().mesh() belongs to.
  int FaceOf(int triangle) const { return face_of_triangle_[static_cast<size_t>(triangle)]; }
  /// Unit normal n and offset d of face i's plane: n . x = d for x on it (n as
  /// PolygonModel::Normal).
  const Eigen::Vector3d& FaceNormal(int face) const { return normals_[static_cast<size_t>(face)]; }
  double FaceOffset(int face) const { return offsets_[static_cast<size_t>(face)]; }

 private:
  std::vector<int> face_of_triangle_;
  std::vector<Eigen::Vector3d> normals_;
  std::vector<double> offsets_;
  std::unique_ptr<TriangleIndex> index_;
};

/// Triangles (indices into `polygon`) covering a simple planar polygon given in its plane's 2D
/// coordinates, counter-clockwise or clockwise, convex or not (ear clipping).
std::vector<std::array<int, 3>> TriangulatePolygon(const std::vector<Eigen::Vector2d>& polygon);

}  // namespace mbfuse
