// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <vector>

#include <Eigen/Core>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/localization/scene_planes.h"
#include "mbfuse/model/polygon_model.h"

namespace mbfuse {

/// A vertical face of the model (a wall), as the candidate search uses it.
struct WallFace {
  int face = -1;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< Horizontal, towards free space.
  double offset = 0.0;                               ///< normal . x on the face.
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();    ///< Horizontal, along the face: up x normal.
  double along_min = 0.0, along_max = 0.0;           ///< axis . x over the face's vertices.
  double z_min = 0.0, z_max = 0.0;                   ///< Its heights.
};

/// The model's floors and walls. M's z axis is up (docs/localization.md: the building's floors are
/// the faces whose normal is +z; the faces are oriented towards the side a camera can be on, as
/// ViSP's visibility test needs them).
struct ModelLayout {
  std::vector<double> floor_heights;  ///< Distinct heights of faces facing +z.
  std::vector<WallFace> walls;
  Eigen::Vector2d min_xy = Eigen::Vector2d::Zero(), max_xy = Eigen::Vector2d::Zero();

  /// The diagonal of the model's horizontal extent.
  double diagonal_m() const { return (max_xy - min_xy).norm(); }
};

/// Throws std::invalid_argument if the model has no floor (a face facing +z) or no wall.
ModelLayout AnalyseModel(const PolygonModel& model);

/// Where a search may look: around a predicted pose (relocalisation), within a horizontal radius
/// and a tolerance on the heading (the optical axis's angle about M's z).
struct SearchRegion {
  Pose3 predicted_T_M_C;
  double radius_m = 1.0;
  double yaw_tolerance_rad = M_PI;

  bool Contains(const Pose3& T_M_C) const;
};

/// The heading of a camera pose: the angle of its optical axis about M's z (0 along +x).
double CameraYaw(const Pose3& T_M_C);

struct CandidateOptions {
  double along_step_m = 0.25;       ///< Sampling along a wall where only one wall is seen.
  double extent_tolerance_m = 0.3;  ///< The seen stretch of a wall may overhang its face this much.
  double parallel_tolerance_deg = 4.0;
  double second_wall_min_angle_deg = 30.0;
  /// A wall is matched only from a floor whose eye height (the floor's height plus the camera's
  /// above the seen floor) is within this of the wall's heights: the storeys above and below give
  /// no candidate beside it (they would float, or repeat another storey's).
  double storey_tolerance_m = 1.0;
};

/// A pose the depth's planes allow: height, roll and pitch from the floor, the heading from a wall
/// matched to a model wall, the distance to it from its plane; the position along the wall is
/// sampled (or fixed by a second, non-parallel wall).
struct PoseCandidate {
  Pose3 T_M_C;
  Eigen::Vector3d along_M = Eigen::Vector3d::UnitX();  ///< The direction the planes leave open.
};

/// Every candidate the planes allow in the model. Empty without a floor or a wall.
std::vector<PoseCandidate> GenerateCandidates(const ScenePlanes& planes,
                                              const ModelLayout& layout,
                                              const CandidateOptions& options);

}  // namespace mbfuse
