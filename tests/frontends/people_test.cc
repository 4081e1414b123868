// SPDX-License-Identifier: BSD-3-Clause
// People crossing the view: placed in free space ahead of the camera and out of its way, walking
// across it, in the images and the depth only where a person is the surface seen, and gone when
// they are not walking.
#include "mbfuse/sim/people.h"

#include <gtest/gtest.h>

#include "mbfuse/sim/renderer.h"
#include "mbfuse/sim/scenario.h"

namespace mbfuse {
namespace {

RenderOptions Exact() {
  RenderOptions options;
  options.noise = false;
  return options;
}

TEST(PeopleTest, EveryoneCrossesTheFreeSpaceAheadOfTheCamera) {
  const Building building = MakeBuilding();
  const TriangleIndex index(building.mesh);
  for (const std::string& name : ScenarioNames()) {
    const Scenario scenario = MakeScenario(name, building);
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      const std::vector<Person> people = PlacePeople(4, scenario, seed, index);
      // blank_wall faces its wall from close by most of the time: not always room to cross.
      EXPECT_EQ(people.size(), name == "blank_wall" ? 1u : 4u) << name << " seed " << seed;
      for (const Person& person : people) {
        // On the floor, at walking pace, and clear of the walls all the way across.
        EXPECT_NEAR(person.from.z(), 0.0, 1e-6);
        EXPECT_NEAR(person.to.z(), 0.0, 1e-6);
        const double pace = (person.to - person.from).norm() / (person.end_s - person.start_s);
        EXPECT_NEAR(pace, 1.3, 1e-9);
        EXPECT_GE((person.to - person.from).norm(), 1.0);
        for (double f = 0.0; f <= 1.0; f += 0.01) {
          const Eigen::Vector3d chest =
              person.from + f * (person.to - person.from) + Eigen::Vector3d(0, 0, 1.2);
          EXPECT_TRUE(building.InCorridor(chest, 0.1)) << name << " seed " << seed;
          EXPECT_FALSE(index.Closest(chest, 0.34).found) << name << " seed " << seed;
        }
        // Never in the camera's way: it stays 0.8 m from them while they walk.
        for (double t = person.start_s; t <= person.end_s; t += 0.01) {
          Eigen::Vector3d at;
          ASSERT_TRUE(PersonAt(person, t, &at));
          Eigen::Vector3d apart = ScenarioPose(scenario, t, seed).translation() - at;
          apart.z() = 0.0;
          EXPECT_GE(apart.norm(), 0.8 - 0.05) << name << " seed " << seed << " at " << t << " s";
        }
        // Ahead of the camera when it sets off, 1.2-2.5 m away.
        const Pose3 T_C_M = ScenarioPose(scenario, person.start_s, seed).Inverse();
        const Eigen::Vector3d middle = 0.5 * (person.from + person.to) + Eigen::Vector3d(0, 0, 1.2);
        const Eigen::Vector3d in_camera = T_C_M.rotation() * middle + T_C_M.translation();
        EXPECT_GT(in_camera.z(), 1.0) << name << " seed " << seed;
        EXPECT_LT(in_camera.norm(), 3.0) << name << " seed " << seed;
      }
    }
  }
}

TEST(PeopleTest, APersonChangesTheRenderOnlyWhereTheyAreSeenAndOnlyWhileWalking) {
  const Building building = MakeBuilding();
  const Renderer renderer(building, KinectCamera(), Exact());
  const Scenario hallway = MakeScenario("hallway", building);
  const std::vector<Person> people = PlacePeople(1, hallway, 1, renderer.index());
  ASSERT_EQ(people.size(), 1u);
  const Person& person = people[0];
  const double midway = 0.5 * (person.start_s + person.end_s);
  const Pose3 T_M_C = ScenarioPose(hallway, midway, 1);
  const MovingSurfaces walking = PeopleAt(people, midway);
  ASSERT_NE(walking.index, nullptr);
  const RenderedFrame empty = renderer.Render(T_M_C, 1, true);
  const RenderedFrame crossed = renderer.Render(T_M_C, 1, true, {}, 1.0, &walking);
  int on_person = 0;
  int changed_elsewhere = 0;
  for (int v = 0; v < empty.depth_m.rows; ++v) {
    for (int u = 0; u < empty.depth_m.cols; ++u) {
      if (crossed.triangle_ids.at<int>(v, u) == -2) {
        ++on_person;
        EXPECT_LT(crossed.depth_m.at<float>(v, u), empty.depth_m.at<float>(v, u));
        continue;
      }
      changed_elsewhere += crossed.depth_m.at<float>(v, u) != empty.depth_m.at<float>(v, u) ||
                           crossed.bgr.at<cv::Vec3b>(v, u) != empty.bgr.at<cv::Vec3b>(v, u);
    }
  }
  RecordProperty("pixels_on_the_person", on_person);
  EXPECT_GT(on_person, 5000);  // Midway across, about 2 m ahead: a large part of the image.
  EXPECT_EQ(changed_elsewhere, 0);

  // Before they set off and after they arrive, nobody is there.
  EXPECT_EQ(PeopleAt(people, person.start_s - 0.01).index, nullptr);
  EXPECT_EQ(PeopleAt(people, person.end_s + 0.01).index, nullptr);
}

TEST(PeopleTest, ATextureMovesWithItsPerson) {
  Person person;
  person.from = Eigen::Vector3d(1, 1, 0);
  person.to = Eigen::Vector3d(3, 1, 0);
  person.start_s = 0.0;
  person.end_s = 2.0;
  const MovingSurfaces at_one = PeopleAt({person}, 1.0);
  ASSERT_NE(at_one.index, nullptr);
  ASSERT_EQ(at_one.texture_offsets.size(), at_one.index->mesh().triangles.size());
  for (const Eigen::Vector3d& offset : at_one.texture_offsets)
    EXPECT_TRUE(offset.isApprox(Eigen::Vector3d(1, 0, 0)));
  // A point of the box, moved back by its offset, is where the box was when it set off.
  const MovingSurfaces at_start = PeopleAt({person}, 0.0);
  const TriangleMesh& now = at_one.index->mesh();
  const TriangleMesh& then = at_start.index->mesh();
  ASSERT_EQ(now.vertices.size(), then.vertices.size());
  for (size_t i = 0; i < now.vertices.size(); ++i)
    EXPECT_TRUE((now.vertices[i] - at_one.texture_offsets[0]).isApprox(then.vertices[i]));
}

}  // namespace
}  // namespace mbfuse
