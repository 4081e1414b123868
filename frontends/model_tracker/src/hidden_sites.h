// SPDX-License-Identifier: BSD-3-Clause
// Moving-edge sites on model edges that the model's own faces hide, removed before ViSP searches
// for them (docs/model_tracker.md, "Edges behind walls").
#pragma once

#include <string>

#include "mbfuse/factors/pose3.h"
#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/model/model_surface.h"

class vpMbGenericTracker;

namespace mbfuse::internal {

struct HiddenSites {
  int kept = 0;
  int dropped = 0;
};

/// Removes from the tracker's lines (camera `camera_name`, after setPose or initFromPose at
/// T_M_C, before track) every site whose point on its 3D edge a face of `surface` hides from the
/// camera centre by more than margin_m. ViSP's own visibility test only turns faces towards the
/// camera and clips them to the view; its scanline test also looks behind walls, at a cost that
/// grows with the faces (benchmarks/README.md).
HiddenSites DropHiddenSites(vpMbGenericTracker& tracker,
                            const std::string& camera_name,
                            const ModelSurface& surface,
                            const PinholeCamera& camera,
                            const Pose3& T_M_C,
                            double margin_m);

}  // namespace mbfuse::internal
