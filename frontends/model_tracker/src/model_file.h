// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <optional>
#include <string>

#include "mbfuse/model/polygon_model.h"

class vpMbGenericTracker;

namespace mbfuse {
namespace internal {

/// Loads a model file into ViSP's tracker. Ours reads it first: a .cao (ViSP's parser trusts the
/// counts and indices in it, so only what ReadCao accepts reaches it), or any format
/// ImportBuilding reads (IFC, glTF, OBJ, PLY), which ViSP then gets as a .cao written to a
/// temporary file and removed. A .wrl goes to ViSP as it is, after CheckVrmlReadable. Returns our
/// copy of the model (none for a .wrl). Throws std::runtime_error naming the file.
std::optional<PolygonModel> LoadModelFile(const std::string& path, vpMbGenericTracker* tracker);

}  // namespace internal
}  // namespace mbfuse
