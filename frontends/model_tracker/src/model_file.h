// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <optional>
#include <string>

#include "mbfuse/model/polygon_model.h"

class vpMbGenericTracker;

namespace mbfuse {
namespace internal {

/// Our copy of a model file, read before ViSP sees it: a .cao (ViSP's parser trusts the counts
/// and indices in it, so only what ReadCao accepts reaches it), or any format ImportBuilding reads
/// (IFC, glTF, OBJ, PLY). None for a .wrl, which is only checked (CheckVrmlReadable). Throws
/// std::runtime_error naming the file.
std::optional<PolygonModel> ReadTrackerModel(const std::string& path);

/// Loads the model file into ViSP's tracker: a .cao or .wrl as it is, an imported format as
/// `model` written to a temporary .cao and removed. `model` is what ReadTrackerModel returned for
/// `path`. Throws std::runtime_error naming the file.
void LoadModelFile(const std::string& path,
                   const std::optional<PolygonModel>& model,
                   vpMbGenericTracker* tracker);
/// Loads `model` into ViSP's tracker through a temporary .cao (a part of a file's model).
void LoadModel(const PolygonModel& model, vpMbGenericTracker* tracker);

}  // namespace internal
}  // namespace mbfuse
