// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model/model_projection.h"

#include <gtest/gtest.h>

#include "mbfuse/sim/building.h"

namespace mbfuse {
namespace {

double TotalLengthM(const std::vector<VisibleEdge>& edges) {
  double sum = 0.0;
  for (const VisibleEdge& e : edges) sum += (e.b_C - e.a_C).norm();
  return sum;
}

// A camera 3 m in front of a wall (the plane y = 0, facing +y), looking at it.
Pose3 InFrontOfTheWall() {
  Eigen::Matrix3d R_M_C;  // Columns: camera x = -M x, camera y = -M z (down), z = -M y (at it).
  R_M_C << -1, 0, 0, 0, 0, -1, 0, -1, 0;
  return Pose3(Eigen::Vector3d(0.5, 3.0, 1.0), Eigen::Quaterniond(R_M_C));
}

TEST(VisibleEdgesTest, EdgesSharedByFacesCountOnce) {
  // A 2 x 2 m wall outline running around a 1 x 1 m door in its bottom edge, and the door as its
  // own face: the door's sides and top lie on the wall's outline, its bottom continues the wall's.
  PolygonModel model;
  model.points = {
      {-1, 0, 0}, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}, {1.5, 0, 0}, {1.5, 0, 2}, {-1, 0, 2}};
  // Wound to face +y, where the camera is.
  model.faces = {{{0, 1, 2, 3, 4, 5, 6, 7}, "wall"}, {{1, 4, 3, 2}, "door"}};
  for (size_t i = 0; i < model.faces.size(); ++i) {
    if (model.Normal(i).y() < 0.0)
      std::reverse(model.faces[i].vertices.begin(), model.faces[i].vertices.end());
  }
  const PinholeCamera camera = KinectCamera();
  const std::vector<VisibleEdge> edges = VisibleEdges(model, camera, 0.1, InFrontOfTheWall());
  // The wall's two bottom pieces and the door's bottom are one 2.5 m line; the door's sides and
  // top, on the wall's outline too, count once: 4 sides of the wall + 3 of the door.
  EXPECT_EQ(edges.size(), 4u + 3u);
  EXPECT_NEAR(TotalLengthM(edges), 2.5 + 2.0 + 2.5 + 2.0 + 1.0 + 1.0 + 1.0, 1e-9);

  // Seen from behind (the camera behind the wall), nothing.
  const Pose3 behind(Eigen::Vector3d(0.5, -3.0, 1.0), InFrontOfTheWall().rotation());
  EXPECT_TRUE(VisibleEdges(model, camera, 0.1, behind).empty());
}

}  // namespace
}  // namespace mbfuse
