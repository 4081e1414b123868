// SPDX-License-Identifier: BSD-3-Clause
// The generator's wireframe as ViSP itself sees it: vpMbGenericTracker loads the .cao and, at the
// ground-truth pose, projects it onto the rendered image's edges.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>
#include <visp3/core/vpImageConvert.h>
#include <visp3/mbt/vpMbGenericTracker.h>

#include "mbfuse/common/statistics.h"
#include "mbfuse/model_import/import_building.h"
#include "mbfuse/sim/sequence_generator.h"
#include "testing/edge_profile.h"
#include "testing/ifc_room.h"
#include "testing/temp_dir.h"
#include "visp_pose.h"  // The tracker's own conversion, not a copy of it.

namespace mbfuse {
namespace {

struct Projection {
  int segments = 0;
  std::vector<double> offsets_px;  // |image edge - projected segment| at samples with contrast.
};

Projection ProjectWithVisp(const std::string& cao,
                           const Pose3& T_M_C,
                           const cv::Mat& bgr,
                           const PinholeCamera& camera) {
  vpMbGenericTracker tracker(1, vpMbGenericTracker::EDGE_TRACKER);
  vpCameraParameters cam;
  cam.initPersProjWithoutDistortion(camera.fx, camera.fy, camera.cx, camera.cy);
  tracker.setCameraParameters(cam);
  tracker.setNearClippingDistance(0.1);
  tracker.setFarClippingDistance(30.0);
  tracker.setClipping(tracker.getClipping() | vpPolygon3D::FOV_CLIPPING);
  tracker.loadModel(cao);
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  vpImage<unsigned char> I;
  vpImageConvert::convert(gray, I);
  const vpHomogeneousMatrix cMo = ToVisp(T_M_C.Inverse());
  tracker.initFromPose(I, cMo);
  cv::Mat g;
  gray.convertTo(g, CV_32F);
  Projection projection;
  for (const std::vector<double>& item :
       tracker.getModelForDisplay(camera.width, camera.height, cMo, cam)) {
    if (item.empty() || item[0] != 0)
      continue;  // Lines only: {0, i1, j1, i2, j2}.
    ++projection.segments;
    const Eigen::Vector2d a(item[2], item[1]);
    const Eigen::Vector2d b(item[4], item[3]);
    for (double offset : testing::SegmentEdgeOffsets(g, a, b, 3.0, 6.0)) {
      projection.offsets_px.push_back(std::abs(offset));
    }
  }
  return projection;
}

double FractionWithin(const std::vector<double>& values, double limit) {
  int within = 0;
  for (double v : values) within += v <= limit;
  return values.empty() ? 0.0 : within / static_cast<double>(values.size());
}

// The tracker's conversion, against ViSP's own arithmetic: a point mapped by the matrix is the
// point mapped by the pose, and the round trip is exact to rounding.
TEST(VispPoseTest, ConversionAgreesWithVispsOwnTransformAndRoundTrips) {
  const Pose3 T(
      Eigen::Vector3d(0.3, -1.2, 2.5),
      Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, -0.5).normalized())));
  const vpHomogeneousMatrix M = ToVisp(T);
  const Eigen::Vector3d p(0.4, 0.1, -3.0);
  vpColVector point(4);
  point[0] = p.x();
  point[1] = p.y();
  point[2] = p.z();
  point[3] = 1.0;
  const vpColVector mapped = M * point;
  const Eigen::Vector3d expected = T * p;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(mapped[i], expected[i], 1e-12);
  const Pose3 back = FromVisp(M);
  EXPECT_LT((back.translation() - T.translation()).norm(), 1e-12);
  EXPECT_LT(back.rotation().angularDistance(T.rotation()), 1e-12);
  // ViSP's inverse is our inverse (cMo against oMc).
  const Pose3 inverse = FromVisp(M.inverse());
  EXPECT_LT((inverse.translation() - T.Inverse().translation()).norm(), 1e-12);
  EXPECT_TRUE(IsFinite(M));
  vpHomogeneousMatrix broken = M;
  broken[1][2] = std::nan("");
  EXPECT_FALSE(IsFinite(broken));
}

TEST(VispModelTest, TrackerLoadsTheCaoAndProjectsItOntoTheRenderedEdges) {
  testing::TempDir dir;
  const Building building = MakeBuilding();
  const PinholeCamera camera = KinectCamera();
  WriteCao(dir / "building.cao", building.wireframe);
  RenderOptions options;
  options.noise = false;
  const Renderer renderer(building, camera, options);
  for (const char* name : {"door_sweep", "hallway"}) {
    SCOPED_TRACE(name);
    const Pose3 pose = ScenarioPose(MakeScenario(name, building), 0.0, 1);
    const cv::Mat image = renderer.Render(pose, 1).bgr;
    const Projection at_truth = ProjectWithVisp(dir / "building.cao", pose, image, camera);
    EXPECT_GE(at_truth.segments, 6);
    ASSERT_GT(at_truth.offsets_px.size(), 100u);
    EXPECT_LE(Percentile(at_truth.offsets_px, 50), 0.5);
    const double aligned = FractionWithin(at_truth.offsets_px, 0.5);
    EXPECT_GT(aligned, 0.8);
    // Negative control: turned by 1 degree sideways and 0.5 up, the projection moves by about
    // (9, 4.5) px and misses horizontal and vertical edges alike.
    const Eigen::Vector3d w = Eigen::Vector3d(0.5, 1.0, 0.0) * M_PI / 180.0;
    const Pose3 off(
        pose.translation(),
        pose.rotation() * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm(), w.normalized())));
    const double misaligned =
        FractionWithin(ProjectWithVisp(dir / "building.cao", off, image, camera).offsets_px, 0.5);
    EXPECT_LT(misaligned, aligned - 0.5);
  }
}

// What the importer writes, ViSP 3.5 reads whole: every face of every shared building (and of
// the hand-written room) is a polygon of ViSP's tracker after loadModel.
TEST(VispModelTest, VispLoadsEveryFaceOfTheCaoWrittenFromAnIfcFile) {
  const testing::TempDir dir;
  testing::WriteText(dir / "room.ifc", testing::IfcRoom());
  std::vector<std::string> files = {dir / "room.ifc"};
  for (const char* name :
       {"Duplex_A_20110907.ifc", "AC20-FZK-Haus.ifc", "LargeBuilding.ifc", "TallBuilding.ifc"})
    files.push_back(std::string(MBFUSE_SOURCE_DIR) + "/tests/data/buildings/" + name);
  for (const std::string& file : files) {
    SCOPED_TRACE(file);
    const PolygonModel model = ImportBuilding(file).model;
    const std::string cao = dir / "building.cao";
    WriteCao(cao, model);
    vpMbGenericTracker tracker(1, vpMbGenericTracker::EDGE_TRACKER);
    tracker.loadModel(cao);
    EXPECT_EQ(tracker.getNbPolygon(), model.faces.size());
    // And it reads back as what was written.
    const PolygonModel again = ReadCao(cao);
    EXPECT_EQ(again.faces.size(), model.faces.size());
    EXPECT_EQ(again.points.size(), model.points.size());
  }
}

// ViSP 3.5 reads a sub-model's placement from its load line (t=[..], tu=[..] in radians or deg);
// our reader places every point where ViSP's tracker puts it.
TEST(VispModelTest, PlacesSubModelsAsOurReaderDoes) {
  const testing::TempDir dir;
  testing::WriteText(dir / "square.cao", "V1\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0\n0\n1\n4 0 1 2 3\n");
  testing::WriteText(dir / "whole.cao",
                     "V1\nload(\"square.cao\", t=[1;2;3], tu=[0;0;90deg])\n"
                     "load(\"" +
                         (dir / "square.cao") +
                         "\", tu=[0.1;0.2rad;0.3], t=[0.5;0;0])\n"
                         "0\n0\n0\n0\n");
  const PolygonModel ours = ReadCao(dir / "whole.cao");
  vpMbGenericTracker tracker(1, vpMbGenericTracker::EDGE_TRACKER);
  tracker.loadModel(dir / "whole.cao");
  vpMbHiddenFaces<vpMbtPolygon>& faces = tracker.getFaces();
  ASSERT_EQ(faces.size(), ours.faces.size());
  for (unsigned f = 0; f < faces.size(); ++f) {
    ASSERT_EQ(faces[f]->getNbPoint(), ours.faces[f].vertices.size());
    for (unsigned j = 0; j < faces[f]->getNbPoint(); ++j) {
      const vpPoint p = faces[f]->getPoint(j);
      const Eigen::Vector3d& q = ours.points[static_cast<size_t>(ours.faces[f].vertices[j])];
      EXPECT_LT((Eigen::Vector3d(p.get_oX(), p.get_oY(), p.get_oZ()) - q).norm(), 1e-9)
          << "face " << f << " corner " << j;
    }
  }
}

}  // namespace
}  // namespace mbfuse
