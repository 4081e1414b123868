// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "mbfuse/geometry/triangle_mesh.h"

namespace mbfuse {
namespace internal {

/// Splits every triangle edge that has other vertices on it (within `tolerance` of the edge,
/// strictly between its ends) at those vertices, keeping the winding and the label, until no
/// edge has one: a T-junction otherwise leaves two coplanar neighbours without a shared edge.
/// The vertices near an edge come from a grid, so the cost grows with the mesh, not its square.
/// `splits` counts the vertices inserted into edges.
void SplitTJunctions(TriangleMesh* mesh, double tolerance, int* splits);

}  // namespace internal
}  // namespace mbfuse
