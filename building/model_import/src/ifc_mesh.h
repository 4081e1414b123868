// SPDX-License-Identifier: BSD-3-Clause
// The IFC half of ImportBuilding: IFC++ reads the file and tessellates its elements; this turns
// them into labelled triangle meshes in metres.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "mbfuse/geometry/triangle_mesh.h"
#include "mbfuse/model_import/import_building.h"

namespace mbfuse {

struct IfcMeshes {
  TriangleMesh building;   ///< Labels: ElementKind.
  TriangleMesh furniture;  ///< Labels: ElementKind::kFurniture.
  std::vector<Storey> storeys;
  std::map<std::string, int> elements;
  int geometry_errors = 0;
  std::string first_geometry_error;
};

/// Throws std::runtime_error naming the file when the locale IFC++ needs is missing, the file
/// cannot be read, or it holds no IFC entity.
IfcMeshes ReadIfcMeshes(const std::string& path);

/// The IFC class an element kind comes from ("IfcWallStandardCase" -> kWall), or nullptr for
/// classes that do not bound space and are skipped (IfcSpace, IfcSite, IfcOpeningElement,
/// annotations).
const ElementKind* KindOfIfcClass(const std::string& ifc_class);

/// Whether the C library can make the locale IFC++ switches to while it reads a file.
bool IfcLocaleAvailable();

}  // namespace mbfuse
