// SPDX-License-Identifier: BSD-3-Clause
// glTF 2.0 scenes (.gltf with its buffers, .glb) as one triangle mesh, through assimp.
#pragma once

#include <string>

#include "mbfuse/geometry/triangle_mesh.h"

namespace mbfuse {

/// Every triangle of every mesh node, with the node transforms applied, turned from glTF's y-up
/// frame into the model frame's z-up one ((x, y, z) -> (x, -z, y)). Labels: the glTF material
/// index, so that faces of different materials stay apart. Throws std::runtime_error naming the
/// file and assimp's reason.
TriangleMesh ReadGltfMesh(const std::string& path);

}  // namespace mbfuse
