// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <vector>

#include <Eigen/Core>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/model/polygon_model.h"

namespace mbfuse {

/// An edge of the model seen from a camera: its 3D ends in the camera frame after clipping at the
/// near plane, and its pixels after clipping to the image.
struct VisibleEdge {
  Eigen::Vector3d a_C;
  Eigen::Vector3d b_C;
  Eigen::Vector2d a_px;
  Eigen::Vector2d b_px;
};

/// Edges of the faces turned towards the camera at T_M_C, clipped at z = near_m (so nothing behind
/// the camera is ever projected) and to the image; occlusion is ignored. Collinear edges that
/// overlap (a door's edges on its wall's outline) are one edge. For visibility checks,
/// information matrices and overlays. With `skip_faces_out_of_view`, faces wholly outside the
/// view (every corner beyond one side of it) are left out before the merge: the same edges, but
/// an edge merged from more pieces may end a rounding error apart; for big models, where the
/// merge of every facing face's edges is most of the cost.
std::vector<VisibleEdge> VisibleEdges(const PolygonModel& model,
                                      const PinholeCamera& camera,
                                      double near_m,
                                      const Pose3& T_M_C,
                                      bool skip_faces_out_of_view = false);

}  // namespace mbfuse
