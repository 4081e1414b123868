// SPDX-License-Identifier: BSD-3-Clause
// Polygon models built face by face, for tests of what reads them (sections, floor plans).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "mbfuse/model/polygon_model.h"

namespace mbfuse::testing {

/// Appends a face with corners of its own, in the order given.
inline void AddFace(const std::vector<Eigen::Vector3d>& corners, PolygonModel* model) {
  PolygonFace face;
  for (const Eigen::Vector3d& corner : corners) {
    face.vertices.push_back(static_cast<int>(model->points.size()));
    model->points.push_back(corner);
  }
  model->faces.push_back(face);
}

/// The four walls of the box from `lo` to `hi` (no floor, no ceiling).
inline void AddWalls(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, PolygonModel* model) {
  const Eigen::Vector3d c[4] = {{lo.x(), lo.y(), lo.z()},
                                {hi.x(), lo.y(), lo.z()},
                                {hi.x(), hi.y(), lo.z()},
                                {lo.x(), hi.y(), lo.z()}};
  const Eigen::Vector3d up(0, 0, hi.z() - lo.z());
  for (int i = 0; i < 4; ++i)
    AddFace({c[i], c[(i + 1) % 4], c[(i + 1) % 4] + up, c[i] + up}, model);
}

}  // namespace mbfuse::testing
