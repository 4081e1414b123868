// SPDX-License-Identifier: BSD-3-Clause
// Walks through imported buildings: every pose in free space, through the doors, at eye height.
#include "mbfuse/sim/walkthrough.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mbfuse/geometry/triangle_index.h"
#include "mbfuse/model_import/import_building.h"
#include "mbfuse/sim/renderer.h"
#include "mbfuse/sim/sequence_generator.h"
#include "testing/ifc_room.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

const std::string kBuildings = std::string(MBFUSE_SOURCE_DIR) + "/tests/data/buildings/";

/// The least distance from the camera to any surface over the walk, sampled every 0.1 s.
double LeastClearance(const Building& building, const Scenario& walk) {
  const TriangleIndex index(building.mesh);
  double least = 1e9;
  for (double t = 0; t <= walk.duration_s(); t += 0.1)
    least = std::min(least, index.Closest(ScenarioPose(walk, t, 1).translation()).distance);
  return least;
}

TEST(WalkThroughTest, FzkHausWalkStaysInFreeSpaceAndGoesThroughItsDoors) {
  const Building building = BuildingFromImport(kBuildings + "AC20-FZK-Haus.ifc");
  WalkOptions options;
  options.duration_s = 45;
  const Scenario walk = MakeWalkThrough(building, options);
  EXPECT_GE(walk.duration_s(), 45.0);
  // Never inside or against a wall: the path keeps 0.35 m from every surface on a 0.1 m grid,
  // and the grid, the spline and the hand-held shake between its keys take off centimetres.
  EXPECT_GT(LeastClearance(building, walk), 0.25);
  // At eye height on the ground floor, and through doors: the walk goes within 0.45 m of the
  // middle of at least two of the storey's doorways (the door leaves the renderer leaves out).
  const ImportedBuilding imported = ImportBuilding(kBuildings + "AC20-FZK-Haus.ifc");
  std::vector<Eigen::Vector3d> door_points;
  for (size_t i = 0; i < imported.mesh.triangles.size(); ++i) {
    if (imported.mesh.labels[i] != static_cast<int>(ElementKind::kDoor))
      continue;
    const auto& t = imported.mesh.triangles[i];
    const Eigen::Vector3d centre = (imported.mesh.vertices[t[0]] + imported.mesh.vertices[t[1]] +
                                    imported.mesh.vertices[t[2]]) /
                                   3.0;
    if (centre.z() < building.storeys[1].elevation_m)
      door_points.push_back(centre);
  }
  ASSERT_FALSE(door_points.empty());
  std::vector<bool> near_door(door_points.size(), false);
  for (double t = 0; t <= walk.duration_s(); t += 0.1) {
    const Eigen::Vector3d p = ScenarioPose(walk, t, 1).translation();
    EXPECT_NEAR(p.z(), building.storeys[0].elevation_m + options.eye_height_m, 0.05);
    for (size_t d = 0; d < door_points.size(); ++d)
      near_door[d] = near_door[d] || (p - door_points[d]).head<2>().norm() < 0.45;
  }
  // Door triangles within 0.45 m of the walk, grouped into doorways 0.5 m apart.
  std::vector<Eigen::Vector3d> doorways;
  for (size_t d = 0; d < door_points.size(); ++d) {
    if (!near_door[d])
      continue;
    bool known = false;
    for (const auto& w : doorways) known = known || (w - door_points[d]).head<2>().norm() < 0.5;
    if (!known)
      doorways.push_back(door_points[d]);
  }
  EXPECT_GE(doorways.size(), 2u);
}

TEST(WalkThroughTest, EveryStoreyOfTheTallBuildingHasAWalk) {
  const Building building = BuildingFromImport(kBuildings + "TallBuilding.ifc");
  ASSERT_EQ(building.storeys.size(), 5u);
  // Levels 1 and 5 (0 m, 12 m); Level 6 at 16 m is the roof, with no ceiling over it.
  for (int storey : {0, 3}) {
    SCOPED_TRACE(storey);
    WalkOptions options;
    options.storey = storey;
    options.duration_s = 20;
    const Scenario walk = MakeWalkThrough(building, options);
    EXPECT_GT(LeastClearance(building, walk), 0.25);
    EXPECT_NEAR(ScenarioPose(walk, 5, 1).translation().z(),
                building.storeys[static_cast<size_t>(storey)].elevation_m + 1.5,
                0.05);
  }
}

TEST(WalkThroughTest, ARoomWithItsDoorShutOffHasAWalkInsideAndAStoreyOutOfRangeIsRefused) {
  const testing::TempDir dir;
  testing::IfcRoomOptions room;
  room.ceiling = true;
  testing::WriteText(dir / "room.ifc", testing::IfcRoom(room));
  const Building building = BuildingFromImport(dir / "room.ifc");
  WalkOptions options;
  options.duration_s = 15;
  const Scenario walk = MakeWalkThrough(building, options);
  // Inside the 4 m x 3 m room (the open door leads out of the building: no floor there).
  for (double t = 0; t <= walk.duration_s(); t += 0.5) {
    const Eigen::Vector3d p = ScenarioPose(walk, t, 1).translation();
    EXPECT_GT(p.x(), 0.3);
    EXPECT_LT(p.x(), 3.7);
    EXPECT_GT(p.y(), 0.3);
    EXPECT_LT(p.y(), 2.7);
  }
  options.storey = 3;
  EXPECT_THROW(MakeWalkThrough(building, options), std::invalid_argument);
  const Building roof = BuildingFromImport(kBuildings + "TallBuilding.ifc");
  options.storey = 4;
  try {
    MakeWalkThrough(roof, options);
    ADD_FAILURE() << "a walk on the roof";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no free floor"), std::string::npos) << e.what();
  }
}

TEST(WalkThroughTest, TheClicksOfAWalkAreCornersInViewSpreadOverTheImage) {
  const Building building = BuildingFromImport(kBuildings + "TallBuilding.ifc");
  const Scenario walk = MakeWalkThrough(building, WalkOptions{});
  const Pose3 T_M_C = ScenarioPose(walk, 0.0, 1);
  const PinholeCamera camera = KinectCamera();
  const std::vector<Eigen::Vector3d> points = PointsToClick(building, T_M_C, camera, 6).points;
  ASSERT_GE(points.size(), 4u);
  ASSERT_LE(points.size(), 6u);
  // Checked against a render (not the ray casts that chose them): nothing in the depth image
  // stands more than 10 cm before a clicked corner, around its pixel.
  RenderOptions render;
  render.noise = false;
  const RenderedFrame frame = Renderer(building, camera, render).Render(T_M_C, 0);
  std::vector<Eigen::Vector2d> pixels;
  for (const Eigen::Vector3d& p_M : points) {
    const Eigen::Vector3d p_C = T_M_C.Inverse() * p_M;
    const Eigen::Vector2d uv = camera.Project(p_C);
    pixels.push_back(uv);
    ASSERT_GT(uv.x(), 20.0);
    ASSERT_GT(uv.y(), 20.0);
    ASSERT_LT(uv.x(), camera.width - 21.0);
    ASSERT_LT(uv.y(), camera.height - 21.0);
    for (int dv = -2; dv <= 2; ++dv) {
      for (int du = -2; du <= 2; ++du) {
        const float z = frame.depth_m.at<float>(static_cast<int>(std::lround(uv.y())) + dv,
                                                static_cast<int>(std::lround(uv.x())) + du);
        if (z > 0.0f) {
          EXPECT_GT(z, p_C.z() - 0.10) << "a surface before the corner at " << uv.transpose();
        }
      }
    }
  }
  for (size_t a = 0; a < pixels.size(); ++a)
    for (size_t b = a + 1; b < pixels.size(); ++b) EXPECT_GE((pixels[a] - pixels[b]).norm(), 30.0);
}

}  // namespace
}  // namespace mbfuse
