// SPDX-License-Identifier: BSD-3-Clause
// The tracker's gates against the depth image (docs/model_tracker.md, "Validity").
#pragma once

#include <optional>
#include <string>

#include "mbfuse/model/model_surface.h"
#include "mbfuse/model_tracker/model_tracker.h"

namespace mbfuse::internal {

/// Why the depth refuses the tracked pose T_M_C, or nullopt when it does not (or cannot judge:
/// checks off, no usable depth, too few rays). Fills result->depth and, checked without a hint
/// only, result->depth_correction_*.
std::optional<std::string> DepthMismatch(const ModelSurface& surface,
                                         const RgbdFrame& frame,
                                         const PinholeCamera& camera,
                                         const Pose3& T_M_C,
                                         bool hinted,
                                         const DepthCheckOptions& options,
                                         TrackResult* result);

}  // namespace mbfuse::internal
