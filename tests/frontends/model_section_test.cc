// SPDX-License-Identifier: BSD-3-Clause
// A floor plan's cut through the model (HorizontalSection): a room's four walls, a wall with a
// door opening (a face that is not convex), and corners exactly on the cutting plane.
#include "mbfuse/model/model_section.h"

#include <algorithm>
#include <vector>

#include <gtest/gtest.h>

#include "testing/polygon_faces.h"

namespace mbfuse {
namespace {

using testing::AddFace;

// A 4 m x 3 m room, 2.5 m high, with its floor and ceiling.
PolygonModel Room() {
  PolygonModel room;
  testing::AddWalls({0, 0, 0}, {4, 3, 2.5}, &room);
  const Eigen::Vector3d c[4] = {{0, 0, 0}, {4, 0, 0}, {4, 3, 0}, {0, 3, 0}};
  const Eigen::Vector3d up(0, 0, 2.5);
  AddFace({c[0], c[3], c[2], c[1]}, &room);
  AddFace({c[0] + up, c[1] + up, c[2] + up, c[3] + up}, &room);
  return room;
}

double Length(const std::vector<std::array<Eigen::Vector3d, 2>>& segments) {
  double length = 0;
  for (const auto& [a, b] : segments) length += (b - a).norm();
  return length;
}

TEST(HorizontalSection, CutsEachWallOfARoomOnceAtTheCutHeight) {
  const auto section = HorizontalSection(Room(), 1.2);
  ASSERT_EQ(section.size(), 4u);  // The floor and the ceiling give nothing.
  EXPECT_NEAR(Length(section), 14.0, 1e-12);
  for (const auto& [a, b] : section) {
    EXPECT_DOUBLE_EQ(a.z(), 1.2);
    EXPECT_DOUBLE_EQ(b.z(), 1.2);
  }
  EXPECT_TRUE(HorizontalSection(Room(), 3.0).empty());   // Above the room.
  EXPECT_TRUE(HorizontalSection(Room(), -0.1).empty());  // Below it.
}

TEST(HorizontalSection, AWallWithADoorIsCutEitherSideOfTheDoorBelowItsTop) {
  // The wall y = 0 from x = 0 to 5, 2.5 m high, with a door from x = 2 to 3, 2 m high: one face
  // that is not convex, its outline going round the opening.
  PolygonModel wall;
  AddFace(
      {{0, 0, 0}, {2, 0, 0}, {2, 0, 2}, {3, 0, 2}, {3, 0, 0}, {5, 0, 0}, {5, 0, 2.5}, {0, 0, 2.5}},
      &wall);
  auto below = HorizontalSection(wall, 1.0);
  ASSERT_EQ(below.size(), 2u);
  std::sort(below.begin(), below.end(), [](const auto& p, const auto& q) {
    return std::min(p[0].x(), p[1].x()) < std::min(q[0].x(), q[1].x());
  });
  EXPECT_NEAR(std::min(below[0][0].x(), below[0][1].x()), 0.0, 1e-12);
  EXPECT_NEAR(std::max(below[0][0].x(), below[0][1].x()), 2.0, 1e-12);
  EXPECT_NEAR(std::min(below[1][0].x(), below[1][1].x()), 3.0, 1e-12);
  EXPECT_NEAR(std::max(below[1][0].x(), below[1][1].x()), 5.0, 1e-12);
  const auto above = HorizontalSection(wall, 2.2);
  ASSERT_EQ(above.size(), 1u);
  EXPECT_NEAR(Length(above), 5.0, 1e-12);
}

TEST(HorizontalSection, ACornerOnThePlaneIsCrossedOnceAndAnEdgeOnItNotTwice) {
  // A triangle standing on its base, its apex exactly at the cutting height: it touches the plane
  // at one point, which is no segment.
  PolygonModel gable;
  AddFace({{0, 0, 0}, {2, 0, 0}, {1, 0, 1}}, &gable);
  EXPECT_TRUE(HorizontalSection(gable, 1.0).empty());
  // The room cut exactly at its floor: the walls' bottom edges lie on the plane and count as
  // above it, so nothing is cut (no wall twice, as from two faces meeting there); a hair above,
  // every wall is.
  const auto at_floor = HorizontalSection(Room(), 0.0);
  EXPECT_EQ(at_floor.size(), 0u);
  const auto just_above = HorizontalSection(Room(), 1e-9);
  EXPECT_EQ(just_above.size(), 4u);
}

}  // namespace
}  // namespace mbfuse
