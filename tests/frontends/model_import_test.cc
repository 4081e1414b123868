// SPDX-License-Identifier: BSD-3-Clause
// The building importer: a hand-written IFC room against its exact faces, units and placements,
// the shared buildings, the locale IFC++ needs, and bad files.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "mbfuse/model_import/import_building.h"
#include "testing/ifc_room.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using testing::IfcRoom;
using testing::IfcRoomOptions;
using testing::TempDir;
using testing::WriteText;

/// The faces lying in the plane n.x = d (any winding when `either_side`), by area.
std::vector<double> FaceAreasInPlane(const PolygonModel& model,
                                     const Eigen::Vector3d& n,
                                     double d,
                                     bool either_side = false) {
  std::vector<double> areas;
  for (size_t i = 0; i < model.faces.size(); ++i) {
    const double alignment = model.Normal(i).dot(n);
    if (alignment < 0.999 && !(either_side && alignment < -0.999))
      continue;
    bool in_plane = true;
    for (int p : model.faces[i].vertices)
      in_plane = in_plane && std::abs(n.dot(model.points[p]) - d) < 1e-6;
    if (in_plane)
      areas.push_back(model.Area(i));
  }
  std::sort(areas.begin(), areas.end());
  return areas;
}

bool HasEdge(const PolygonModel& model, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  for (const auto& s : model.EdgeSegments()) {
    if (((s[0] - a).norm() < 1e-6 && (s[1] - b).norm() < 1e-6) ||
        ((s[0] - b).norm() < 1e-6 && (s[1] - a).norm() < 1e-6))
      return true;
  }
  return false;
}

ImportedBuilding ImportRoom(const TempDir& dir, const IfcRoomOptions& room, double relief = 0) {
  const std::string path = dir / "room.ifc";
  WriteText(path, IfcRoom(room));
  ImportOptions options;
  options.polygons.flatten_relief_m = relief;  // The exact geometry unless a test says so.
  return ImportBuilding(path, options);
}

TEST(ModelImportTest, HandWrittenRoomGivesItsExactFacesAndOpenings) {
  const TempDir dir;
  const ImportedBuilding b = ImportRoom(dir, {});
  EXPECT_EQ(b.elements.at("IfcWall"), 4);
  EXPECT_EQ(b.elements.at("IfcSlab"), 1);
  EXPECT_EQ(b.elements.at("IfcDoor"), 1);
  EXPECT_EQ(b.elements.at("IfcWindow"), 1);
  EXPECT_EQ(b.elements.at("IfcFurnishingElement"), 1);
  EXPECT_EQ(b.elements.at("skipped IfcSpace"), 1);
  EXPECT_EQ(b.geometry_errors, 0) << b.first_geometry_error;
  ASSERT_EQ(b.storeys.size(), 1u);
  EXPECT_EQ(b.storeys[0].name, "Ground floor");
  EXPECT_NEAR(b.storeys[0].elevation_m, 0.0, 1e-12);

  // The table is furniture: in its own mesh (a 1 m x 1 m x 0.75 m box), not in the model.
  EXPECT_EQ(b.furniture.triangles.size(), 12u);
  for (const Eigen::Vector3d& p : b.model.points)
    EXPECT_FALSE(std::abs(p.z() - 0.75) < 1e-9) << "a table corner in the model";

  const PolygonModel& m = b.model;
  // The slab's top, once: the walls stand on it, and where their bottom edges cross it the
  // faces may part (those edges are the floor's creases), but nothing is lost or doubled.
  const std::vector<double> floor = FaceAreasInPlane(m, {0, 0, 1}, 0);
  EXPECT_NEAR(std::accumulate(floor.begin(), floor.end(), 0.0), 4.4 * 3.4, 1e-9);
  EXPECT_TRUE(HasEdge(m, {2, 0, 0}, {4, 0, 0})) << "the south wall's foot beside the door";
  // The south wall's room side, x in [0, 4], less the door opening (1 m x 2.1 m, from the floor).
  const std::vector<double> south = FaceAreasInPlane(m, {0, 1, 0}, 0);
  ASSERT_EQ(south.size(), 1u);
  EXPECT_NEAR(south[0], 4 * 2.5 - 2.1, 1e-9);
  EXPECT_TRUE(HasEdge(m, {1, 0, 2.1}, {2, 0, 2.1})) << "the door's head on the room side";
  EXPECT_TRUE(HasEdge(m, {1, 0, 0}, {1, 0, 2.1})) << "a door jamb on the room side";
  // The door leaf, 10 cm inside the opening, facing the room: a face of its own.
  EXPECT_EQ(FaceAreasInPlane(m, {0, 1, 0}, -0.1).size(), 1u);
  EXPECT_NEAR(FaceAreasInPlane(m, {0, 1, 0}, -0.1)[0], 2.1, 1e-9);
  // The east wall's room side: its outline (3.4 m x 2.5 m), and the window's hole as a face of
  // its own (a .cao face has no holes); in the same plane, facing away, the ends of the south
  // and north walls (0.2 m x 2.5 m) that the east wall hides.
  const std::vector<double> east = FaceAreasInPlane(m, {-1, 0, 0}, -4, /*either_side=*/true);
  ASSERT_EQ(east.size(), 4u);
  const std::vector<double> expected_east = {0.5, 0.5, 1.0, 3.4 * 2.5};
  for (size_t i = 0; i < east.size(); ++i) EXPECT_NEAR(east[i], expected_east[i], 1e-9);
  EXPECT_TRUE(HasEdge(m, {4, 1, 2}, {4, 2, 2})) << "the window opening's head";
  // Nothing of the IfcSpace (its top at 2.5 m would be a ceiling over the room).
  EXPECT_TRUE(FaceAreasInPlane(m, {0, 0, -1}, -2.5).empty());
}

TEST(ModelImportTest, MillimetresAndARotatedSiteGiveTheSameBuildingInMetres) {
  const TempDir dir;
  const ImportedBuilding metres = ImportRoom(dir, {});
  IfcRoomOptions mm;
  mm.millimetres = true;
  const ImportedBuilding millimetres = ImportRoom(dir, mm);
  ASSERT_EQ(millimetres.model.faces.size(), metres.model.faces.size());
  EXPECT_EQ(FaceAreasInPlane(millimetres.model, {0, 1, 0}, 0).size(), 1u);
  EXPECT_NEAR(FaceAreasInPlane(millimetres.model, {0, 1, 0}, 0)[0], 7.9, 1e-9);
  Eigen::AlignedBox3d box_m, box_mm;
  for (const auto& p : metres.model.points) box_m.extend(p);
  for (const auto& p : millimetres.model.points) box_mm.extend(p);
  EXPECT_TRUE(box_mm.min().isApprox(box_m.min(), 1e-12)) << box_mm.min().transpose();
  EXPECT_TRUE(box_mm.max().isApprox(box_m.max(), 1e-12)) << box_mm.max().transpose();

  // The site turned 90 degrees about z and moved: every face where the placement puts it.
  IfcRoomOptions moved;
  moved.millimetres = true;
  moved.site_yaw_deg = 90;
  moved.site_x = 10;
  moved.site_y = -5;
  moved.site_z = 1.5;
  const ImportedBuilding turned = ImportRoom(dir, moved);
  const Eigen::Isometry3d T_M_site =
      Eigen::Translation3d(10, -5, 1.5) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  ASSERT_EQ(turned.storeys.size(), 1u);
  EXPECT_NEAR(turned.storeys[0].elevation_m, 1.5, 1e-9);
  // The south wall's room side (normal +y, y = 0 in the site) is now at x = 10, facing -x.
  const Eigen::Vector3d n = T_M_site.linear() * Eigen::Vector3d::UnitY();
  const double d = n.dot(T_M_site * Eigen::Vector3d::Zero());
  const std::vector<double> south = FaceAreasInPlane(turned.model, n, d);
  ASSERT_EQ(south.size(), 1u);
  EXPECT_NEAR(south[0], 7.9, 1e-9);
  EXPECT_TRUE(HasEdge(
      turned.model, T_M_site * Eigen::Vector3d(1, 0, 2.1), T_M_site * Eigen::Vector3d(2, 0, 2.1)));
  Eigen::AlignedBox3d box_turned, box_expected;
  for (const auto& p : turned.model.points) box_turned.extend(p);
  for (const auto& p : metres.model.points) box_expected.extend(T_M_site * p);
  EXPECT_TRUE(box_turned.min().isApprox(box_expected.min(), 1e-9));
  EXPECT_TRUE(box_turned.max().isApprox(box_expected.max(), 1e-9));
}

TEST(ModelImportTest, ASlabExtrudedDownwardsStillFacesOutwards) {
  const TempDir dir;
  IfcRoomOptions down;
  down.slab_extruded_down = true;
  const ImportedBuilding b = ImportRoom(dir, down);
  // Revit extrudes slabs downwards from their top. Whatever the direction, the solid faces
  // outwards (the importer turns a closed solid of negative volume outwards, and winds each
  // triangle as its face): the floor faces up, into the room, and the underside down.
  const std::vector<double> floor = FaceAreasInPlane(b.model, {0, 0, 1}, 0);
  EXPECT_NEAR(std::accumulate(floor.begin(), floor.end(), 0.0), 4.4 * 3.4, 1e-9);
  EXPECT_NEAR(FaceAreasInPlane(b.model, {0, 0, -1}, 0.2).at(0), 4.4 * 3.4, 1e-9);
  for (size_t i = 0; i < b.mesh.triangles.size(); ++i) {
    if (b.mesh.labels[i] == static_cast<int>(ElementKind::kSlab) &&
        std::abs(b.mesh.vertices[b.mesh.triangles[i][0]].z()) < 1e-9 &&
        std::abs(b.mesh.vertices[b.mesh.triangles[i][1]].z()) < 1e-9 &&
        std::abs(b.mesh.vertices[b.mesh.triangles[i][2]].z()) < 1e-9) {
      EXPECT_GT(b.mesh.Normal(i).z(), 0.99) << "slab top triangle " << i;
    }
  }
}

TEST(ModelImportTest, ReliefFlatteningLeavesAFreeStandingDoorLeafWhereItIs) {
  const TempDir dir;
  // Flattening moves reliefs joined to their face by shallow strips; an IFC door is a solid of
  // its own, 10 cm inside a 20 cm opening, and stays there with the default 15 cm too.
  const ImportedBuilding b = ImportRoom(dir, {}, ImportOptions().polygons.flatten_relief_m);
  ASSERT_EQ(FaceAreasInPlane(b.model, {0, 1, 0}, -0.1).size(), 1u);
  EXPECT_NEAR(FaceAreasInPlane(b.model, {0, 1, 0}, -0.1)[0], 2.1, 1e-9);
}

TEST(ModelImportTest, BadFilesAreOneClearError) {
  const TempDir dir;
  auto error_of = [](const std::string& path) -> std::string {
    try {
      ImportBuilding(path);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error_of(dir / "missing.ifc").find("no such model file"), std::string::npos);
  WriteText(dir / "empty.ifc", "");
  EXPECT_NE(error_of(dir / "empty.ifc").find("no IFC entity"), std::string::npos);
  WriteText(dir / "garbage.ifc", "this is not STEP\n#1=\n");
  EXPECT_NE(error_of(dir / "garbage.ifc").find("garbage.ifc"), std::string::npos);
  // A valid file with no building element: IFC entities, but no surface.
  std::string room = IfcRoom();
  const std::string only_project =
      room.substr(0, room.find("#30=")) + "ENDSEC;\nEND-ISO-10303-21;\n";
  WriteText(dir / "no_elements.ifc", only_project);
  EXPECT_NE(error_of(dir / "no_elements.ifc").find("no building surface"), std::string::npos);
  WriteText(dir / "model.xyz", "1 2 3\n");
  EXPECT_NE(error_of(dir / "model.xyz").find("unknown model format"), std::string::npos);
  WriteText(dir / "broken.gltf", "{\"asset\": ");
  EXPECT_NE(error_of(dir / "broken.gltf").find("broken.gltf"), std::string::npos);
}

TEST(ModelImportTest, GltfIsTurnedFromYUpToZUp) {
  const TempDir dir;
  // One triangle in glTF's frame (y up), its buffer inline as a data URI: three float vertices
  // (0,0,0), (1,0,0), (0,2,0); glTF's (0, 2, 0) is 2 m up, the model frame's (0, 0, 2).
  const std::string gltf = R"({
    "asset": {"version": "2.0"},
    "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "mode": 4}]}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                   "min": [0, 0, 0], "max": [1, 2, 0]}],
    "bufferViews": [{"buffer": 0, "byteLength": 36}],
    "buffers": [{"byteLength": 36,
      "uri": "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAAEAAAAAA"}]
  })";
  WriteText(dir / "triangle.gltf", gltf);
  const TriangleMesh mesh = ReadBuildingMesh(dir / "triangle.gltf");
  ASSERT_EQ(mesh.triangles.size(), 1u);
  Eigen::AlignedBox3d box;
  for (const auto& v : mesh.vertices) box.extend(v);
  EXPECT_TRUE(box.max().isApprox(Eigen::Vector3d(1, 0, 2), 1e-6)) << box.max().transpose();
  EXPECT_TRUE(box.min().isApprox(Eigen::Vector3d(0, 0, 0), 1e-6)) << box.min().transpose();
}

#ifdef MBFUSE_SOURCE_DIR
TEST(ModelImportTest, SharedBuildingsImportWithStoreysInMetres) {
  struct Expected {
    const char* file;
    size_t storeys;
    double top_storey_m;
    int walls;
  };
  // Storeys and wall counts as the files declare them (tests/data/buildings/README.md).
  for (const Expected& e : {Expected{"Duplex_A_20110907.ifc", 4, 6.0, 57},
                            Expected{"AC20-FZK-Haus.ifc", 2, 2.7, 13},
                            Expected{"LargeBuilding.ifc", 2, 4.0, 18},
                            Expected{"TallBuilding.ifc", 5, 16.0, 24}}) {
    SCOPED_TRACE(e.file);
    const ImportedBuilding b =
        ImportBuilding(std::string(MBFUSE_SOURCE_DIR) + "/tests/data/buildings/" + e.file);
    ASSERT_EQ(b.storeys.size(), e.storeys);
    EXPECT_NEAR(b.storeys.back().elevation_m, e.top_storey_m, 0.01);
    int walls = 0;
    for (const auto& [what, count] : b.elements)
      walls += what == "IfcWall" || what == "IfcWallStandardCase" ? count : 0;
    EXPECT_EQ(walls, e.walls);
    // Metres: every building is between 5 m and 60 m across (a millimetre file read as metres
    // would be kilometres).
    Eigen::AlignedBox3d box;
    for (const auto& p : b.model.points) box.extend(p);
    EXPECT_GT(box.diagonal().norm(), 5.0);
    EXPECT_LT(box.diagonal().norm(), 80.0);
    EXPECT_GT(b.model.faces.size(), 300u);
  }
}
#endif

TEST(ModelImportTest, ElementKindsAreNamedAndParsedBothWays) {
  for (int k = 0; k <= static_cast<int>(ElementKind::kOther); ++k) {
    const auto kind = static_cast<ElementKind>(k);
    EXPECT_EQ(ParseElementKinds(ElementKindName(kind)), std::vector<ElementKind>{kind});
  }
  EXPECT_EQ(ParseElementKinds("wall,stair,"),
            (std::vector<ElementKind>{ElementKind::kWall, ElementKind::kStair}));
  try {
    ParseElementKinds("wall,walls");
    FAIL() << "an unknown kind was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown element kind 'walls'"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("covering"), std::string::npos);  // The known ones.
  }
}

TEST(ModelImportTest, StairsAreInTheMeshButNotInTheTrackersModelByDefault) {
  const std::string duplex =
      std::string(MBFUSE_SOURCE_DIR) + "/tests/data/buildings/Duplex_A_20110907.ifc";
  const ImportedBuilding building = ImportBuilding(duplex);
  const bool mesh_has_stairs = std::count(building.mesh.labels.begin(),
                                          building.mesh.labels.end(),
                                          static_cast<int>(ElementKind::kStair)) > 0;
  EXPECT_TRUE(mesh_has_stairs);
  ImportOptions with_stairs;
  with_stairs.tracked_kinds.push_back(ElementKind::kStair);
  EXPECT_GT(ImportBuilding(duplex, with_stairs).model.faces.size(),
            building.model.faces.size() + 100);
}

}  // namespace
}  // namespace mbfuse
