// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <memory>
#include <optional>
#include <string>

#include <visp3/mbt/vpMbGenericTracker.h>

#include "mbfuse/model/polygon_model.h"
#include "mbfuse/model_tracker/model_tracker.h"

namespace mbfuse::internal {

// ViSP names a one-camera tracker "Camera" and an n-camera one "Camera1".."Cameran"; the
// alphabetically first is the reference (colour) camera.
inline constexpr const char* kDepthCamera = "Camera2";

/// Deletes ViSP's tracker under LockCoin(): its destructor calls SoDB::finish() once it read a
/// .wrl.
struct VispTrackerDelete {
  void operator()(vpMbGenericTracker* tracker) const;
};
using VispTracker = std::unique_ptr<vpMbGenericTracker, VispTrackerDelete>;

/// ViSP's tracker as the options set it up, the model file loaded into it (`model`: our copy of
/// it, from ReadTrackerModel), or only `part` of it (a big building's, near the camera).
void MakeVispTracker(const std::string& model_path,
                     const std::optional<PolygonModel>& model,
                     const ModelTrackerOptions& options,
                     const vpCameraParameters& cam,
                     VispTracker* made,
                     const PolygonModel* part = nullptr);

}  // namespace mbfuse::internal
