// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mbfuse {

/// A planar polygon of a wireframe model. Vertices are ordered counter-clockwise seen from the side
/// the camera can be on (ViSP's visibility test uses the right-hand normal).
struct PolygonFace {
  std::vector<int> vertices;
  std::string name;  ///< Optional; written as ViSP's `name=...`.
};

/// A polygon (wireframe) model in the model frame M: what ViSP's model-based tracker follows.
struct PolygonModel {
  std::vector<Eigen::Vector3d> points;
  std::vector<PolygonFace> faces;
  /// Free 3D segments that belong to no face (point index pairs).
  std::vector<std::array<int, 2>> lines;

  /// Unit normal of face i by Newell's method (robust for any planar polygon).
  Eigen::Vector3d Normal(size_t i) const;
  /// Area of face i (half the length of Newell's vector).
  double Area(size_t i) const;
  /// Every face edge and free line once, as point index pairs (smaller index first).
  std::vector<std::array<int, 2>> Edges() const;
  /// The same edges as 3D segments in M (for drawing: plots, the viewer).
  std::vector<std::array<Eigen::Vector3d, 2>> EdgeSegments() const;
};

/// Whether a path names a ViSP .cao file (the format ReadCao reads; ViSP also takes .wrl).
bool IsCaoFile(const std::string& path);

/// Throws std::invalid_argument if an index is out of range or a face has fewer than 3 vertices.
void ValidatePolygonModel(const PolygonModel& model, const std::string& where);

/// Writes ViSP's `.cao` V1 format (points, lines, no faces from lines, faces from points, no
/// cylinders, no circles).
void WriteCao(const std::string& path, const PolygonModel& model);
/// Appends `other` to `model`, re-indexing its faces and lines.
void AppendModel(const PolygonModel& other, PolygonModel* model);
/// A range of heights (model frame, z up); unbounded by default.
struct VerticalBand {
  double z_low = -std::numeric_limits<double>::infinity();
  double z_high = std::numeric_limits<double>::infinity();
  [[nodiscard]] bool Contains(double z) const { return z >= z_low && z <= z_high; }
};
/// The faces (and free lines) of `model` whose bounding box comes within radius_m of `center` and
/// overlaps `band` in height, with the points they use (re-indexed, in their order).
PolygonModel PartNear(const PolygonModel& model,
                      const Eigen::Vector3d& center,
                      double radius_m,
                      const VerticalBand& band = {});
/// A bigger building from copies of `model`: `rooms` copies per storey on a grid (the original
/// first, where it is; the others beside it, `gap_m` apart) and `storeys` storeys, each the first
/// `storey_height_m` higher (0: the model's height plus 0.3 m). For scale measurements and tests.
PolygonModel TiledModel(
    const PolygonModel& model, int rooms, int storeys, double gap_m, double storey_height_m);
/// Reads `.cao` V1: points, lines, faces from lines, faces from points, and load("part.cao")
/// sub-models (relative to the file, flattened). Cylinders and circles are rejected with an error
/// naming the file and line, as is anything malformed.
PolygonModel ReadCao(const std::string& path);

/// ViSP's initClick file: the 3D points a user clicks in the first image (metres, frame M).
void WriteVispInitFile(const std::string& path, const std::vector<Eigen::Vector3d>& points);
std::vector<Eigen::Vector3d> ReadVispInitFile(const std::string& path);
/// The matching 2D image positions, one "u v" (pixels: column, row) per line.
void WriteImagePoints(const std::string& path, const std::vector<Eigen::Vector2d>& points);
std::vector<Eigen::Vector2d> ReadImagePoints(const std::string& path);

}  // namespace mbfuse
