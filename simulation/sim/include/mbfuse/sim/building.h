// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mbfuse/geometry/triangle_mesh.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/model_import/import_building.h"

namespace mbfuse {

/// Surface materials of the synthetic building; the triangle labels of its mesh.
enum class Material : int {
  kWall = 0,
  kFloor = 1,
  kCeiling = 2,
  kDoorLeaf = 3,
  kDoorFrame = 4,  ///< Jambs and head of a door recess.
  kSill = 5,       ///< Floor of a door recess (dark, so the opening's bottom edge shows).
  kPlainWall = 6,  ///< The feature-poor stretch: nearly uniform wall, floor and ceiling.
  kPlainFloor = 7,
  kPlainCeiling = 8,
  kClutter = 9,  ///< Furniture the model does not hold (WorldChanges).
  kPerson = 10,  ///< People walking through the view (mbfuse/sim/people.h).
};

/// A door: its opening in the wall plane, corners counter-clockwise seen from the corridor
/// (bottom-left, bottom-right, top-right, top-left as a person in the corridor sees it).
struct Door {
  std::string name;
  std::array<Eigen::Vector3d, 4> corners;
  Eigen::Vector3d normal;  ///< Into the corridor.
};

/// Floor plan of the synthetic building (frame M: x east, y north, z up, floor at z = 0): a ring
/// corridor of width `corridor_width_m` around a central block, inside an `length_m` x `width_m`
/// outline. The west stretch is feature-poor (plain materials); doors are recesses in the walls.
struct BuildingOptions {
  double length_m = 20.0;
  double width_m = 12.0;
  double corridor_width_m = 2.4;
  double height_m = 2.7;
  double door_width_m = 0.9;
  double door_height_m = 2.1;
  double door_depth_m = 0.12;
};

struct Building {
  BuildingOptions options;
  TriangleMesh mesh;  ///< Every surface, labels = Material; the "TIN" used for C2M.
  /// For ViSP: walls (outlines around their door openings), the openings as faces in the wall
  /// plane, floor and ceiling. The door recesses are left out: what mbfuse_tin2poly gives for
  /// `mesh` with reliefs up to 0.15 m flattened (an edge tracker confuses a recess's back edges
  /// with its front edges).
  PolygonModel wireframe;
  std::vector<Door> doors;
  /// An imported building's storeys (BuildingFromImport); none for the synthetic one.
  std::vector<Storey> storeys;

  /// Whether a point is inside the walkable corridor (with a margin from the walls).
  bool InCorridor(const Eigen::Vector3d& p_M, double margin_m) const;
};

/// Builds the scene. Door 0 is on the east end wall of the south corridor.
Building MakeBuilding(const BuildingOptions& options = {});

/// Adds the rectangle corner + [0,1] u + [0,1] v to `mesh` as two triangles labelled `material`,
/// wound so that their normal is `normal` (the side that faces free space); nothing when u or v
/// is zero.
void AddRectangle(const Eigen::Vector3d& corner,
                  const Eigen::Vector3d& u,
                  const Eigen::Vector3d& v,
                  const Eigen::Vector3d& normal,
                  Material material,
                  TriangleMesh* mesh);

/// Adds a planar polygon face named `name` to the wireframe, oriented so that its normal is
/// `normal`.
void AddFace(std::vector<Eigen::Vector3d> corners,
             const Eigen::Vector3d& normal,
             const std::string& name,
             PolygonModel* model);

}  // namespace mbfuse
