// SPDX-License-Identifier: BSD-3-Clause
// The depth image against the building model: triangulated faces, and the depth check of a pose.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "mbfuse/depth_model/depth_alignment.h"
#include "mbfuse/depth_model/depth_check.h"
#include "mbfuse/model/model_surface.h"
#include "testing/rendered_scene.h"

namespace mbfuse {
namespace {

constexpr double kDeg = M_PI / 180.0;

double Area(const std::vector<Eigen::Vector2d>& p, const std::vector<std::array<int, 3>>& tris) {
  double area = 0.0;
  for (const auto& t : tris) {
    const Eigen::Vector2d a = p[t[1]] - p[t[0]], b = p[t[2]] - p[t[0]];
    area += 0.5 * std::abs(a.x() * b.y() - a.y() * b.x());
  }
  return area;
}

TEST(ModelSurfaceTest, EarClippingCoversConcaveWallsExactly) {
  // A wall 6 m x 2.5 m around two door openings 0.9 m x 2.1 m, traced along the floor (the
  // generator's outline): concave, with straight-through vertices.
  const std::vector<Eigen::Vector2d> wall = {{0, 0},
                                             {0.75, 0},
                                             {0.75, 2.1},
                                             {1.65, 2.1},
                                             {1.65, 0},
                                             {3, 0},
                                             {4, 0},
                                             {4, 2.1},
                                             {4.9, 2.1},
                                             {4.9, 0},
                                             {6, 0},
                                             {6, 2.5},
                                             {0, 2.5}};
  const double expected = 6 * 2.5 - 2 * 0.9 * 2.1;
  EXPECT_NEAR(Area(wall, TriangulatePolygon(wall)), expected, 1e-9);
  std::vector<Eigen::Vector2d> clockwise(wall.rbegin(), wall.rend());
  EXPECT_NEAR(Area(clockwise, TriangulatePolygon(clockwise)), expected, 1e-9);
  // No triangle of the wall covers a door: the middle of each opening is outside all of them.
  for (const auto& t : TriangulatePolygon(wall)) {
    for (const Eigen::Vector2d& door : {Eigen::Vector2d(1.2, 1.0), Eigen::Vector2d(4.45, 1.0)}) {
      const auto side = [&](int i, int j) {
        const Eigen::Vector2d a = wall[t[j]] - wall[t[i]], b = door - wall[t[i]];
        return a.x() * b.y() - a.y() * b.x();
      };
      EXPECT_FALSE(side(0, 1) > 0 && side(1, 2) > 0 && side(2, 0) > 0);
    }
  }
  EXPECT_TRUE(TriangulatePolygon({{0, 0}, {1, 0}}).empty());
}

TEST(ModelSurfaceTest, RaysSeeTheNearestFaceThroughDoorOpenings) {
  const Building building = MakeBuilding();
  const ModelSurface surface(building.wireframe);
  // From the south corridor, every ray that hits the mesh the renderer uses hits the model at the
  // same distance (the model is the mesh's outline), except through door faces: the mesh's door
  // leaves are recessed behind the wall plane the model draws them in.
  const TriangleIndex mesh(building.mesh);
  const Eigen::Vector3d origin(10.0, 1.2, 1.5);
  int compared = 0;
  for (int k = 0; k < 360; k += 3) {
    const Eigen::Vector3d d(std::cos(k * kDeg), std::sin(k * kDeg), 0.1 * std::sin(3 * k * kDeg));
    const RayHit a = surface.index().Intersect(origin, d);
    const RayHit b = mesh.Intersect(origin, d);
    ASSERT_EQ(a.hit, b.hit) << k;
    if (!a.hit)
      continue;
    const int face = surface.FaceOf(a.triangle);
    if (building.wireframe.faces[static_cast<size_t>(face)].name.rfind("door", 0) == 0)
      continue;
    ++compared;
    EXPECT_NEAR(a.distance, b.distance, 0.005) << k;
    const Eigen::Vector3d hit = origin + a.distance * d;
    EXPECT_NEAR(surface.FaceNormal(face).dot(hit), surface.FaceOffset(face), 1e-4);
  }
  EXPECT_GT(compared, 60);
}

// On rendered frames of the building (Kinect noise on; depth beyond 5 m is missing): the true pose
// agrees almost everywhere. Moved 10 cm along any camera axis, or turned 3 degrees about the
// vertical, it agrees clearly less. (Not every direction alone: looking at a wall face-on, a step
// along it changes no depth, and far walls have too noisy a depth to tell 10 cm.)
TEST(DepthCheckTest, TheTruePoseAgreesAndAPoseTenCentimetresOffDoesNot) {
  const testing::RenderedScene scene;
  const ModelSurface surface(scene.building().wireframe);
  const DepthCheckOptions options;
  for (const char* name : {"hallway", "door_sweep", "loop"}) {
    const Scenario scenario = MakeScenario(name, scene.building());
    for (double t = 0.0; t < scenario.duration_s(); t += scenario.duration_s() / 5) {
      SCOPED_TRACE(std::string(name) + " t=" + std::to_string(t));
      const Pose3 truth = ScenarioPose(scenario, t, 1);
      const RgbdFrame frame = scene.Frame(truth, static_cast<int64_t>(t * 1e9));
      auto score = [&](const Pose3& pose) {
        return CheckDepth(surface, frame.depth_m, frame.camera, pose, options).score();
      };
      const DepthAgreement at_truth =
          CheckDepth(surface, frame.depth_m, frame.camera, truth, options);
      ASSERT_TRUE(at_truth.checked(options));
      EXPECT_GT(at_truth.score(), 0.7);  // Door leaves stand 12 cm behind the model's door faces.
      double moved = 0.0, turned = 0.0;
      for (const double sign : {-1.0, 1.0}) {
        for (int axis = 0; axis < 3; ++axis) {
          const Eigen::Vector3d step =
              sign * 0.1 * (truth.rotation() * Eigen::Vector3d::Unit(axis));
          moved += score(Pose3(truth.translation() + step, truth.rotation())) / 6;
        }
        const Eigen::Quaterniond turn(Eigen::AngleAxisd(sign * 3 * kDeg, Eigen::Vector3d::UnitY()));
        turned = std::max(turned, score(Pose3(truth.translation(), truth.rotation() * turn)));
      }
      std::printf(
          "%s t=%4.1f: agreement at the truth %.2f, 10 cm off %.2f (mean of 6), 3 deg turned "
          "%.2f (best of 2); %d rays in %.2f ms\n",
          name,
          t,
          at_truth.score(),
          moved,
          turned,
          at_truth.compared,
          at_truth.time_ms);
      EXPECT_LT(moved, at_truth.score() - 0.2);
      EXPECT_LT(turned, at_truth.score() - 0.2);
    }
  }
}

// The rank of what depth says, and the aligned pose, on rendered frames of the plain west
// corridor (x in [0, 2.4], along y; its ends beyond the sensor's 5 m), from a prediction 4 cm and
// 1.5 degrees off.
struct AlignmentCase {
  const char* what;
  Pose3 truth;
  int rank;
};

TEST(DepthAlignmentTest, RankSixInACornerFiveInACorridorNullAlongItsAxis) {
  const testing::RenderedScene scene;
  const ModelSurface surface(scene.building().wireframe);
  const DepthAlignmentOptions options;
  const std::vector<AlignmentCase> cases = {
      // Level, 1.2 m from the wall: neither floor nor ceiling in view. The wall alone fixes the
      // distance to it and two turns; nothing along it, nor the roll about its normal.
      {"facing the plain wall", Pose3(Eigen::Vector3d(1.2, 6.0, 1.5), LookRotation(-180, 0)), 3},
      {"looking along the corridor",
       Pose3(Eigen::Vector3d(1.2, 3.0, 1.5), LookRotation(90, -5)),
       5},
      {"into the south-west corner",
       Pose3(Eigen::Vector3d(1.4, 1.6, 1.5), LookRotation(-135, -35)),
       6},
  };
  for (const AlignmentCase& c : cases) {
    SCOPED_TRACE(c.what);
    const RgbdFrame frame = scene.Frame(c.truth, 1000);
    Vector6d error;
    error << 0.03, -0.025, 0.02, 0.015, -0.02, 0.025;  // 4.5 cm, 1.9 degrees.
    const Pose3 predicted = PosePlus(c.truth, error);
    const DepthAlignment a =
        AlignDepthToModel(surface, frame.depth_m, frame.camera, predicted, options);
    ASSERT_TRUE(a.ok) << a.why;
    EXPECT_EQ(a.rank, c.rank);
    std::printf(
        "%s: rank %d, %d points, rms %.1f mm, %.2f ms; aligned %.1f mm / %.2f deg from the "
        "truth\n",
        c.what,
        a.rank,
        a.points,
        1e3 * a.rms_m,
        a.time_ms,
        1e3 * (a.T_M_C.translation() - c.truth.translation()).norm(),
        a.T_M_C.rotation().angularDistance(c.truth.rotation()) / kDeg);
    const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(a.information);
    if (c.rank == 3) {
      // The closed form of one plane x = 0: free are y, z and the rotation about x_M, which is
      // -z_C for this camera.
      for (int i = 0; i < 3; ++i) {
        const Vector6d v = eigen.eigenvectors().col(i);
        EXPECT_LT(std::abs(v[0]), 1e-4) << v.transpose();
        EXPECT_LT(v.segment<2>(3).norm(), 1e-4) << v.transpose();  // Rotations about x_C, y_C.
      }
      EXPECT_NEAR(a.T_M_C.translation().y() - c.truth.translation().y(), error[1], 1e-9);
      EXPECT_NEAR(a.T_M_C.translation().z() - c.truth.translation().z(), error[2], 1e-9);
      EXPECT_LT(std::abs(a.T_M_C.translation().x() - c.truth.translation().x()), 0.005);
      continue;
    }
    if (c.rank == 5) {
      // The closed form: planes whose normals are all perpendicular to y leave exactly the
      // translation along y free. The weakest direction of the information is that one...
      const Vector6d null = eigen.eigenvectors().col(0);
      EXPECT_GT(std::abs(null[1]), 0.999) << null.transpose();
      EXPECT_LT(eigen.eigenvalues()[0], 1e-9 * eigen.eigenvalues()[5]);
      // ...along which the prediction's error is kept, untouched; across, it is removed.
      EXPECT_NEAR(a.T_M_C.translation().y() - c.truth.translation().y(), error[1], 1e-9);
      EXPECT_LT(std::abs(a.T_M_C.translation().x() - c.truth.translation().x()), 0.005);
      EXPECT_LT(std::abs(a.T_M_C.translation().z() - c.truth.translation().z()), 0.005);
    } else {
      EXPECT_LT((a.T_M_C.translation() - c.truth.translation()).norm(), 0.01);
    }
    EXPECT_LT(a.T_M_C.rotation().angularDistance(c.truth.rotation()), 0.3 * kDeg);
  }
}

// A fit that explains too little of the depth has aligned the wrong place (after a kidnap into
// another room, 15-29 % of the depth fitted the model from the old pose). Here a board the model
// does not hold, 0.8 m from the camera, covers the top of the view: with 30 % of the depth left
// on the corner's walls the fit is refused, with 55 % it is a fix, and unchecked it is one either
// way.
TEST(DepthAlignmentTest, AFitThatExplainsTooLittleOfTheDepthIsNoFix) {
  const testing::RenderedScene scene;
  const ModelSurface surface(scene.building().wireframe);
  const Pose3 truth(Eigen::Vector3d(1.4, 1.6, 1.5), LookRotation(-135, -35));
  for (const double covered : {0.7, 0.45}) {
    SCOPED_TRACE(covered);
    RgbdFrame frame = scene.Frame(truth, 1000);
    frame.depth_m.rowRange(0, static_cast<int>(covered * frame.depth_m.rows)).setTo(0.8f);
    DepthAlignmentOptions options;
    const DepthAlignment checked =
        AlignDepthToModel(surface, frame.depth_m, frame.camera, truth, options);
    const double share = static_cast<double>(checked.points) / checked.depth_points;
    EXPECT_NEAR(share, 1.0 - covered, 0.1);
    if (covered > 0.5) {
      EXPECT_FALSE(checked.ok);
      EXPECT_NE(checked.why.find("% of the depth"), std::string::npos) << checked.why;
    } else {
      EXPECT_TRUE(checked.ok) << checked.why;
    }
    options.min_model_share = 0.0;
    const DepthAlignment unchecked =
        AlignDepthToModel(surface, frame.depth_m, frame.camera, truth, options);
    EXPECT_TRUE(unchecked.ok) << unchecked.why;
    EXPECT_LT((unchecked.T_M_C.translation() - truth.translation()).norm(), 0.01);
  }
}

// A wall the model has and the building lacks: a partition stub from the west wall into the
// corridor, 0.1 m thick and 0.5 m deep, 2.5 m ahead of a camera looking along the corridor. The
// depth passes through the stub's faces to what lies beyond, except at its root, where the rays
// reach the west wall within the inlier band behind the stub's face. Fitted as if the stub were
// there, those few points pin the direction along the corridor, which the real walls leave
// free, and pull it; left out with the stub, the fix observes what the building shows: rank 5,
// nothing along the corridor, the prediction's error there kept.
TEST(DepthAlignmentTest, AFaceTheDepthSeesThroughIsLeftOut) {
  const testing::RenderedScene scene;
  PolygonModel model = scene.building().wireframe;
  const double y0 = 5.45;
  const double y1 = 5.55;
  const double depth = 0.5;
  const double h = 2.0;
  auto add_face = [&model](const std::vector<Eigen::Vector3d>& corners) {
    PolygonFace face;
    for (const Eigen::Vector3d& c : corners) {
      face.vertices.push_back(static_cast<int>(model.points.size()));
      model.points.push_back(c);
    }
    model.faces.push_back(face);
  };
  add_face({{0, y0, 0}, {depth, y0, 0}, {depth, y0, h}, {0, y0, h}});
  add_face({{0, y1, 0}, {0, y1, h}, {depth, y1, h}, {depth, y1, 0}});
  add_face({{depth, y0, 0}, {depth, y1, 0}, {depth, y1, h}, {depth, y0, h}});
  const ModelSurface with_stub(model);
  const ModelSurface without_stub(scene.building().wireframe);
  const Pose3 truth(Eigen::Vector3d(1.2, 3.0, 1.5), LookRotation(90, -5));
  const RgbdFrame frame = scene.Frame(truth, 1000);
  Vector6d error;
  error << 0.01, -0.025, 0.01, 0.005, -0.005, 0.005;
  const Pose3 predicted = PosePlus(truth, error);
  DepthAlignmentOptions options;
  options.see_through_share = 0.5;
  const DepthAlignment checked =
      AlignDepthToModel(with_stub, frame.depth_m, frame.camera, predicted, options);
  const DepthAlignment building =
      AlignDepthToModel(without_stub, frame.depth_m, frame.camera, predicted, options);
  options.see_through_share = 1.0;
  const DepthAlignment unchecked =
      AlignDepthToModel(with_stub, frame.depth_m, frame.camera, predicted, options);
  for (const DepthAlignment* a : {&checked, &building, &unchecked}) {
    ASSERT_TRUE(a->ok) << a->why;
    std::printf("rank %d, %d points, %d faces seen through: %.1f mm along the corridor\n",
                a->rank,
                a->points,
                a->faces_seen_through,
                1e3 * (a->T_M_C.translation().y() - truth.translation().y()));
  }
  // Measured: the stub's face was seen through and left out; fitted, it pulled the fix 0.33 m.
  EXPECT_GE(checked.faces_seen_through, 1);
  EXPECT_EQ(checked.rank, 5);
  EXPECT_NEAR(checked.T_M_C.translation().y() - truth.translation().y(), error[1], 1e-9);
  EXPECT_LT((checked.T_M_C.translation() - building.T_M_C.translation()).norm(), 0.002);
  EXPECT_EQ(building.faces_seen_through, 0);
  EXPECT_EQ(unchecked.rank, 6);
  EXPECT_GT(std::abs(unchecked.T_M_C.translation().y() - predicted.translation().y()), 0.1);
}

TEST(DepthCheckTest, ADepthImageOfTheWrongSizeIsRefused) {
  const Building building = MakeBuilding();
  const ModelSurface surface(building.wireframe);
  const PinholeCamera camera = KinectCamera();
  EXPECT_THROW(CheckDepth(surface, cv::Mat(10, 10, CV_32FC1, 1.0f), camera, Pose3(), {}),
               std::invalid_argument);
  EXPECT_THROW(CheckDepth(surface, cv::Mat(480, 640, CV_16UC1), camera, Pose3(), {}),
               std::invalid_argument);
}

}  // namespace
}  // namespace mbfuse
