// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <string>

#include "mbfuse/geometry/triangle_mesh.h"
#include "mbfuse/model/polygon_model.h"

namespace mbfuse {

struct TinToPolygonOptions {
  double normal_tolerance_deg = 1.0;  ///< Neighbours whose normals differ by less are merged...
  double plane_tolerance_m = 0.005;  ///< ...if their vertices lie this close to the region's plane.
  double weld_tolerance_m = 1e-6;    ///< Vertices closer than this are one vertex.
  /// Triangles with different labels (materials, CAD layers) never share a region, so a door sill
  /// flush with the floor keeps its outline. Ignored when the mesh has no labels.
  bool split_by_label = true;
  double collinear_tolerance_m = 1e-6;  ///< Outline vertices this close to the line through their
                                        ///< neighbours are dropped.
  /// Reliefs shallower than this (door and window recesses, pilasters: a face parallel to a
  /// larger one, joined to it by perpendicular strips no deeper than this) are moved onto the
  /// larger face's plane; the strips vanish and the relief stays a face of its own (a door on its
  /// wall). An edge tracker cannot tell a recess's back edges from its front edges a few pixels
  /// away: with them ViSP settled 9 cm off on the synthetic building. 0 keeps the exact geometry.
  double flatten_relief_m = 0.0;
};

struct TinToPolygonReport {
  int welded_vertices = 0;       ///< Duplicate vertices merged.
  int degenerate_triangles = 0;  ///< Zero-area triangles dropped.
  int t_junction_splits = 0;     ///< Triangles split where a vertex lay inside one of their edges.
  int flipped_triangles = 0;     ///< Wound against a coplanar neighbour: flipped to agree.
  int non_manifold_edges = 0;    ///< Edges of more than two triangles: treated as region borders.
  int regions = 0;
  int holes = 0;                ///< Inner outlines, written as faces of their own.
  int flattened_reliefs = 0;    ///< Regions moved onto their host's plane (flatten_relief_m).
  int collapsed_triangles = 0;  ///< Strip triangles that flattening reduced to zero area.
};

/// The paper's TIN -> polygon conversion (section 2.3), done right: weld duplicate vertices, drop
/// degenerate triangles, split T-junctions, grow regions of connected triangles whose normals are
/// parallel within a tolerance and that are coplanar (iteratively, no recursion limit), take each
/// region's outline from the edges that belong to one of its triangles only, chain them into
/// closed loops (an outer loop and holes), drop collinear vertices. Faces keep the mesh's winding
/// (ViSP sees a face from the side its right-hand normal points to). Holes become faces of their
/// own (a .cao face cannot have a hole), listed in the report, unless a face fills them exactly.
/// With `flatten_relief_m` > 0, shallow reliefs are first moved onto their host face's plane and
/// the regions grown again (see TinToPolygonOptions).
/// Throws std::invalid_argument for an empty mesh or one with nothing but degenerate triangles.
PolygonModel TinToPolygon(const TriangleMesh& mesh,
                          const TinToPolygonOptions& options = {},
                          TinToPolygonReport* report = nullptr);

/// Writes the model as VRML 2 (IndexedFaceSet per face), which ViSP also loads.
void WriteWrl(const std::string& path, const PolygonModel& model);

}  // namespace mbfuse
