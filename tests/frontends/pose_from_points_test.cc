// SPDX-License-Identifier: BSD-3-Clause
// Initialisation from clicked points: any >= 4 model points, coplanar or not, or a clear error.
#include "mbfuse/model_tracker/pose_from_points.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "mbfuse/model_tracker/model_tracker.h"
#include "mbfuse/sim/sequence_generator.h"
#include "testing/rendered_scene.h"
#include "testing/temp_dir.h"

namespace mbfuse {
namespace {

using testing::TempDir;

constexpr double kDeg = M_PI / 180.0;

// The four points ViSP's tutorials click on a tea box: on three of its faces, not coplanar.
std::vector<Eigen::Vector3d> BoxPoints(const Eigen::Vector3d& origin) {
  return {origin,
          origin + Eigen::Vector3d(0.0, 0.0, -0.08),
          origin + Eigen::Vector3d(0.165, 0.0, -0.08),
          origin + Eigen::Vector3d(0.165, 0.068, -0.08)};
}

std::vector<Eigen::Vector2d> Pixels(const PinholeCamera& camera,
                                    const Pose3& T_M_C,
                                    const std::vector<Eigen::Vector3d>& points_M) {
  std::vector<Eigen::Vector2d> pixels;
  pixels.reserve(points_M.size());
  const Pose3 T_C_M = T_M_C.Inverse();
  for (const Eigen::Vector3d& p : points_M)
    pixels.push_back(camera.Project(T_C_M.rotation() * p + T_C_M.translation()));
  return pixels;
}

// The tutorials' box .init through the tracker's public entry, on a rendered frame: before, the
// iterative PnP threw "DLT algorithm needs at least 6 points" for every non-coplanar set of 4.
TEST(PoseFromPointsTest, TheTrackerInitialisesFromFourNonCoplanarPoints) {
  TempDir dir;
  const testing::RenderedScene scene;
  WriteCao(dir / "building.cao", scene.building().wireframe);
  const Pose3 truth = ScenarioPose(MakeScenario("hallway", scene.building()), 0.0, 1);
  const RgbdFrame frame = scene.Frame(truth, 0);
  // A box 1.5 m in front of the camera (its points only need to project; they need not be on the
  // building for the pose to follow from them).
  const Eigen::Vector3d ahead =
      truth.rotation() * Eigen::Vector3d(-0.08, -0.03, 1.5) + truth.translation();
  const std::vector<Eigen::Vector3d> points = BoxPoints(ahead);
  ModelTracker tracker(dir / "building.cao", KinectCamera());
  const Pose3 found = tracker.InitFromPoints(frame, points, Pixels(KinectCamera(), truth, points));
  EXPECT_LT((found.translation() - truth.translation()).norm(), 1e-3);
  EXPECT_LT(found.rotation().angularDistance(truth.rotation()), 0.05 * kDeg);
}

// Cameras 0.3-0.6 m from the box (it fills a third of the image or more, as in the tutorials),
// looking at it from the front, the left and above; clicks with 0.3 px noise. The target: 1 cm and
// 1 degree.
TEST(PoseFromPointsTest, FourNonCoplanarBoxPointsGiveThePoseFromManyViews) {
  const PinholeCamera camera = KinectCamera();
  const std::vector<Eigen::Vector3d> box = BoxPoints(Eigen::Vector3d::Zero());
  std::mt19937 rng(3);
  std::normal_distribution<double> click(0.0, 0.3);
  std::uniform_real_distribution<double> distance(0.3, 0.6), angle(-0.5, 0.5);
  const Eigen::Vector3d centre(0.08, 0.03, -0.04);
  for (int trial = 0; trial < 50; ++trial) {
    // The camera on a sphere about the box, its z axis through the box's centre.
    const Eigen::Quaterniond look = Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX()) *
                                    Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ());
    const Eigen::Vector3d position = centre - look * Eigen::Vector3d(0, 0, distance(rng));
    const Pose3 truth(position, look);
    std::vector<Eigen::Vector2d> pixels = Pixels(camera, truth, box);
    for (Eigen::Vector2d& p : pixels) p += Eigen::Vector2d(click(rng), click(rng));
    const Pose3 found = PoseFromPoints(camera, box, pixels);
    EXPECT_LT((found.translation() - truth.translation()).norm(), 0.01) << "trial " << trial;
    EXPECT_LT(found.rotation().angularDistance(truth.rotation()), 1.0 * kDeg) << "trial " << trial;
  }
}

TEST(PoseFromPointsTest, CoplanarDoorCornersAndManyPointsWorkToo) {
  const PinholeCamera camera = KinectCamera();
  const Pose3 truth(
      Eigen::Vector3d(0.3, -0.2, -2.5),
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.2, 1.0, 0.1).normalized())));
  const std::vector<Eigen::Vector3d> door = {{0, 0, 0}, {0.9, 0, 0}, {0.9, 2.0, 0}, {0, 2.0, 0}};
  const Pose3 from_door = PoseFromPoints(camera, door, Pixels(camera, truth, door));
  EXPECT_LT((from_door.translation() - truth.translation()).norm(), 1e-6);
  std::vector<Eigen::Vector3d> many = door;
  for (const Eigen::Vector3d& p : BoxPoints(Eigen::Vector3d(0.2, 0.5, 0.3))) many.push_back(p);
  const Pose3 from_many = PoseFromPoints(camera, many, Pixels(camera, truth, many));
  EXPECT_LT((from_many.translation() - truth.translation()).norm(), 1e-6);
  EXPECT_LT(from_many.rotation().angularDistance(truth.rotation()), 1e-6);
}

TEST(PoseFromPointsTest, UnusableClicksGiveTheReason) {
  const PinholeCamera camera = KinectCamera();
  const Pose3 truth(Eigen::Vector3d(0.08, 0.03, -0.8), Eigen::Quaterniond::Identity());
  const std::vector<Eigen::Vector3d> box = BoxPoints(Eigen::Vector3d::Zero());
  const std::vector<Eigen::Vector2d> pixels = Pixels(camera, truth, box);
  // A door.2d.txt with fewer lines than door.init.
  MBFUSE_EXPECT_THROW_WITH(PoseFromPoints(camera, box, {pixels[0], pixels[1], pixels[2]}),
                           std::invalid_argument,
                           "4 points and 3 pixels");
  MBFUSE_EXPECT_THROW_WITH(
      PoseFromPoints(camera, {box[0], box[1], box[2]}, {pixels[0], pixels[1], pixels[2]}),
      std::invalid_argument,
      "at least 4");
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {0.1, 0, 0}, {0.2, 0, 0}, {0.3, 0, 0}};
  MBFUSE_EXPECT_THROW_WITH(PoseFromPoints(camera, line, Pixels(camera, truth, line)),
                           std::invalid_argument,
                           "collinear");
  std::vector<Eigen::Vector2d> nan = pixels;
  nan[2].x() = std::nan("");
  MBFUSE_EXPECT_THROW_WITH(PoseFromPoints(camera, box, nan), std::invalid_argument, "finite");
  // Clicks in the wrong order: no pose puts the points there.
  const std::vector<Eigen::Vector2d> shuffled = {pixels[2], pixels[0], pixels[3], pixels[1]};
  MBFUSE_EXPECT_THROW_WITH(PoseFromPoints(camera, box, shuffled), std::runtime_error, "order");
}

}  // namespace
}  // namespace mbfuse
