// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include <map>
#include <string>
#include <vector>

#include "mbfuse/geometry/triangle_mesh.h"
#include "mbfuse/model/polygon_model.h"
#include "mbfuse/model/tin_to_polygon.h"

namespace mbfuse {

/// What an imported triangle is part of: the labels of ImportedBuilding::mesh. A tracker face
/// never spans two kinds (TinToPolygon splits by label), so a door flush with its wall keeps its
/// outline, while two walls that meet in one plane become one face with no edge between them.
enum class ElementKind {
  kWall = 0,
  kSlab,  ///< Floors, ceilings' slabs, landings, roof slabs.
  kRoof,
  kDoor,
  kWindow,
  kStair,  ///< Stairs and ramps and their flights.
  kRailing,
  kColumn,
  kBeam,
  kMember,     ///< Mullions, rafters, frames.
  kPlate,      ///< Curtain-wall panels.
  kCovering,   ///< Ceilings, claddings, floor finishes.
  kFurniture,  ///< Furniture, proxies and equipment: in ImportedBuilding::furniture, not the model.
  kOther,      ///< A triangle mesh's own faces (OBJ, PLY, glTF: no element classes).
};

/// "wall", "slab", ..., "other": the names command lines and reports use.
const char* ElementKindName(ElementKind kind);
/// The kinds named in a comma-separated list ("wall,slab,stair"). Throws std::invalid_argument
/// naming an unknown kind and listing the known ones.
std::vector<ElementKind> ParseElementKinds(const std::string& names);

/// A storey of an IFC building (IfcBuildingStorey).
struct Storey {
  std::string name;
  double elevation_m = 0;  ///< Its floor's height in the model frame (z).
};

struct ImportOptions {
  /// The tracker's polygons. Reliefs up to 15 cm are flattened, as mbfuse_tin2poly does: a
  /// door leaf set back in its frame would otherwise give the edge tracker two outlines a few
  /// pixels apart.
  TinToPolygonOptions polygons = [] {
    TinToPolygonOptions o;
    o.flatten_relief_m = 0.15;
    return o;
  }();
  /// Furniture in the model too (it is always in ImportedBuilding::furniture): a model that
  /// lists the furniture is wrong as soon as a chair moves.
  bool furniture_in_model = false;
  /// The IFC element kinds the tracker's model holds (all are in the mesh). Not by default:
  /// windows, railings, members and plates, whose frames, bars and mullions are hundreds of
  /// small faces each (the openings' outlines stay, in their walls), and which ViSP 3.5 loads in
  /// a time that grows with the square of the face count; and stairs, whose steps are rows of
  /// short parallel edges a step apart, where moving edges lock onto the next step (measured:
  /// the Duplex's first 10 s, tracker from the truth, 38.6 mm with stairs and 9.0 mm without;
  /// benchmarks/README.md).
  std::vector<ElementKind> tracked_kinds = {ElementKind::kWall,
                                            ElementKind::kSlab,
                                            ElementKind::kRoof,
                                            ElementKind::kDoor,
                                            ElementKind::kColumn,
                                            ElementKind::kBeam,
                                            ElementKind::kCovering};
  /// Faces smaller than this leave the tracker's model (and its points with them): a 10 cm x 10
  /// cm face has edges too short for moving edges at room distances. 0 keeps every face.
  double min_face_area_m2 = 0.01;
};

/// A building model read from a file, in the model frame M: metres, z up. For IFC, M is the
/// file's world frame (every placement resolved, the length unit applied); for glTF, whose +y is
/// up, M is glTF's frame turned so that +y becomes +z; OBJ and PLY are taken as they are.
struct ImportedBuilding {
  /// The surfaces that bound space (walls, slabs, roofs, doors, windows, stairs, railings,
  /// columns, beams, coverings). The renderer's and the map's mesh. Labels: ElementKind for IFC,
  /// the file's own for a mesh (PLY's label or material, glTF's material), none for OBJ.
  TriangleMesh mesh;
  TriangleMesh furniture;       ///< Kept apart (ImportOptions::furniture_in_model), labelled too.
  PolygonModel model;           ///< The tracker's model: `mesh` (and furniture) as polygons.
  std::vector<Storey> storeys;  ///< IFC only; sorted by elevation.
  /// Imported elements per IFC class ("IfcWallStandardCase": 13), and per "skipped IfcSpace"
  /// for what was left out. For a mesh file: "mesh": 1.
  std::map<std::string, int> elements;
  TinToPolygonReport polygons;
  int small_faces_dropped = 0;  ///< ImportOptions::min_face_area_m2.
  int geometry_errors = 0;      ///< Elements the IFC reader could not turn into geometry.
  std::string first_geometry_error;
};

/// Whether ImportBuilding reads this path (by extension: .ifc, .gltf, .glb, .obj, .ply).
bool IsImportableModel(const std::string& path);
/// Whether ReadPolygonModel reads this path: a .cao, or what ImportBuilding reads (not a .wrl).
bool IsPolygonModelFile(const std::string& path);

/// Reads an IFC2X3 or IFC4 file (STEP), a glTF 2.0 scene, or an OBJ or PLY mesh. Throws
/// std::runtime_error naming the file for a missing, unreadable or malformed file, a file with no
/// building surface, and, for IFC, a machine without the en_US.UTF-8 locale (the IFC reader
/// loads nothing without it, and says nothing).
ImportedBuilding ImportBuilding(const std::string& path, const ImportOptions& options = {});

/// ImportBuilding's `mesh` alone, without the polygons (for what measures against the surfaces:
/// the map's cloud-to-mesh distances).
TriangleMesh ReadBuildingMesh(const std::string& path);

/// The polygon model any tracker model file gives: a .cao as ViSP reads it (ReadCao), any other
/// format ImportBuilding reads as its `model`. Throws as those do; .wrl is not read here.
PolygonModel ReadPolygonModel(const std::string& path);

}  // namespace mbfuse
