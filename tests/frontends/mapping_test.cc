// SPDX-License-Identifier: BSD-3-Clause
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "mbfuse/mapping/cloud_to_mesh.h"
#include "mbfuse/mapping/point_map.h"
#include "mbfuse/sim/renderer.h"
#include "mbfuse/sim/scenario.h"

namespace mbfuse {
namespace {

TriangleMesh UnitCube() {  // [0,1]^3, triangles wound outwards.
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  const int quads[6][4] = {
      {0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
  }
  return m;
}

TEST(CloudToMeshTest, MatchesBruteForceOnRandomMeshes) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  TriangleMesh mesh;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d c(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k)
      mesh.vertices.push_back(c + 0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
    mesh.triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  }
  std::vector<Eigen::Vector3d> points(2000);
  for (auto& p : points) p = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 1.3;
  const TriangleIndex index(mesh);
  const C2MResult result = CloudToMesh(points, index, /*signed_distance=*/true);
  for (size_t i = 0; i < points.size(); ++i) {
    double best = std::numeric_limits<double>::infinity();
    int best_triangle = -1;
    Eigen::Vector3d best_point = Eigen::Vector3d::Zero();
    for (size_t t = 0; t < mesh.triangles.size(); ++t) {
      const auto& tri = mesh.triangles[t];
      const Eigen::Vector3d q = ClosestPointOnTriangle(
          points[i], mesh.vertices[tri[0]], mesh.vertices[tri[1]], mesh.vertices[tri[2]]);
      if ((q - points[i]).norm() < best) {
        best = (q - points[i]).norm();
        best_triangle = static_cast<int>(t);
        best_point = q;
      }
    }
    if (best > 1.0) {
      EXPECT_TRUE(std::isinf(result.distances[i]));
      continue;
    }
    EXPECT_NEAR(std::abs(result.distances[i]), best, 1e-12);
    const double side =
        (points[i] - best_point).dot(mesh.Normal(static_cast<size_t>(best_triangle)));
    if (std::abs(side) > 1e-9) {
      EXPECT_EQ(result.distances[i] < 0, side < 0) << i;
    }
  }
}

TEST(CloudToMeshTest, PlaneGivesTheClosedForm) {
  TriangleMesh plane;
  plane.vertices = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
  plane.triangles = {{0, 1, 2}, {0, 2, 3}};
  std::vector<Eigen::Vector3d> points;
  for (double h : {0.05, 0.15, 0.3, 0.7, 1.5}) {
    for (int k = 0; k < 100; ++k) points.emplace_back(0.01 * k, -0.02 * k, k % 2 ? h : -h);
  }
  const C2MResult r = CloudToMesh(points, TriangleIndex(plane));
  ASSERT_EQ(r.thresholds.size(), 4u);
  EXPECT_DOUBLE_EQ(r.thresholds[0].fraction, 0.2);  // Within 0.1: the 0.05 layer.
  EXPECT_NEAR(r.thresholds[0].mean_m, 0.05, 1e-12);
  EXPECT_NEAR(r.thresholds[0].std_m, 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(r.thresholds[1].fraction, 0.4);
  EXPECT_NEAR(r.thresholds[1].mean_m, 0.1, 1e-12);
  EXPECT_NEAR(r.thresholds[1].std_m, 0.05, 1e-9);
  EXPECT_DOUBLE_EQ(r.thresholds[2].fraction, 0.6);
  EXPECT_DOUBLE_EQ(r.thresholds[3].fraction, 0.8);  // 1.5 m is beyond every threshold.
}

TEST(CloudToMeshTest, CubeFacesEdgesAndCornersAreExactAndSigned) {
  const TriangleIndex cube(UnitCube());
  const std::vector<Eigen::Vector3d> points = {
      {0.5, 0.5, 0.5},  // Inside, 0.5 from every face.
      {1.3, 0.5, 0.5},  // Outside a face.
      {1.3, 1.4, 0.5},  // Outside an edge: hypot(0.3, 0.4).
      {1.2, 1.2, 1.2},  // Outside a corner: sqrt(3) * 0.2.
      {0.5, 0.5, 0.9},  // Inside, near the top.
  };
  const C2MResult r = CloudToMesh(points, cube, /*signed_distance=*/true);
  EXPECT_NEAR(r.distances[0], -0.5, 1e-12);
  EXPECT_NEAR(r.distances[1], 0.3, 1e-12);
  EXPECT_NEAR(r.distances[2], 0.5, 1e-12);
  EXPECT_NEAR(r.distances[3], std::sqrt(3.0) * 0.2, 1e-12);
  EXPECT_NEAR(r.distances[4], -0.1, 1e-12);
  const C2MResult unsigned_result = CloudToMesh(points, cube);
  EXPECT_NEAR(unsigned_result.distances[0], 0.5, 1e-12);
}

TEST(PointMapTest, IdealDepthAtTheTruePoseLiesOnTheMesh) {
  const Building building = MakeBuilding();
  RenderOptions ideal;
  ideal.noise = false;
  const Renderer renderer(building, KinectCamera(), ideal);
  PointMap map;
  const Scenario hallway = MakeScenario("hallway", building);
  for (double t : {0.0, 3.0, 6.0}) {
    const Pose3 pose = ScenarioPose(hallway, t, 1);
    const RenderedFrame r = renderer.Render(pose, 0);
    RgbdFrame frame;
    frame.bgr = r.bgr;
    frame.depth_m = r.depth_m;
    frame.camera = renderer.camera();
    map.Integrate(frame, pose);
  }
  const PointCloud cloud = map.Cloud();
  ASSERT_GT(cloud.points.size(), 10000u);
  EXPECT_EQ(cloud.colors.size(), cloud.points.size());
  const C2MResult r = CloudToMesh(cloud.points, TriangleIndex(building.mesh));
  // Voxel means of points on one plane stay on it; voxels across an edge average two planes.
  EXPECT_GT(r.thresholds[0].fraction, 0.999);
  EXPECT_LT(r.thresholds[0].mean_m, 0.001);
}

TEST(PointMapTest, MemoryIsBounded) {
  PointMapOptions options;
  options.max_voxels = 1000;
  options.voxel_m = 0.01;
  PointMap map(options);
  RgbdFrame frame;
  frame.camera = KinectCamera();
  frame.bgr = cv::Mat(480, 640, CV_8UC3, cv::Scalar(10, 20, 30));
  frame.depth_m = cv::Mat(480, 640, CV_32FC1, cv::Scalar(2.0f));
  map.Integrate(frame, Pose3::Identity());
  EXPECT_EQ(map.voxels(), 1000u);
  EXPECT_GT(map.dropped(), 0u);
  EXPECT_EQ(map.Cloud().colors[0][0], 30);  // Stored as RGB.
  EXPECT_THROW(PointMap(PointMapOptions{0.0}), std::invalid_argument);
}

TEST(MapFrameSelectorTest, EveryNthOrKeyframesByDistanceAndAngle) {
  MapFrameSelector every({3, 0.0, 0.0});
  std::vector<int> chosen;
  for (int i = 0; i < 10; ++i)
    if (every.Select(i, Pose3::Identity()))
      chosen.push_back(i);
  EXPECT_EQ(chosen, (std::vector<int>{0, 3, 6, 9}));

  // 1 cm and 0.5 degrees a frame: 10 cm keyframes are every 10th frame, 2 degree ones every 4th,
  // both: whichever comes first.
  auto pose = [](int i) {
    return Pose3(
        Eigen::Vector3d(0.01 * i, 0, 0),
        Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * i * M_PI / 180.0, Eigen::Vector3d::UnitZ())));
  };
  auto count = [&](MapFrameOptions options) {
    MapFrameSelector selector(options);
    int n = 0;
    for (int i = 0; i <= 40; ++i) n += selector.Select(i, pose(i));
    return n;
  };
  EXPECT_EQ(count({1, 0.1 - 1e-9, 0.0}), 5);   // 0, 10, 20, 30, 40.
  EXPECT_EQ(count({1, 0.0, 2.0 - 1e-9}), 11);  // 0, 4, ..., 40.
  EXPECT_EQ(count({1, 0.1 - 1e-9, 2.0 - 1e-9}), 11);
  EXPECT_THROW(MapFrameSelector({0, 0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(MapFrameSelector({1, -1.0, 0.0}), std::invalid_argument);
}

}  // namespace
}  // namespace mbfuse
