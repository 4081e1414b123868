// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/model/model_projection.h"

#include <algorithm>
#include <random>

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

// Faces wholly out of view change no edge: the same edges in the image, to a rounding error (their
// 3D ends, clipped at the near plane only, may differ where a merged edge lost a piece out of
// view), from inside the project's building tiled four times and two storeys high, at random
// headings and tilts.
TEST(VisibleEdgesTest, FacesOutOfViewLeftOutChangeNoEdge) {
  const PolygonModel building = TiledModel(MakeBuilding().wireframe, 4, 2, 1.0, 0.0);
  const PinholeCamera camera = KinectCamera();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> x(0.5, 19.5), y(0.5, 11.5), z(0.3, 5.5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), tilt(-0.6, 0.6);
  int compared = 0;
  for (int k = 0; k < 200; ++k) {
    const Eigen::Quaterniond R =
        Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()) *
        Eigen::AngleAxisd(M_PI / 2 + tilt(rng), Eigen::Vector3d::UnitX());  // Level: z ahead.
    const Pose3 T_M_C(Eigen::Vector3d(x(rng), y(rng), z(rng)), R);
    const std::vector<VisibleEdge> all = VisibleEdges(building, camera, 0.1, T_M_C);
    std::vector<VisibleEdge> in_view = VisibleEdges(building, camera, 0.1, T_M_C, true);
    ASSERT_EQ(all.size(), in_view.size()) << k;
    // Each edge has its twin among the others (the order may differ).
    for (const VisibleEdge& e : all) {
      const auto twin = std::find_if(in_view.begin(), in_view.end(), [&](const VisibleEdge& f) {
        return (e.a_px - f.a_px).norm() < 1e-6 && (e.b_px - f.b_px).norm() < 1e-6;
      });
      ASSERT_NE(twin, in_view.end()) << k;
      in_view.erase(twin);
    }
    compared += !all.empty();
  }
  EXPECT_GT(compared, 100);
}

}  // namespace
}  // namespace mbfuse
