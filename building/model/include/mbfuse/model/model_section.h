// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <array>
#include <vector>

#include <Eigen/Core>

#include "mbfuse/model/polygon_model.h"

namespace mbfuse {

/// Where the model's faces cross the horizontal plane z = height_m, as segments in M (z =
/// height_m): what a floor plan cut at that height draws. Each face crosses the plane in pairs of
/// points along one line (a face is planar and its outline closed); a face that is not convex
/// gives one segment per part inside it. Horizontal faces (floors, ceilings) give none, and a
/// vertex exactly on the plane counts as above it, so that a corner is crossed once.
std::vector<std::array<Eigen::Vector3d, 2>> HorizontalSection(const PolygonModel& model,
                                                              double height_m);

}  // namespace mbfuse
