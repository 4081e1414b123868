// SPDX-License-Identifier: BSD-3-Clause
#include "mbfuse/sim/renderer.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "mbfuse/common/statistics.h"
#include "mbfuse/io/depth_registration.h"
#include "mbfuse/sim/scenario.h"

namespace mbfuse {
namespace {

RenderOptions NoNoise() {
  RenderOptions options;
  options.noise = false;
  return options;
}

// Looking straight at the south outer wall (y = 0) from `distance` metres, between doors.
Pose3 FacingSouthWall(double distance, double x = 7.2) {
  return Pose3(Eigen::Vector3d(x, distance, 1.4), LookRotation(-90.0, 0.0));
}

TEST(RendererTest, DepthEqualsTheAnalyticRayPlaneDistanceBeforeNoise) {
  const Building building = MakeBuilding();
  const PinholeCamera camera = KinectCamera();
  const Renderer renderer(building, camera, NoNoise());
  // An oblique view along the south corridor: the wall y = 0 at many depths and angles.
  const Pose3 T_M_C(Eigen::Vector3d(3.0, 1.5, 1.4), LookRotation(-35.0, -5.0));
  const RenderedFrame frame = renderer.Render(T_M_C, 1, /*with_triangle_ids=*/true);
  const Eigen::Matrix3d R = T_M_C.rotation().toRotationMatrix();
  int checked = 0;
  double worst = 0.0;
  for (int v = 0; v < camera.height; v += 3) {
    for (int u = 0; u < camera.width; u += 3) {
      const int id = frame.triangle_ids.at<int>(v, u);
      if (id < 0)
        continue;
      const auto& t = building.mesh.triangles[id];
      const bool on_wall = std::abs(building.mesh.vertices[t[0]].y()) < 1e-12 &&
                           std::abs(building.mesh.vertices[t[1]].y()) < 1e-12 &&
                           std::abs(building.mesh.vertices[t[2]].y()) < 1e-12;
      if (!on_wall)
        continue;
      const Eigen::Vector3d d = R * camera.Ray(u, v);  // z_C = 1, so the ray parameter is depth.
      const double analytic = -T_M_C.translation().y() / d.y();
      worst = std::max(worst, std::abs(frame.depth_m.at<float>(v, u) - analytic));
      ++checked;
    }
  }
  RecordProperty("worst_depth_error_m", std::to_string(worst));
  EXPECT_GT(checked, 5000);
  EXPECT_LT(worst, 2e-5);  // Single-precision ray casting: ~1e-6 relative (measured 2e-6 m).
}

TEST(RendererTest, DepthNoiseFollowsTheKinectModel) {
  const Building building = MakeBuilding();
  const PinholeCamera camera = KinectCamera();
  RenderOptions options;
  const Renderer noisy(building, camera, options);
  const Renderer ideal(building, camera, NoNoise());
  const DepthNoiseOptions& o = options.depth;
  // The corridor is 2.4 m wide: look across it at 1.0 and 2.2 m, and along it for 4.5 m.
  for (double z : {1.0, 2.2}) {
    const Pose3 pose = FacingSouthWall(z);
    const cv::Mat truth = ideal.Render(pose, 0).depth_m;
    std::vector<double> errors;
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      const cv::Mat depth = noisy.Render(pose, seed).depth_m;
      for (int v = 100; v < 380; v += 2) {
        for (int u = 100; u < 540; u += 2) {
          if (depth.at<float>(v, u) > 0)
            errors.push_back(depth.at<float>(v, u) - truth.at<float>(v, u));
        }
      }
    }
    double mean = 0.0;
    for (double e : errors) mean += e;
    mean /= errors.size();
    double variance = 0.0;
    for (double e : errors) variance += (e - mean) * (e - mean);
    const double sigma = std::sqrt(variance / errors.size());
    // Expected: axial c z^2 plus disparity quantisation (step z^2 / k, uniform: step / sqrt(12)).
    const double k = o.disparity_subpixel_steps * camera.fx * o.baseline_m;
    const double step = z * z / k;
    const double expected = std::hypot(o.axial_sigma_coefficient * z * z, step / std::sqrt(12.0));
    RecordProperty("sigma_at_" + std::to_string(z),
                   std::to_string(sigma) + " expected " + std::to_string(expected));
    EXPECT_NEAR(sigma, expected, 0.15 * expected) << "z = " << z;
    EXPECT_LT(std::abs(mean), 0.1 * expected) << "z = " << z;
  }
}

TEST(RendererTest, DepthDropsOutBeyondRangeAndAtGrazingAngles) {
  const Building building = MakeBuilding();
  const PinholeCamera camera = KinectCamera();
  const Renderer noisy(building, camera, RenderOptions{});
  const Renderer ideal(building, camera, NoNoise());
  // Looking down the 20 m south corridor: far wall beyond range, floor at grazing angles.
  const Pose3 pose(Eigen::Vector3d(1.0, 1.2, 1.4), LookRotation(0.0, 0.0));
  const cv::Mat truth = ideal.Render(pose, 0).depth_m;
  const cv::Mat depth = noisy.Render(pose, 3).depth_m;
  int far = 0, far_valid = 0, near = 0, near_valid = 0;
  for (int v = 0; v < camera.height; ++v) {
    for (int u = 0; u < camera.width; ++u) {
      const float z = truth.at<float>(v, u);
      const bool valid = depth.at<float>(v, u) > 0;
      if (z > 5.2) {
        ++far;
        far_valid += valid;
      } else if (z > 0.5 && z < 4.0) {
        ++near;
        near_valid += valid;
      }
    }
  }
  ASSERT_GT(far, 1000);
  EXPECT_EQ(far_valid, 0);
  EXPECT_GT(near_valid, 0.5 * near);
  EXPECT_LT(near_valid, near);  // Some grazing floor, wall and ceiling pixels are dropped.
}

TEST(RendererTest, DeterministicForASeed) {
  const Building building = MakeBuilding();
  const Renderer renderer(building, KinectCamera(), RenderOptions{});
  const Pose3 pose = FacingSouthWall(1.5);
  const RenderedFrame a = renderer.Render(pose, 42);
  const RenderedFrame b = renderer.Render(pose, 42);
  const RenderedFrame c = renderer.Render(pose, 43);
  EXPECT_EQ(cv::norm(a.bgr, b.bgr, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(a.depth_m, b.depth_m, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(a.bgr, c.bgr, cv::NORM_L1), 0.0);
  EXPECT_GT(cv::norm(a.depth_m, c.depth_m, cv::NORM_L1), 0.0);
}

TEST(RendererTest, WallsHaveTextureAndThePlainStretchDoesNot) {
  const Building building = MakeBuilding();
  const Renderer renderer(building, KinectCamera(), NoNoise());
  auto gradient_energy = [&](const Pose3& pose) {
    cv::Mat gray, gx;
    cv::cvtColor(renderer.Render(pose, 0).bgr, gray, cv::COLOR_BGR2GRAY);
    cv::Sobel(gray, gx, CV_32F, 1, 0);
    return cv::mean(cv::abs(gx))[0];
  };
  const double textured = gradient_energy(FacingSouthWall(1.2));
  // The plain west wall from the middle of the west corridor.
  const double plain =
      gradient_energy(Pose3(Eigen::Vector3d(1.2, 6.0, 1.4), LookRotation(180.0, 0.0)));
  EXPECT_GT(textured, 10.0 * plain);
  EXPECT_LT(plain, 2.0);
}

TEST(RendererTest, MotionBlurSmoothsTheImage) {
  const Building building = MakeBuilding();
  const Renderer renderer(building, KinectCamera(), NoNoise());
  const Pose3 pose = FacingSouthWall(1.2);
  std::vector<Pose3> exposure;
  for (int k = -2; k <= 2; ++k) {
    exposure.push_back(Pose3(pose.translation(), LookRotation(-90.0 + 0.4 * k, 0.0)));
  }
  auto sharpness = [](const cv::Mat& bgr) {
    cv::Mat gray, gx;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    cv::Sobel(gray, gx, CV_32F, 1, 0);
    return cv::mean(cv::abs(gx))[0];
  };
  EXPECT_LT(sharpness(renderer.Render(pose, 0, false, exposure).bgr),
            0.8 * sharpness(renderer.Render(pose, 0).bgr));
}

// Depth registered to the colour camera against a rendered pair with a known extrinsic: the depth
// camera (an SR300's intrinsics, 2.5 cm beside the colour camera and turned 0.8 degrees, as
// castel's) renders exact depth; RegisterDepth moves it into the colour camera, which renders its
// own for the answer. Depth is exact where it lands; positions are within the half pixel of the
// nearest-pixel splat (the silhouette of the doorway within 0.5 px); nothing but the occluded
// strip and the grazing sub-pixel gaps stays empty.
TEST(DepthRegistrationTest, AgreesWithTheColourCamerasOwnRenderForAKnownExtrinsic) {
  const Building building = MakeBuilding();
  const PinholeCamera colour = KinectCamera();
  PinholeCamera depth_camera = colour;
  depth_camera.fx = 476.05;
  depth_camera.fy = 476.05;
  depth_camera.cx = 311.48;
  depth_camera.cy = 246.28;
  const Pose3 T_C_D(
      Eigen::Vector3d(0.0247, 0.0003, -0.0007),
      Eigen::Quaterniond(Eigen::AngleAxisd(0.8 * M_PI / 180, Eigen::Vector3d::UnitY())));
  // Along the south corridor, 2 m from its east end wall and the door in it.
  const Pose3 T_M_C(Eigen::Vector3d(18.0, 1.2, 1.4), LookRotation(0.0, 0.0));
  const cv::Mat truth = Renderer(building, colour, NoNoise()).Render(T_M_C, 1).depth_m;
  const cv::Mat raw = Renderer(building, depth_camera, NoNoise()).Render(T_M_C * T_C_D, 1).depth_m;
  const cv::Mat registered = RegisterDepth(raw, depth_camera, T_C_D, colour);

  std::vector<double> errors;
  int truth_pixels = 0, filled = 0;
  for (int v = 1; v + 1 < colour.height; ++v) {
    for (int u = 1; u + 1 < colour.width; ++u) {
      const float z = truth.at<float>(v, u);
      double lo = z, hi = z;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          lo = std::min<double>(lo, truth.at<float>(v + dv, u + du));
          hi = std::max<double>(hi, truth.at<float>(v + dv, u + du));
        }
      }
      if (!(lo > 0) || hi - lo > 0.05)  // Away from the edges, where a half pixel is a jump.
        continue;
      ++truth_pixels;
      const float r = registered.at<float>(v, u);
      if (r > 0) {
        ++filled;
        errors.push_back(std::abs(r - z));
      }
    }
  }
  ASSERT_GT(truth_pixels, 200000);
  RecordProperty("filled", std::to_string(static_cast<double>(filled) / truth_pixels));
  RecordProperty("error_p50_m", std::to_string(Percentile(errors, 50)));
  RecordProperty("error_p95_m", std::to_string(Percentile(errors, 95)));
  EXPECT_GT(static_cast<double>(filled) / truth_pixels, 0.995);  // Measured 1.000.
  EXPECT_LT(Percentile(errors, 50), 1e-4);  // Measured 0 and 1 um: exact but for floats.
  EXPECT_LT(Percentile(errors, 95), 1e-4);

  // The door leaf, recessed 12 cm into the end wall 2 m ahead (a depth edge: its pixels are the
  // nearest depth pixels'), at the same place, to within the splat's half pixel.
  auto door = [](const cv::Mat& depth) {
    return cv::moments((depth > 2.06f) & (depth < 2.2f), true);
  };
  const cv::Moments truth_door = door(truth);
  const cv::Moments registered_door = door(registered);
  ASSERT_GT(truth_door.m00, 200);
  RecordProperty("door_px", std::to_string(truth_door.m00));
  EXPECT_NEAR(registered_door.m10 / registered_door.m00, truth_door.m10 / truth_door.m00, 0.5);
  EXPECT_NEAR(registered_door.m01 / registered_door.m00, truth_door.m01 / truth_door.m00, 0.5);
  // The wrong direction of the extrinsic is not within those bounds: the test can fail.
  const cv::Mat inverted = RegisterDepth(raw, depth_camera, T_C_D.Inverse(), colour);
  const cv::Moments inverted_door = door(inverted);
  EXPECT_GT(std::abs(inverted_door.m10 / inverted_door.m00 - truth_door.m10 / truth_door.m00), 1.0);
}

}  // namespace
}  // namespace mbfuse
