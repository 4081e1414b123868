// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <limits>
#include <memory>

#include <Eigen/Core>

#include "mbfuse/geometry/triangle_mesh.h"

namespace mbfuse {

/// The nearest ray hit: distance along the (unnormalised) direction, triangle, barycentrics.
struct RayHit {
  bool hit = false;
  double distance = 0.0;  ///< t such that the hit point is origin + t * direction.
  int triangle = -1;
  double u = 0.0;  ///< Barycentric weight of vertex 1 (vertex 2 gets v, vertex 0 gets 1 - u - v).
  double v = 0.0;
};

/// The closest point of the mesh to a query point (on a face, an edge or a vertex).
struct ClosestPoint {
  bool found = false;
  double distance = std::numeric_limits<double>::infinity();
  int triangle = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

/// Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p,
                                       const Eigen::Vector3d& a,
                                       const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c);

/// One bounding-volume hierarchy (Embree) over a mesh's triangles that answers both ray casts (the
/// renderer) and closest-point queries (cloud-to-mesh distance). Built once; queries are const and
/// safe to run from several threads. The mesh is copied (Embree works in single precision; the
/// closest-point distance is then recomputed in double precision from the copy).
class TriangleIndex {
 public:
  explicit TriangleIndex(const TriangleMesh& mesh);
  ~TriangleIndex();
  TriangleIndex(const TriangleIndex&) = delete;
  TriangleIndex& operator=(const TriangleIndex&) = delete;

  RayHit Intersect(const Eigen::Vector3d& origin,
                   const Eigen::Vector3d& direction,
                   double max_distance = std::numeric_limits<double>::infinity()) const;

  /// Casts 8 rays from one origin (directions given column-wise); out-of-range lanes are masked by
  /// `count` (1..8). Several times faster than 8 single casts for coherent camera rays.
  void Intersect8(const Eigen::Vector3d& origin,
                  const Eigen::Matrix<double, 3, 8>& directions,
                  int count,
                  double max_distance,
                  RayHit hits[8]) const;

  /// The closest point within max_distance (not found if none is that close).
  ClosestPoint Closest(const Eigen::Vector3d& p,
                       double max_distance = std::numeric_limits<double>::infinity()) const;

  const TriangleMesh& mesh() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mbfuse
