// SPDX-License-Identifier: BSD-3-Clause
#include <random>

#include <gtest/gtest.h>

#include "mbfuse/geometry/pinhole_camera.h"
#include "mbfuse/geometry/triangle_index.h"
#include "mbfuse/geometry/triangle_mesh.h"
#include "mbfuse/geometry/yaml_file.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using testing::TempDir;
using testing::WriteText;

TEST(PinholeCameraTest, YamlRoundTripIsExact) {
  TempDir dir;
  PinholeCamera camera;
  camera.width = 320;
  camera.height = 240;
  camera.fx = 517.306408;
  camera.fy = 516.469215;
  camera.cx = 318.643040;
  camera.cy = 255.313989;
  camera.distortion = {0.262383, -0.953104, -0.005358, 0.002628, 1.163314};
  camera.depth_scale = 5000.0;
  WriteCameraYaml(dir / "camera.yaml", camera);
  const PinholeCamera read = ReadCameraYaml(dir / "camera.yaml");
  EXPECT_EQ(read.width, 320);
  EXPECT_EQ(read.height, 240);
  EXPECT_EQ(read.fx, camera.fx);
  EXPECT_EQ(read.fy, camera.fy);
  EXPECT_EQ(read.cx, camera.cx);
  EXPECT_EQ(read.cy, camera.cy);
  EXPECT_EQ(read.distortion, camera.distortion);
  EXPECT_EQ(read.depth_scale, 5000.0);
}

TEST(PinholeCameraTest, ReadsHandWrittenYamlAndNamesMissingKeys) {
  TempDir dir;
  WriteText(dir / "ok.yaml",
            "image_width: 640\nimage_height: 480\nfx: 525\nfy: 525\ncx: 319.5\ncy: 239.5\n"
            "depth_scale: 1000\n");
  EXPECT_EQ(ReadCameraYaml(dir / "ok.yaml").depth_scale, 1000.0);
  WriteText(dir / "no_fy.yaml", "%YAML:1.0\nimage_width: 640\nimage_height: 480\nfx: 525\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadCameraYaml(dir / "no_fy.yaml"), std::runtime_error, "no_fy.yaml", "'fy'");
  WriteText(dir / "bad.yaml",
            "image_width: 640\nimage_height: 480\nfx: -1\nfy: 525\ncx: 1\ncy: 1\ndepth_scale: 1\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadCameraYaml(dir / "bad.yaml"), std::invalid_argument, "bad.yaml", "focal");
  MBFUSE_EXPECT_THROW_WITH(ReadCameraYaml(dir / "absent.yaml"), std::runtime_error, "absent.yaml");
}

// What calibration tools write is read (OpenCV's directive, tags, comments, lists, flow maps,
// UTF-8 text); what is not YAML is refused with the file and its line.
TEST(PinholeCameraTest, ReadsCalibrationStyleYamlAndRefusesBrokenYamlByLine) {
  TempDir dir;
  const std::string keys =
      "image_width: 640 # px\nimage_height: 480\nfx: 525.\nfy: 525.\ncx: 319.5\ncy: 239.5\n"
      "depth_scale: 5000.\n";
  WriteText(
      dir / "calibration.yaml",
      "%YAML:1.0\n---\n" + keys +
          "camera_matrix: !!opencv-matrix\n  rows: 3\n  dt: d\n  data: [ 525., 0, 3.195e+2 ]\n"
          "names:\n  - 'colour'\n  - \"depth\" # comment\n");
  EXPECT_EQ(ReadCameraYaml(dir / "calibration.yaml").width, 640);
  WriteText(dir / "flow_map.yaml", keys + "extra: {a: 1}\nname: caf\xc3\xa9\n");
  EXPECT_EQ(ReadCameraYaml(dir / "flow_map.yaml").depth_scale, 5000.0);
  WriteText(dir / "block_list.yaml", keys + "names:\n  - colour\n - depth\n");  // Misaligned.
  MBFUSE_EXPECT_THROW_WITH(
      ReadCameraYaml(dir / "block_list.yaml"), std::runtime_error, "block_list.yaml:10", "YAML");
  WriteText(dir / "unclosed.yaml", keys + "distortion: [0, 0\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadCameraYaml(dir / "unclosed.yaml"), std::runtime_error, "unclosed.yaml:", "YAML");
  WriteText(dir / "word.yaml", "image_width: 640\nimage_height: 480\nfx: wide\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadCameraYaml(dir / "word.yaml"), std::runtime_error, "word.yaml", "'fx'");
}

// OpenCV 4.6's parser looped forever on these 75 bytes (found by fuzzing; the filter that stood in
// front of it let them through): yaml-cpp reads them at once, and the reader names what is missing.
TEST(PinholeCameraTest, YamlThatLoopedOpenCvIsRefusedAtOnce) {
  TempDir dir;
  WriteText(dir / "camera.yaml",
            "      A:\n             -      9   \n   A:\n                  -      9 #\n#Z\n#\n ");
  MBFUSE_EXPECT_THROW_WITH(
      ReadCameraYaml(dir / "camera.yaml"), std::runtime_error, "camera.yaml", "image_width");
}

// A number or an integer is the whole scalar, finite and in range; anything else is refused.
TEST(YamlFileTest, NumbersAndIntegersAreWholeScalarsInRange) {
  const auto number = [](const char* text) { return YamlNumber(YAML::Load(text)); };
  const auto integer = [](const char* text) { return YamlInteger(YAML::Load(text)); };
  EXPECT_EQ(number("0.5"), 0.5);
  EXPECT_EQ(number(".5"), 0.5);
  EXPECT_EQ(number("525."), 525.0);
  EXPECT_EQ(number("3.195e+2"), 319.5);
  EXPECT_EQ(number("-2"), -2.0);
  EXPECT_EQ(number("'7'"), 7.0);  // Quoted, still the number written.
  for (const char* bad : {"3abc", "nan", ".nan", ".inf", "1e999", "wide", "[1, 2]", "{a: 1}", "~"})
    EXPECT_FALSE(number(bad)) << bad;
  EXPECT_EQ(integer("12"), 12);
  EXPECT_EQ(integer("-3"), -3);
  for (const char* bad : {"3.5", "1e3", "2147483648", "-2147483649", "12px", "[1]"})
    EXPECT_FALSE(integer(bad)) << bad;
}

TEST(PinholeCameraTest, ProjectInvertsRay) {
  const PinholeCamera camera = KinectCamera();
  const Eigen::Vector3d p = 2.5 * camera.Ray(100.25, 400.5);
  EXPECT_TRUE(camera.Project(p).isApprox(Eigen::Vector2d(100.25, 400.5)));
  EXPECT_NEAR(camera.HorizontalFov() * 180.0 / M_PI, 62.7, 0.1);
}

TriangleMesh RandomMesh(int triangles, std::mt19937* rng) {
  std::uniform_real_distribution<double> coordinate(-1.0, 1.0);
  TriangleMesh mesh;
  for (int i = 0; i < triangles; ++i) {
    const Eigen::Vector3d centre(coordinate(*rng), coordinate(*rng), coordinate(*rng));
    for (int k = 0; k < 3; ++k) {
      mesh.vertices.push_back(
          centre + 0.2 * Eigen::Vector3d(coordinate(*rng), coordinate(*rng), coordinate(*rng)));
    }
    mesh.triangles.push_back({3 * i, 3 * i + 1, 3 * i + 2});
    mesh.labels.push_back(i % 7);
  }
  return mesh;
}

TEST(MeshIoTest, PlyAndObjRoundTrip) {
  TempDir dir;
  std::mt19937 rng(3);
  const TriangleMesh mesh = RandomMesh(50, &rng);
  WritePly(dir / "m.ply", mesh);
  const TriangleMesh ply = ReadMesh(dir / "m.ply");
  EXPECT_EQ(ply.vertices, mesh.vertices);  // Binary doubles: bit-exact.
  EXPECT_EQ(ply.triangles, mesh.triangles);
  EXPECT_EQ(ply.labels, mesh.labels);
  WriteObj(dir / "m.obj", mesh);
  const TriangleMesh obj = ReadMesh(dir / "m.obj");
  ASSERT_EQ(obj.vertices.size(), mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) {
    EXPECT_LT((obj.vertices[i] - mesh.vertices[i]).norm(), 1e-8);
  }
  EXPECT_EQ(obj.triangles, mesh.triangles);
}

TEST(MeshIoTest, ReadsAsciiPlyWithQuadsAndColours) {
  TempDir dir;
  WriteText(dir / "quad.ply",
            "ply\nformat ascii 1.0\ncomment a unit square\nelement vertex 4\nproperty float x\n"
            "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
            "property uchar blue\nelement face 1\nproperty list uchar int vertex_indices\n"
            "end_header\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 9 9 9\n4 0 1 2 3\n");
  const TriangleMesh mesh = ReadMesh(dir / "quad.ply");
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_NEAR(mesh.Area(0) + mesh.Area(1), 1.0, 1e-12);
  EXPECT_TRUE(mesh.Normal(0).isApprox(Eigen::Vector3d::UnitZ()));
  const PointCloud cloud = ReadPointCloudPly(dir / "quad.ply");
  ASSERT_EQ(cloud.colors.size(), 4u);
  EXPECT_EQ(cloud.colors[1][1], 255);
}

TEST(MeshIoTest, PointCloudRoundTrip) {
  TempDir dir;
  PointCloud cloud;
  cloud.points = {{1.5, -2.25, 3.0}, {0.0, 0.0, 0.0}};
  cloud.colors = {{{1, 2, 3}}, {{250, 251, 252}}};
  WritePointCloudPly(dir / "c.ply", cloud);
  const PointCloud read = ReadPointCloudPly(dir / "c.ply");
  EXPECT_EQ(read.points, cloud.points);  // Representable in float.
  EXPECT_EQ(read.colors, cloud.colors);
}

TEST(MeshIoTest, BadFilesNameTheFileAndWhere) {
  TempDir dir;
  const std::string header =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  WriteText(dir / "short.ply", header + "0 0 0\n1 0 0\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadMesh(dir / "short.ply"), std::runtime_error, "short.ply", "vertex 2");
  WriteText(dir / "index.ply", header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadMesh(dir / "index.ply"), std::invalid_argument, "index.ply", "vertex index 7");
  WriteText(dir / "magic.ply", "plx\n");
  MBFUSE_EXPECT_THROW_WITH(ReadMesh(dir / "magic.ply"), std::runtime_error, "magic.ply", "line 1");
  WriteText(dir / "type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quux x\n");
  MBFUSE_EXPECT_THROW_WITH(
      ReadMesh(dir / "type.ply"), std::runtime_error, "type.ply", "line 4", "quux");
  WriteText(dir / "empty.ply", "");
  MBFUSE_EXPECT_THROW_WITH(ReadMesh(dir / "empty.ply"), std::runtime_error, "empty.ply");
  WriteText(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n");
  MBFUSE_EXPECT_THROW_WITH(ReadMesh(dir / "bad.obj"), std::runtime_error, "bad.obj:4");
  MBFUSE_EXPECT_THROW_WITH(ReadMesh(dir / "mesh.stl"), std::runtime_error, "unknown mesh format");
}

TEST(TriangleIndexTest, RayHitsAPlaneAtTheAnalyticDistance) {
  TriangleMesh mesh;  // The plane z = 2 as two big triangles.
  mesh.vertices = {{-10, -10, 2}, {10, -10, 2}, {10, 10, 2}, {-10, 10, 2}};
  mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  const TriangleIndex index(mesh);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-0.5, 0.5);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d origin(d(rng), d(rng), d(rng));
    const Eigen::Vector3d direction(d(rng), d(rng), 1.0);
    const RayHit hit = index.Intersect(origin, direction);
    ASSERT_TRUE(hit.hit);
    EXPECT_NEAR(hit.distance, (2.0 - origin.z()) / direction.z(), 1e-5);
  }
  EXPECT_FALSE(index.Intersect(Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitZ()).hit);
  EXPECT_FALSE(index.Intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 1.5).hit);
}

TEST(TriangleIndexTest, PacketsOfEightAgreeWithSingleRays) {
  std::mt19937 rng(11);
  const TriangleIndex index(RandomMesh(200, &rng));
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d origin(3 * d(rng), 3 * d(rng), -3.0);
    Eigen::Matrix<double, 3, 8> directions;
    for (int k = 0; k < 8; ++k) directions.col(k) = Eigen::Vector3d(0.4 * d(rng), 0.4 * d(rng), 1);
    const int count = 1 + trial % 8;
    RayHit hits[8];
    index.Intersect8(origin, directions, count, 100.0, hits);
    for (int k = 0; k < count; ++k) {
      const RayHit single = index.Intersect(origin, directions.col(k), 100.0);
      ASSERT_EQ(hits[k].hit, single.hit);
      if (single.hit) {
        EXPECT_EQ(hits[k].triangle, single.triangle);
        EXPECT_NEAR(hits[k].distance, single.distance, 1e-6);
      }
    }
  }
}

TEST(TriangleIndexTest, ClosestPointMatchesBruteForce) {
  std::mt19937 rng(7);
  const TriangleMesh mesh = RandomMesh(300, &rng);
  const TriangleIndex index(mesh);
  std::uniform_real_distribution<double> d(-1.5, 1.5);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(d(rng), d(rng), d(rng));
    double best = std::numeric_limits<double>::infinity();
    for (const auto& t : mesh.triangles) {
      const Eigen::Vector3d q =
          ClosestPointOnTriangle(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
      best = std::min(best, (q - p).norm());
    }
    const ClosestPoint closest = index.Closest(p);
    ASSERT_TRUE(closest.found);
    EXPECT_NEAR(closest.distance, best, 1e-12);
    EXPECT_NEAR((closest.point - p).norm(), closest.distance, 1e-12);
  }
  EXPECT_FALSE(index.Closest(Eigen::Vector3d(50, 0, 0), 1.0).found);
}

TEST(TriangleIndexTest, ClosestPointOnTriangleRegions) {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_TRUE(
      ClosestPointOnTriangle({0.2, 0.2, 3}, a, b, c).isApprox(Eigen::Vector3d(0.2, 0.2, 0)));
  EXPECT_TRUE(ClosestPointOnTriangle({-1, -1, 0}, a, b, c).isApprox(a));
  EXPECT_TRUE(ClosestPointOnTriangle({2, -1, 0}, a, b, c).isApprox(b));
  EXPECT_TRUE(ClosestPointOnTriangle({0.5, -1, 1}, a, b, c).isApprox(Eigen::Vector3d(0.5, 0, 0)));
  EXPECT_TRUE(ClosestPointOnTriangle({1, 1, 0}, a, b, c).isApprox(Eigen::Vector3d(0.5, 0.5, 0)));
  // A degenerate (zero-area) triangle still gives a point of it.
  const Eigen::Vector3d q = ClosestPointOnTriangle({0.5, 1, 0}, a, b, b);
  EXPECT_NEAR(q.y(), 0.0, 1e-12);
}

}  // namespace
}  // namespace mbfuse
