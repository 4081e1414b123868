// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mbfuse {

/// An indexed triangle mesh (a "TIN"). Triangles are wound counter-clockwise seen from the side
/// their normal points to; for a building model that is the walkable side.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  /// Optional per-triangle label (the synthetic scene's material); empty or one per triangle.
  std::vector<int> labels;

  /// Unit normal of triangle i ((b - a) x (c - a), normalised); zero for a degenerate triangle.
  Eigen::Vector3d Normal(size_t i) const;
  double Area(size_t i) const;
  /// Appends another mesh, re-indexing its triangles.
  void Append(const TriangleMesh& other);
};

/// A point cloud with optional colours (one RGB per point or none).
struct PointCloud {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<uint8_t, 3>> colors;
};

/// Throws std::invalid_argument if an index is out of range, a vertex is not finite or the label
/// count is wrong. `where` names the source in the message.
void ValidateMesh(const TriangleMesh& mesh, const std::string& where);

/// Reads a mesh from PLY (ascii or binary little-endian; polygons are fan-triangulated; a "label"
/// or "material" face property becomes the labels) or OBJ ("v" and "f" lines). Throws
/// std::runtime_error naming the file (and the line for text formats) on missing or garbled input.
TriangleMesh ReadMesh(const std::string& path);
/// Writes binary little-endian PLY with a per-face "label" property when labels are present.
void WritePly(const std::string& path, const TriangleMesh& mesh);
void WriteObj(const std::string& path, const TriangleMesh& mesh);
/// WriteObj for a path ending in .obj, else WritePly.
void WriteMesh(const std::string& path, const TriangleMesh& mesh);

/// Reads the vertices (and red/green/blue if present) of any PLY file as a point cloud.
PointCloud ReadPointCloudPly(const std::string& path);
/// Writes binary little-endian PLY with x y z as float (and colours when present), which
/// CloudCompare and Open3D read.
void WritePointCloudPly(const std::string& path, const PointCloud& cloud);

}  // namespace mbfuse
