// SPDX-License-Identifier: BSD-3-Clause
// The generator's output read back by the readers, and its model checked against its images.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mbfuse/common/statistics.h"
#include "mbfuse/io/imu_file.h"
#include "mbfuse/io/tum_sequence.h"
#include "mbfuse/sim/sequence_generator.h"
#include "testing/edge_profile.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using testing::TempDir;

// Offsets (pixels, along the segment's normal) of the strongest intensity step near each sample of
// every projected door edge: where the model says the edge is versus where the image has it.
std::vector<double> EdgeOffsets(const Building& building,
                                const Pose3& T_M_C,
                                const PinholeCamera& camera,
                                const cv::Mat& bgr,
                                int* edges_seen) {
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  gray.convertTo(gray, CV_32F);
  const Pose3 T_C_M = T_M_C.Inverse();
  std::vector<double> offsets;
  *edges_seen = 0;
  const PolygonModel& model = building.wireframe;
  for (const PolygonFace& face : model.faces) {
    if (face.name.rfind("door_", 0) != 0)
      continue;
    for (size_t k = 0; k < face.vertices.size(); ++k) {
      const Eigen::Vector3d a =
          T_C_M.rotation() * model.points[face.vertices[k]] + T_C_M.translation();
      const Eigen::Vector3d b =
          T_C_M.rotation() * model.points[face.vertices[(k + 1) % face.vertices.size()]] +
          T_C_M.translation();
      if (a.z() < 0.3 || b.z() < 0.3)
        continue;
      const std::vector<double> edge =
          testing::SegmentEdgeOffsets(gray, camera.Project(a), camera.Project(b), 2.0, 8.0);
      offsets.insert(offsets.end(), edge.begin(), edge.end());
      const size_t samples = edge.size();
      if (samples >= 10)
        ++*edges_seen;
    }
  }
  return offsets;
}

TEST(SequenceTest, WireframeProjectedWithGroundTruthLandsOnTheRenderedDoorEdges) {
  const Building building = MakeBuilding();
  const PinholeCamera camera = KinectCamera();
  RenderOptions options;
  options.noise = false;
  const Renderer renderer(building, camera, options);
  for (const char* name : {"door_sweep", "hallway"}) {
    SCOPED_TRACE(name);
    const Pose3 pose = ScenarioPose(MakeScenario(name, building), 0.0, 1);
    const cv::Mat image = renderer.Render(pose, 1).bgr;
    int edges = 0;
    const std::vector<double> offsets = EdgeOffsets(building, pose, camera, image, &edges);
    EXPECT_GE(edges, 4);
    ASSERT_GT(offsets.size(), 100u);
    std::vector<double> magnitudes;
    double mean = 0.0;
    for (double o : offsets) {
      magnitudes.push_back(std::abs(o));
      mean += o / offsets.size();
    }
    // A step between pixel centres can only be located to half a pixel; on average it is exact.
    EXPECT_LT(std::abs(mean), 0.25);
    EXPECT_LE(Percentile(magnitudes, 50), 0.5);
    EXPECT_LE(Percentile(magnitudes, 95), 0.75);
    RecordProperty(std::string(name) + "_edge_offset_px_median_p95",
                   std::to_string(Percentile(magnitudes, 50)) + " " +
                       std::to_string(Percentile(magnitudes, 95)));
    // The check can fail: the same model 2 cm to the side is pixels off.
    const Pose3 shifted(pose.translation() + pose.rotation() * Eigen::Vector3d(0.02, 0, 0),
                        pose.rotation());
    std::vector<double> shifted_magnitudes;
    for (double o : EdgeOffsets(building, shifted, camera, image, &edges)) {
      shifted_magnitudes.push_back(std::abs(o));
    }
    EXPECT_GT(Percentile(shifted_magnitudes, 50), 1.0);
  }
}

TEST(SequenceTest, GeneratedSequenceReadsBackExactly) {
  TempDir dir;
  GeneratorOptions options;
  options.scenario = "door_sweep";
  options.frames = 4;
  options.seed = 5;
  options.render.noise = false;
  const GenerationReport report = GenerateSequence(options, dir.str());
  EXPECT_EQ(report.frames, 4);
  TumSequence sequence(dir.str());
  EXPECT_EQ(sequence.size(), 4);
  const PinholeCamera& camera = sequence.camera();
  EXPECT_EQ(camera.fx, options.camera.fx);
  EXPECT_EQ(camera.fy, options.camera.fy);
  EXPECT_EQ(camera.cx, options.camera.cx);
  EXPECT_EQ(camera.cy, options.camera.cy);
  EXPECT_EQ(camera.width, 640);
  EXPECT_EQ(camera.depth_scale, 5000.0);

  const Building building = MakeBuilding();
  const Scenario scenario = MakeScenario("door_sweep", building);
  const Renderer renderer(building, camera, options.render);
  const std::vector<StampedPose> groundtruth = sequence.groundtruth();
  ASSERT_EQ(groundtruth.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    const FrameResult result = sequence.Next();
    ASSERT_EQ(result.status, FrameStatus::kFrame) << result.message;
    EXPECT_EQ(result.frame.t_ns, FrameStampNs(i, 30.0));
    EXPECT_EQ(groundtruth[i].t_ns, result.frame.t_ns);
    const Pose3 truth = ScenarioPose(scenario, result.frame.t_ns * 1e-9, options.seed);
    EXPECT_LT((groundtruth[i].T_M_C.translation() - truth.translation()).norm(), 1e-8);
    EXPECT_LT(groundtruth[i].T_M_C.rotation().angularDistance(truth.rotation()), 1e-8);
    // Depth survives the 16-bit PNG to within half a unit (1/10000 m).
    const cv::Mat ideal = renderer.Render(truth, 0).depth_m;
    cv::Mat difference;
    cv::absdiff(result.frame.depth_m, ideal, difference);
    EXPECT_LE(cv::norm(difference, cv::NORM_INF), 0.5 / 5000.0 + 1e-6);
  }
  EXPECT_EQ(sequence.Next().status, FrameStatus::kEnd);

  // The model folder holds the same scene.
  const std::string model = dir / "model";
  const TriangleMesh mesh = ReadMesh(model + "/building.ply");
  EXPECT_EQ(mesh.vertices, building.mesh.vertices);
  EXPECT_EQ(mesh.triangles, building.mesh.triangles);
  EXPECT_EQ(mesh.labels, building.mesh.labels);
  const PolygonModel wireframe = ReadCao(model + "/building.cao");
  ASSERT_EQ(wireframe.faces.size(), building.wireframe.faces.size());
  for (size_t i = 0; i < wireframe.points.size(); ++i) {
    EXPECT_LT((wireframe.points[i] - building.wireframe.points[i]).norm(), 1e-8);
  }
  const std::vector<Eigen::Vector3d> init = ReadVispInitFile(model + "/door.init");
  const std::vector<Eigen::Vector2d> clicks = ReadImagePoints(model + "/door.2d.txt");
  ASSERT_EQ(init.size(), 4u);
  ASSERT_EQ(clicks.size(), 4u);
  const Pose3 T_C_M = groundtruth[0].T_M_C.Inverse();
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d uv = camera.Project(T_C_M.rotation() * init[k] + T_C_M.translation());
    EXPECT_LT((uv - clicks[k]).norm(), 1e-4);
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "scenario.json"));
}

// The simulated IMU's readings, preintegrated between two frames, carry the ground truth of the
// first to that of the last (an ideal IMU: only the integration's and differentiation's errors).
TEST(SequenceTest, TheGeneratedImuIntegratesFromOneFramesTruthToAnothers) {
  TempDir dir;
  GeneratorOptions options;
  options.scenario = "fast_turn";
  options.frames = 12;
  options.render.noise = false;
  options.imu_model = "ideal";
  GenerateSequence(options, dir.str());
  const std::vector<ImuSample> readings = ReadImuCsv(dir / "imu.txt");
  const ImuCalibration calibration = ReadImuCalibration(dir / "imu.yaml");
  EXPECT_LT((calibration.T_C_I.translation() - options.T_C_I.translation()).norm(), 1e-15);
  EXPECT_EQ(calibration.update_rate_hz, 200.0);
  EXPECT_TRUE(std::filesystem::exists(dir / "imu_biases.txt"));

  const Scenario scenario = MakeScenario("fast_turn", MakeBuilding(options.building));
  const auto imu_pose = [&](double t) {
    return ScenarioPose(scenario, t, options.seed) * calibration.T_C_I;
  };
  const double t0 = 1.0 / 30.0;
  const double t1 = 11.0 / 30.0;
  const double h = 1e-5;
  const Eigen::Vector3d v0 =
      (imu_pose(t0 + h).translation() - imu_pose(t0 - h).translation()) / (2.0 * h);
  const ImuPreintegration pre = PreintegrateBetween(readings,
                                                    std::llround(t0 * 1e9),
                                                    std::llround(t1 * 1e9),
                                                    Eigen::Vector3d::Zero(),
                                                    Eigen::Vector3d::Zero(),
                                                    calibration.noise);
  Pose3 predicted;
  Eigen::Vector3d v1;
  pre.Predict(imu_pose(t0), v0, Eigen::Vector3d(0, 0, -9.81), &predicted, &v1);
  const Pose3 truth = imu_pose(t1);
  EXPECT_LT((predicted.translation() - truth.translation()).norm(), 2e-4);
  EXPECT_LT(predicted.rotation().angularDistance(truth.rotation()), 2e-4);

  options.cut_at_s = 0.2;  // A kidnap has no acceleration to measure.
  options.resume_at_s = 1.0;
  EXPECT_THROW(GenerateSequence(options, dir / "cut"), std::invalid_argument);
}

TEST(SequenceTest, CaoFacesFaceTheCorridor) {
  const Building building = MakeBuilding();
  const PolygonModel& model = building.wireframe;
  for (size_t i = 0; i < model.faces.size(); ++i) {
    // A point just inside the face (left of its first edge, seen from the normal's side: faces
    // may be non-convex, so not the corners' centroid), then half a metre along the normal is
    // walkable space (ViSP sees the face from there).
    const Eigen::Vector3d& a = model.points[model.faces[i].vertices[0]];
    const Eigen::Vector3d& b = model.points[model.faces[i].vertices[1]];
    const Eigen::Vector3d inside = 0.5 * (a + b) + 0.1 * model.Normal(i).cross(b - a).normalized();
    EXPECT_TRUE(building.InCorridor(inside + 0.5 * model.Normal(i), 0.05)) << model.faces[i].name;
  }
}

}  // namespace
}  // namespace mbfuse
