// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mbfuse/model_import/import_building.h"
#include "mbfuse/sim/building.h"
#include "mbfuse/sim/scenario.h"

namespace mbfuse {

/// The renderer's building from an imported model (docs/building_models.md), doors open: door
/// elements are left out of the images and of the wireframe, so that a walk can pass through
/// them. Walls, columns and beams look like walls; slab and roof faces like floors (facing up)
/// or ceilings (facing down); windows, stairs, railings, members and plates like frames. With
/// `furniture`, the file's furniture is in the images but not in the wireframe: clutter the model
/// lacks. The wireframe is the importer's, without doors; `storeys` the file's.
Building BuildingFromImport(const std::string& path, bool furniture = false);

struct WalkOptions {
  int storey = 0;            ///< Index into the file's storeys, lowest first.
  double duration_s = 45.0;  ///< The walk turns back at its last room until this is reached.
  double speed_m_s = 0.6;
  double eye_height_m = 1.5;      ///< Above the storey's floor.
  double clearance_m = 0.35;      ///< Least distance from the camera to any surface on its way.
  double look_around_deg = 35.0;  ///< The camera turns this far either side of its way...
  double look_period_s = 8.0;     ///< ...once in this time, to look at walls and doors.
  int rooms = 8;                  ///< At most this many places to walk to.
};

/// The free floor of one storey on a 0.1 m grid: inside the building (a floor below, a ceiling
/// above) and clear of every surface between ankle and head height.
struct FloorPlan {
  double cell_m = 0.1;
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< Centre of cell (0, 0).
  int width = 0, height = 0;
  double floor_z = 0.0;
  std::vector<float> clearance_m;  ///< Per cell, to the nearest blocked cell; 0 where blocked.

  Eigen::Vector2d Centre(int i) const {
    return origin + cell_m * Eigen::Vector2d(i % width, i / width);
  }
};

/// Throws std::invalid_argument for a storey index out of range or a storey with no free floor.
FloorPlan MakeFloorPlan(const Building& building, int storey);

/// A walk it finds itself through the rooms and doors of one storey: from the most open place,
/// to up to `rooms` places far from each other (farthest first), each by the path that keeps
/// farthest from the walls, at eye height, the camera turning either side of its way. Throws
/// std::invalid_argument when the storey has no free floor.
Scenario MakeWalkThrough(const Building& building, const WalkOptions& options);

}  // namespace mbfuse
