// SPDX-License-Identifier: BSD-3-Clause
// A world that is not its model: each change does what it says and nothing else. Plain walls
// relabel wall planes only; clutter adds boxes to the images (not the model), off the camera's
// path, and changes the render only where a box is seen; the model error moves the named wall
// and the doors in its plane, by exactly the offset, and nothing of the images; a missing door
// closes its wall over the opening in the model only; an extra wall is in the model only.
#include "mbfuse/sim/world_changes.h"

#include <gtest/gtest.h>

#include "mbfuse/sim/renderer.h"
#include "mbfuse/sim/scenario.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

bool SameModel(const PolygonModel& a, const PolygonModel& b) {
  if (a.points.size() != b.points.size() || a.faces.size() != b.faces.size())
    return false;
  for (size_t i = 0; i < a.points.size(); ++i) {
    if (a.points[i] != b.points[i])
      return false;
  }
  return true;
}

TEST(WorldChangesTest, PlainWallsRelabelWholeWallPlanesAndNothingElse) {
  const Building clean = MakeBuilding();
  Building plain = clean;
  WorldChanges all;
  all.plain_wall_fraction = 1.0;
  const WorldChangeReport report = ApplyWorldChanges(all, 1, &plain);
  EXPECT_EQ(report.plain_wall_planes, report.wall_planes);
  EXPECT_GT(report.wall_planes, 3);
  ASSERT_EQ(plain.mesh.triangles.size(), clean.mesh.triangles.size());
  for (size_t t = 0; t < clean.mesh.labels.size(); ++t) {
    const bool was_wall = clean.mesh.labels[t] == static_cast<int>(Material::kWall);
    EXPECT_EQ(plain.mesh.labels[t],
              was_wall ? static_cast<int>(Material::kPlainWall) : clean.mesh.labels[t]);
  }
  EXPECT_EQ(plain.mesh.vertices, clean.mesh.vertices);
  EXPECT_TRUE(SameModel(plain.wireframe, clean.wireframe));

  // Half of them: whole planes (every triangle of a plane alike), the same ones for a seed.
  WorldChanges half;
  half.plain_wall_fraction = 0.5;
  Building a = clean, b = clean;
  const WorldChangeReport ra = ApplyWorldChanges(half, 7, &a);
  ApplyWorldChanges(half, 7, &b);
  EXPECT_EQ(a.mesh.labels, b.mesh.labels);
  EXPECT_GT(ra.plain_wall_planes, 0);
  EXPECT_LT(ra.plain_wall_planes, ra.wall_planes);
}

TEST(WorldChangesTest, ClutterIsInTheImagesNotTheModelAndOffThePath) {
  const Building clean = MakeBuilding();
  Building cluttered = clean;
  WorldChanges boxes;
  boxes.clutter_boxes = 8;
  const WorldChangeReport report = ApplyWorldChanges(boxes, 3, &cluttered);
  ASSERT_EQ(report.boxes.size(), 8u);
  EXPECT_TRUE(SameModel(cluttered.wireframe, clean.wireframe));
  EXPECT_EQ(cluttered.mesh.triangles.size(), clean.mesh.triangles.size() + 8 * 10);
  // Off every scenario's path, for ten seeds: the camera stays 0.3 m clear of every box.
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    Building other = clean;
    const std::vector<ClutterBox> placed = ApplyWorldChanges(boxes, seed, &other).boxes;
    EXPECT_EQ(placed.size(), 8u) << seed;
    for (const std::string& name : ScenarioNames()) {
      const Scenario scenario = MakeScenario(name, clean);
      double nearest_m = 1e9;
      for (double t = 0; t <= scenario.duration_s(); t += 0.1) {
        const Eigen::Vector3d c = ScenarioPose(scenario, t, seed).translation();
        for (const ClutterBox& box : placed) {
          const Eigen::Vector3d p = c.cwiseMax(box.corner).cwiseMin(box.corner + box.size);
          nearest_m = std::min(nearest_m, (c - p).norm());
        }
      }
      EXPECT_GT(nearest_m, 0.3) << name << ", seed " << seed;
    }
  }
  // The render changes only where a box is the surface seen.
  RenderOptions exact;
  exact.noise = false;
  const Scenario hallway = MakeScenario("hallway", clean);
  const Pose3 T_M_C = ScenarioPose(hallway, 1.3, 1);
  const RenderedFrame before = Renderer(clean, KinectCamera(), exact).Render(T_M_C, 1, true);
  const RenderedFrame after = Renderer(cluttered, KinectCamera(), exact).Render(T_M_C, 1, true);
  const int first_box = static_cast<int>(clean.mesh.triangles.size());
  int on_boxes = 0, changed_elsewhere = 0;
  for (int v = 0; v < before.depth_m.rows; ++v) {
    for (int u = 0; u < before.depth_m.cols; ++u) {
      if (after.triangle_ids.at<int>(v, u) >= first_box) {
        ++on_boxes;
        EXPECT_LT(after.depth_m.at<float>(v, u), before.depth_m.at<float>(v, u));
        continue;
      }
      changed_elsewhere += after.depth_m.at<float>(v, u) != before.depth_m.at<float>(v, u) ||
                           after.bgr.at<cv::Vec3b>(v, u) != before.bgr.at<cv::Vec3b>(v, u);
    }
  }
  EXPECT_GT(on_boxes, 500);  // Boxes in view from the hallway at 1.3 s.
  EXPECT_EQ(changed_elsewhere, 0);
}

TEST(WorldChangesTest, TheModelErrorMovesTheNamedWallAndItsDoorsOnly) {
  const Building clean = MakeBuilding();
  Building wrong = clean;
  WorldChanges error;
  error.model_wall_offset_m = 0.05;
  error.model_error_wall = "south_inner";
  const WorldChangeReport report = ApplyWorldChanges(error, 1, &wrong);
  EXPECT_EQ(report.moved_faces, 3);                     // The wall and its two doors.
  EXPECT_EQ(wrong.mesh.vertices, clean.mesh.vertices);  // The images keep the building as built.
  const double w = clean.options.corridor_width_m;
  int moved = 0;
  for (size_t f = 0; f < clean.wireframe.faces.size(); ++f) {
    for (int v : clean.wireframe.faces[f].vertices) {
      const Eigen::Vector3d& before = clean.wireframe.points[static_cast<size_t>(v)];
      const Eigen::Vector3d& after = wrong.wireframe.points[static_cast<size_t>(v)];
      const bool in_wall = std::abs(before.y() - w) < 1e-9 && before.x() > w - 1e-9 &&
                           before.x() < clean.options.length_m - w + 1e-9 &&
                           clean.wireframe.Normal(f).y() < -0.99;
      if (in_wall) {
        ++moved;
        // South_inner faces -y, into the south corridor: 5 cm nearer to it.
        EXPECT_NEAR((after - before - Eigen::Vector3d(0, -0.05, 0)).norm(), 0.0, 1e-12);
      } else {
        EXPECT_EQ(after, before) << clean.wireframe.faces[f].name;
      }
    }
  }
  EXPECT_GT(moved, 8);
}

TEST(WorldChangesTest, AMissingDoorLeavesItsWallWholeInTheModelAndTheImagesAsBuilt) {
  const Building clean = MakeBuilding();
  Building wrong = clean;
  WorldChanges missing;
  missing.model_missing_door = "door_2";
  ApplyWorldChanges(missing, 1, &wrong);
  EXPECT_EQ(wrong.mesh.vertices, clean.mesh.vertices);  // The images keep the door.
  EXPECT_EQ(wrong.mesh.labels, clean.mesh.labels);
  ASSERT_EQ(wrong.wireframe.faces.size(), clean.wireframe.faces.size() - 1);
  const auto named = [](const PolygonModel& m, const std::string& name) -> const PolygonFace* {
    for (const PolygonFace& f : m.faces) {
      if (f.name == name)
        return &f;
    }
    return nullptr;
  };
  ASSERT_NE(named(clean.wireframe, "door_2"), nullptr);
  EXPECT_EQ(named(wrong.wireframe, "door_2"), nullptr);
  // Its wall (the one face that changed) now covers the opening: its area grows by the door's.
  const BuildingOptions& o = clean.options;
  int changed = 0;
  for (size_t f = 0, g = 0; f < clean.wireframe.faces.size(); ++f) {
    if (clean.wireframe.faces[f].name == "door_2")
      continue;
    const PolygonFace& before = clean.wireframe.faces[f];
    const PolygonFace& after = wrong.wireframe.faces[g];
    ASSERT_EQ(after.name, before.name);
    if (after.vertices != before.vertices) {
      ++changed;
      EXPECT_EQ(after.vertices.size(), before.vertices.size() - 2) << after.name;
      EXPECT_NEAR(
          wrong.wireframe.Area(g) - clean.wireframe.Area(f), o.door_width_m * o.door_height_m, 1e-9)
          << after.name;
      EXPECT_TRUE(wrong.wireframe.Normal(g).isApprox(clean.wireframe.Normal(f), 1e-12));
    }
    ++g;
  }
  EXPECT_EQ(changed, 1);
}

TEST(WorldChangesTest, AnExtraWallIsInTheModelOnlyAndOffThePath) {
  const Building clean = MakeBuilding();
  Building wrong = clean;
  WorldChanges extra;
  extra.model_extra_wall = true;
  const WorldChangeReport report = ApplyWorldChanges(extra, 1, &wrong);
  EXPECT_EQ(report.extra_wall_faces, 3);
  EXPECT_EQ(wrong.mesh.vertices, clean.mesh.vertices);  // Not in the images.
  ASSERT_EQ(wrong.wireframe.faces.size(), clean.wireframe.faces.size() + 3);
  for (size_t f = 0; f < clean.wireframe.faces.size(); ++f)
    EXPECT_EQ(wrong.wireframe.faces[f].vertices, clean.wireframe.faces[f].vertices);
  // Where the building is free space: in the south corridor, clear of every scenario's camera.
  std::vector<Eigen::Vector3d> stub;
  for (size_t f = clean.wireframe.faces.size(); f < wrong.wireframe.faces.size(); ++f) {
    for (int v : wrong.wireframe.faces[f].vertices)
      stub.push_back(wrong.wireframe.points[static_cast<size_t>(v)]);
  }
  for (const Eigen::Vector3d& p : stub) {
    EXPECT_GE(p.y(), 0.0);
    EXPECT_LE(p.y(), kExtraWallDepthM + 1e-12);
  }
  for (const std::string& name : ScenarioNames()) {
    const Scenario scenario = MakeScenario(name, clean);
    for (double t = 0; t <= scenario.duration_s(); t += 0.1) {
      const Eigen::Vector3d c = ScenarioPose(scenario, t, 1).translation();
      const bool beside = c.x() > 11.7 - 0.3 && c.x() < 11.8 + 0.3;
      EXPECT_FALSE(beside && c.y() < kExtraWallDepthM + 0.3) << name << " at " << t << " s";
    }
  }
}

TEST(WorldChangesTest, BadRequestsAreRefusedByName) {
  Building b = MakeBuilding();
  WorldChanges bad;
  bad.plain_wall_fraction = 1.5;
  MBFUSE_EXPECT_THROW_WITH(ApplyWorldChanges(bad, 1, &b), std::invalid_argument, "[0, 1]");
  bad = {};
  bad.model_wall_offset_m = 0.05;
  bad.model_error_wall = "no_such_wall";
  MBFUSE_EXPECT_THROW_WITH(ApplyWorldChanges(bad, 1, &b), std::invalid_argument, "no_such_wall");
  bad = {};
  bad.model_missing_door = "door_99";
  MBFUSE_EXPECT_THROW_WITH(ApplyWorldChanges(bad, 1, &b), std::invalid_argument, "door_99");
  bad.model_missing_door = "floor";  // A face, but no door.
  MBFUSE_EXPECT_THROW_WITH(ApplyWorldChanges(bad, 1, &b), std::invalid_argument, "floor");
  bad = {};
  bad.people = -1;
  MBFUSE_EXPECT_THROW_WITH(ApplyWorldChanges(bad, 1, &b), std::invalid_argument, "people");
  bad = {};
  bad.model_extra_wall = true;
  Building imported = MakeBuilding();
  imported.storeys.push_back({});
  MBFUSE_EXPECT_THROW_WITH(
      ApplyWorldChanges(bad, 1, &imported), std::invalid_argument, "synthetic building");
  bad = {};
  bad.clutter_boxes = 2;
  b.storeys.push_back({});  // As an imported building has.
  MBFUSE_EXPECT_THROW_WITH(ApplyWorldChanges(bad, 1, &b), std::invalid_argument, "--furniture");
}

}  // namespace
}  // namespace mbfuse
