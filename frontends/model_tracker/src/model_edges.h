// SPDX-License-Identifier: BSD-3-Clause
// Geometry of a wireframe seen from a pose, computed by us rather than by ViSP: which edges are in
// view (for "model not in view") and what they can tell about the pose (for the covariance).
#pragma once

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/model/polygon_model.h"

namespace mbfuse::internal {

/// Total length (px) of the edges of faces turned towards the camera at T_M_C, clipped at the
/// near plane and to the image; occlusion ignored.
double VisibleEdgeLength(const PolygonModel& model,
                         const PinholeCamera& camera,
                         double near_m,
                         const Pose3& T_M_C);

/// Gauss-Newton information (in DESIGN.md's tangent: dp in M, dtheta in C) of 1-px point-to-line
/// distances sampled every sample_step_px along those edges: what an edge tracker can know about
/// the pose from this view. Long corridor lines say nothing about motion along themselves, and
/// this matrix shows it.
Matrix6d EdgeInformation(const PolygonModel& model,
                         const PinholeCamera& camera,
                         double near_m,
                         double sample_step_px,
                         const Pose3& T_M_C);

}  // namespace mbfuse::internal
